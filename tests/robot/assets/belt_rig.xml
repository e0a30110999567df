<!-- A rig for APPLE's belt gripper at the robot's home pose (gripper pointing down, fingers
     at y = ±0.05 m, distal phalanges from z 1.070 to 1.020 m): a narrow pedestal under the
     fingers and cans lying along x on it (belt_block.xml: a blocker for the proximal phalanges). -->
<mujoco model="belt_rig">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </default>
  <worldbody>
    <geom name="rig_floor" type="plane" size="4 4 0.1"/>
    <body name="rig_pedestal" pos="0.7590 0 0">
      <geom name="rig_pedestal_top" type="box" pos="0 0 0.5054" size="0.012 0.012 0.5054"/>
    </body>
    <!-- Coke-like can (358 g, diameter 58 mm) held between the distal phalanges. -->
    <body name="can_a" pos="0.7590 0 1.0403">
      <freejoint name="can_a_joint"/>
      <geom name="can_a_geom" type="cylinder" size="0.029 0.06" mass="0.358" quat="0.7071068 0 0.7071068 0"/>
    </body>
    <!-- Two Red-Bull-like cans (272 g, diameter 53 mm) stacked between the fingers, for the
         separation step: one near the palm, one at the fingertips on the pedestal. -->
    <body name="can_upper" pos="0.7590 0 1.0913">
      <freejoint name="can_upper_joint"/>
      <geom name="can_upper_geom" type="cylinder" size="0.0265 0.06" mass="0.272" quat="0.7071068 0 0.7071068 0"/>
    </body>
    <body name="can_lower" pos="0.7590 0 1.0374">
      <freejoint name="can_lower_joint"/>
      <geom name="can_lower_geom" type="cylinder" size="0.0265 0.06" mass="0.272" quat="0.7071068 0 0.7071068 0"/>
    </body>
  </worldbody>
</mujoco>
