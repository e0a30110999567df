<!-- A rig for APPLE's belt gripper at the robot's home pose (gripper pointing down, fingers
     at y = ±0.05 m, distal phalanges from z 1.070 to 1.020 m): a narrow pedestal under the
     fingers and cans lying along x on it (belt_block.xml: a blocker for the proximal phalanges). -->
<mujoco model="belt_block">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </default>
  <worldbody>
    <geom name="rig_floor" type="plane" size="4 4 0.1"/>
    <!-- A fixed plate between the proximal phalanges: they meet it within ~0.2 rad. -->
    <body name="rig_blocker" pos="0.7590 0 1.1008">
      <geom name="rig_blocker_geom" type="box" size="0.04 0.032 0.006"/>
    </body>
  </worldbody>
</mujoco>
