<!-- 3D button panel (paper IV-A.2): a 4x4 panel of spring-loaded push buttons and a velocity-servoed EE tip.
     Each button is a body on a vertical slide joint with a spring and a 10 mm travel limit; only
     contact with the tip moves it (caps do not collide with the panel, they sink into it when pressed).
     Collision bits: panel/table contype 1 conaffinity 1; buttons 2/0; tip 1/3: the tip touches both, buttons
     touch neither the panel nor each other.
     Visual variants: geom group 1 = button caps (visual="buttons"), group 2 = ducks (visual="ducks"). -->
<mujoco model="button_panel">
  <compiler angle="degree"/>
  <option timestep="0.005" integrator="implicitfast"/>
  <visual>
    <!-- No shadows or multisampling, coarse tessellation: llvmpipe renders 160x120 RGB-D in ~0.5 ms. -->
    <quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>
    <global offwidth="160" offheight="120"/>
    <headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <default>
    <geom contype="1" conaffinity="1" solref="0.01 1"/>
    <site group="5" size="0.002"/>
    <default class="button">
      <!-- Rest at q = 0, 1 mm below the upper stop so no limit constraint is active at rest (speed). -->
      <joint type="slide" axis="0 0 1" limited="true" range="-0.01 0.001" stiffness="400" springref="0"
             damping="4"/>
    </default>
    <default class="cap">
      <geom type="cylinder" size="0.012 0.006" rgba="0.85 0.12 0.1 1" group="1" contype="2" conaffinity="0"/>
    </default>
    <default class="duck">
      <geom type="ellipsoid" rgba="1 0.82 0.1 1" group="2" contype="2" conaffinity="0"/>
    </default>
  </default>
  <worldbody>
    <geom name="table" type="plane" size="0.4 0.4 1" rgba="0.6 0.55 0.5 1"/>
    <camera name="top" pos="0 0 0.42" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <body name="targets">
      <geom name="panel" type="box" size="0.13 0.13 0.01" pos="0 0 0.01" rgba="0.22 0.22 0.25 1"/>
      <!-- Nested replicates append the INNER index first: names become target_{row}{col}.
           Columns (outer) step right (+x), rows (inner) step down (-y). Cap top at rest: z = 0.032. -->
      <replicate count="4" offset="0.06 0 0" sep="">
        <replicate count="4" offset="0 -0.06 0" sep="">
          <body name="target_" pos="-0.09 0.09 0.026" gravcomp="1">
            <joint name="button_" class="button"/>
            <inertial pos="0 0 0" mass="0.1" diaginertia="1e-5 1e-5 1e-5"/>
            <geom name="cap_" class="cap"/>
            <geom name="duck_body_" class="duck" size="0.013 0.01 0.006"/>
            <geom name="duck_head_" class="duck" type="sphere" size="0.0065" pos="0.009 0 0.006"/>
            <geom name="duck_beak_" class="duck" size="0.005 0.0025 0.002" pos="0.0165 0 0.0065"
                  rgba="1 0.45 0.05 1"/>
            <site name="goal_" pos="0 0 0.006"/>
          </body>
        </replicate>
      </replicate>
    </body>
    <!-- EE tool centre at the tip sphere's centre; joint positions are its world coordinates. -->
    <body name="ee" gravcomp="1">
      <joint name="ee_x" type="slide" axis="1 0 0" limited="true" range="-0.2 0.2"/>
      <joint name="ee_y" type="slide" axis="0 1 0" limited="true" range="-0.2 0.2"/>
      <joint name="ee_z" type="slide" axis="0 0 1" limited="true" range="0.025 0.3"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.001 0.001 0.001"/>
      <geom name="tip" type="sphere" size="0.007" rgba="0.85 0.85 0.88 1" contype="1" conaffinity="3"/>
      <geom name="finger" type="cylinder" fromto="0 0 0.006 0 0 0.04" size="0.005" rgba="0.3 0.3 0.32 1"
            contype="1" conaffinity="3"/>
      <site name="ee"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="v_x" joint="ee_x" kv="400" ctrllimited="true" ctrlrange="-0.15 0.15" forcelimited="true"
              forcerange="-20 20"/>
    <velocity name="v_y" joint="ee_y" kv="400" ctrllimited="true" ctrlrange="-0.15 0.15" forcelimited="true"
              forcerange="-20 20"/>
    <velocity name="v_z" joint="ee_z" kv="400" ctrllimited="true" ctrlrange="-0.15 0.15" forcelimited="true"
              forcerange="-20 20"/>
  </actuator>
</mujoco>
