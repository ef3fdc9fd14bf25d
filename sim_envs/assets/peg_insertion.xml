<!-- Peg insertion (paper IV-A.3): a 30 mm thick board with a 3x3 grid of square 26 mm holes (pitch 60 mm),
     a 20 mm diameter peg held by a velocity-servoed EE: 3 mm clearance on each side (paper: < 15 mm).
     The board is built from box geoms around the holes, so the peg really collides with the walls; the
     holes are blind, the table closes them at z = 0. -->
<mujoco model="peg_insertion">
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
    <default class="board">
      <geom type="box" rgba="0.55 0.4 0.25 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="table" type="plane" size="0.4 0.4 1" rgba="0.15 0.15 0.18 1"/>
    <camera name="top" pos="0 0 0.45" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <body name="targets">
      <!-- Full-width strips between and around the hole rows (y bands outside |y - y_row| < 0.013). -->
      <geom name="strip_0" class="board" size="0.12 0.0235 0.015" pos="0 0.0965 0.015"/>
      <geom name="strip_1" class="board" size="0.12 0.017 0.015" pos="0 0.03 0.015"/>
      <geom name="strip_2" class="board" size="0.12 0.017 0.015" pos="0 -0.03 0.015"/>
      <geom name="strip_3" class="board" size="0.12 0.0235 0.015" pos="0 -0.0965 0.015"/>
      <!-- Blocks between the holes of each hole row; replicate suffix = row index. -->
      <replicate count="3" offset="0 -0.06 0" sep="">
        <geom name="block_a_" class="board" size="0.0235 0.013 0.015" pos="-0.0965 0.06 0.015"/>
        <geom name="block_b_" class="board" size="0.017 0.013 0.015" pos="-0.03 0.06 0.015"/>
        <geom name="block_c_" class="board" size="0.017 0.013 0.015" pos="0.03 0.06 0.015"/>
        <geom name="block_d_" class="board" size="0.0235 0.013 0.015" pos="0.0965 0.06 0.015"/>
      </replicate>
      <!-- Hole centres on the board's top face: goal_{row}{col}. -->
      <replicate count="3" offset="0.06 0 0" sep="">
        <replicate count="3" offset="0 -0.06 0" sep="">
          <site name="goal_" pos="-0.06 0.06 0.03"/>
        </replicate>
      </replicate>
    </body>
    <!-- EE tool centre at the peg tip; joint positions are its world coordinates. -->
    <body name="ee" gravcomp="1">
      <joint name="ee_x" type="slide" axis="1 0 0" limited="true" range="-0.2 0.2"/>
      <joint name="ee_y" type="slide" axis="0 1 0" limited="true" range="-0.2 0.2"/>
      <joint name="ee_z" type="slide" axis="0 0 1" limited="true" range="0 0.3"/>
      <inertial pos="0 0 0.05" mass="1" diaginertia="0.001 0.001 0.001"/>
      <!-- A capsule: round 20 mm peg with a rounded tip (exact capsule-box collisions, no CCD). -->
      <geom name="peg" type="capsule" size="0.01 0.025" pos="0 0 0.035" rgba="0.75 0.75 0.8 1"/>
      <geom name="gripper" type="box" size="0.016 0.01 0.008" pos="0 0 0.078" rgba="0.25 0.25 0.3 1"/>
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
