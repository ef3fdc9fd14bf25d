<!-- 2D button grid (paper IV-A.1): a 3x3 grid of blue squares and a black disc agent seen from above.
     The scene is 0.8 m x 0.6 m (the paper's 800 x 600 px window at 1 mm a pixel); squares are 60 mm.
     Squares and ducks are flat, non-colliding geoms under the disc, so the disc slides over and occludes them.
     Visual variants: geom group 1 = squares (visual="buttons"), group 2 = ducks (visual="ducks"). -->
<mujoco model="button2d">
  <compiler angle="degree"/>
  <option timestep="0.01" gravity="0 0 0" integrator="implicitfast"/>
  <visual>
    <!-- No shadows or multisampling, coarse tessellation: llvmpipe renders 160x120 RGB-D in ~0.5 ms. -->
    <quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>
    <global offwidth="160" offheight="120"/>
    <headlight ambient="0.7 0.7 0.7" diffuse="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.003"/>
    <default class="square">
      <geom type="box" size="0.03 0.03 0.001" rgba="0.1 0.25 0.95 1" group="1"/>
    </default>
    <default class="duck">
      <geom type="ellipsoid" rgba="1 0.82 0.1 1" group="2"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0.4 0.3 1" rgba="1 1 1 1"/>
    <camera name="top" pos="0 0 0.72426" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <body name="targets">
      <!-- Nested replicates append the INNER index first: names become target_{row}{col}.
           Columns (outer) step right (+x), rows (inner) step down (-y). -->
      <replicate count="3" offset="0.15 0 0" sep="">
        <replicate count="3" offset="0 -0.15 0" sep="">
          <body name="target_" pos="-0.15 0.15 0.001">
            <geom name="square_" class="square"/>
            <geom name="duck_body_" class="duck" size="0.022 0.016 0.001"/>
            <geom name="duck_head_" class="duck" size="0.01 0.01 0.001" pos="0.014 0.01 0.0015"/>
            <geom name="duck_beak_" class="duck" size="0.006 0.003 0.001" pos="0.026 0.01 0.0012"
                  rgba="1 0.45 0.05 1"/>
            <site name="goal_"/>
          </body>
        </replicate>
      </replicate>
    </body>
    <body name="agent" pos="0 0 0.01">
      <joint name="ee_x" type="slide" axis="1 0 0" limited="true" range="-0.375 0.375"/>
      <joint name="ee_y" type="slide" axis="0 1 0" limited="true" range="-0.275 0.275"/>
      <geom name="disc" type="cylinder" size="0.025 0.004" rgba="0 0 0 1" mass="0.2"/>
      <site name="ee"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="v_x" joint="ee_x" kv="20" ctrllimited="true" ctrlrange="-0.25 0.25"/>
    <velocity name="v_y" joint="ee_y" kv="20" ctrllimited="true" ctrlrange="-0.25 0.25"/>
  </actuator>
</mujoco>
