<!-- A floor and a low table in front of the mini arm, one box to push around. -->
<mujoco model="mini_scene">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" friction="1 0.02 0.0001"/>
  </default>
  <worldbody>
    <light name="mini_light" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="mini_floor" type="plane" size="4 4 0.1" rgba="0.5 0.5 0.5 1"/>
    <body name="mini_table" pos="0.85 0 0">
      <geom name="mini_table_top" type="box" pos="0 0 0.2" size="0.25 0.4 0.02"/>
    </body>
    <body name="mini_box" pos="0.85 0 0.251">
      <freejoint name="mini_box_joint"/>
      <geom name="mini_box_geom" type="box" size="0.03 0.03 0.03" mass="0.2"/>
    </body>
  </worldbody>
</mujoco>
