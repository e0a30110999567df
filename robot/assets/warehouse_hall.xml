<!--
  bartop: the warehouse hall around APPLE's loading platform (navigation, issue 19), included by
  scene_warehouse.xml. Hall walls, shelving racks (two long rows and an island between the
  start and the pickup zone), two people standing in the aisles (mocap bodies: not on the
  static map, so localisation must shrug them off), and two EUR pallets at the pickup zone.

  EUR pallet (EN 13698-1), 1200 x 800 x 144 mm, in its own frame: x along the 800 mm depth
  (the fork entry face at +x), y along the 1200 mm length, z up from the floor. Three bottom
  boards (22 mm) run along y, nine blocks (78 mm high; 100/145/100 mm in x, 145 mm in y) stand
  on them, three stringer boards (22 mm) run along x on the blocks, five deck boards (22 mm)
  run along y on top: 145 mm at the edges and the centre, 100 mm between, 41 mm gaps (narrower
  than any can's 53-66 mm diameter: a can never drops between two boards). From the long side the fork pockets are 382.5 mm wide and 78 mm high
  (z 22..100 mm), between the centre and outer block rows. Mass 25 kg.
  Pallet poses here are the nominal ones; the World draws each episode's (SceneSpec.floor_objects).
-->
<mujoco>
  <body name="hall" pos="0 0 0">
    <geom name="wall_west" type="box" pos="-11.05 0 1.25" size="0.05 6.1 1.25" rgba="0.7 0.7 0.68 1"/>
    <geom name="wall_east" type="box" pos="4.05 0 1.25" size="0.05 6.1 1.25" rgba="0.7 0.7 0.68 1"/>
    <geom name="wall_north" type="box" pos="-3.5 6.05 1.25" size="7.6 0.05 1.25" rgba="0.7 0.7 0.68 1"/>
    <geom name="wall_south" type="box" pos="-3.5 -6.05 1.25" size="7.6 0.05 1.25" rgba="0.7 0.7 0.68 1"/>
    <geom name="rack_north" type="box" pos="-5.5 4.9 1.0" size="3.5 0.55 1.0" rgba="0.2 0.35 0.6 1"/>
    <geom name="rack_south" type="box" pos="-5.5 -4.9 1.0" size="3.5 0.55 1.0" rgba="0.2 0.35 0.6 1"/>
    <geom name="rack_island" type="box" pos="-3.2 0 1.0" size="1.2 0.5 1.0" rgba="0.2 0.35 0.6 1"/>
    <geom name="pillar_ne" type="box" pos="2.0 4.0 1.25" size="0.2 0.2 1.25" rgba="0.6 0.6 0.6 1"/>
    <geom name="pillar_se" type="box" pos="2.0 -4.0 1.25" size="0.2 0.2 1.25" rgba="0.6 0.6 0.6 1"/>
    <site name="zone_loading" type="box" pos="0 0 0.002" size="0.5 0.5 0.002" rgba="0.2 0.8 0.2 0.3" group="2"/>
    <site name="zone_pickup" type="box" pos="-9.6 -1.4 0.002" size="0.9 2.6 0.002" rgba="0.9 0.7 0.1 0.3" group="2"/>
    <site name="zone_target" type="box" pos="0.5 -3.5 0.002" size="1.0 1.0 0.002" rgba="0.2 0.4 0.9 0.3" group="2"/>
  </body>
  <body name="person_a" mocap="true" pos="-7.6 3.7 0">
    <geom name="person_a_geom" type="capsule" fromto="0 0 0.25 0 0 1.5" size="0.22" rgba="0.9 0.6 0.4 1"/>
  </body>
  <body name="person_b" mocap="true" pos="1.6 -2.8 0">
    <geom name="person_b_geom" type="capsule" fromto="0 0 0.25 0 0 1.5" size="0.22" rgba="0.4 0.6 0.9 1"/>
  </body>
  <body name="pallet_a" pos="-9.6 0 0.0005">
    <freejoint name="pallet_a_joint"/>
    <inertial pos="0 0 0.08" mass="25" diaginertia="3.1 1.4 4.4"/>
    <geom name="pallet_a_bottom_0" type="box" pos="0.35 0 0.011" size="0.05 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_bottom_1" type="box" pos="0 0 0.011" size="0.0725 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_bottom_2" type="box" pos="-0.35 0 0.011" size="0.05 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_block_0" type="box" pos="0.35 0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_1" type="box" pos="0.35 0 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_2" type="box" pos="0.35 -0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_3" type="box" pos="0 0.5275 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_4" type="box" pos="0 0 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_5" type="box" pos="0 -0.5275 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_6" type="box" pos="-0.35 0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_7" type="box" pos="-0.35 0 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_block_8" type="box" pos="-0.35 -0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_a_stringer_0" type="box" pos="0 0.5275 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_stringer_1" type="box" pos="0 0 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_stringer_2" type="box" pos="0 -0.5275 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_a_deck_0" type="box" pos="0.3275 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_a_deck_1" type="box" pos="0.16375 0 0.133" size="0.05 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_a_deck_2" type="box" pos="0 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_a_deck_3" type="box" pos="-0.16375 0 0.133" size="0.05 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_a_deck_4" type="box" pos="-0.3275 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
  </body>
  <body name="pallet_b" pos="-9.6 -2.8 0.0005">
    <freejoint name="pallet_b_joint"/>
    <inertial pos="0 0 0.08" mass="25" diaginertia="3.1 1.4 4.4"/>
    <geom name="pallet_b_bottom_0" type="box" pos="0.35 0 0.011" size="0.05 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_bottom_1" type="box" pos="0 0 0.011" size="0.0725 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_bottom_2" type="box" pos="-0.35 0 0.011" size="0.05 0.6 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_block_0" type="box" pos="0.35 0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_1" type="box" pos="0.35 0 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_2" type="box" pos="0.35 -0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_3" type="box" pos="0 0.5275 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_4" type="box" pos="0 0 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_5" type="box" pos="0 -0.5275 0.061" size="0.0725 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_6" type="box" pos="-0.35 0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_7" type="box" pos="-0.35 0 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_block_8" type="box" pos="-0.35 -0.5275 0.061" size="0.05 0.0725 0.039" rgba="0.75 0.6 0.4 1"/>
    <geom name="pallet_b_stringer_0" type="box" pos="0 0.5275 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_stringer_1" type="box" pos="0 0 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_stringer_2" type="box" pos="0 -0.5275 0.111" size="0.4 0.0725 0.011" rgba="0.8 0.65 0.45 1"/>
    <geom name="pallet_b_deck_0" type="box" pos="0.3275 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_b_deck_1" type="box" pos="0.16375 0 0.133" size="0.05 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_b_deck_2" type="box" pos="0 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_b_deck_3" type="box" pos="-0.16375 0 0.133" size="0.05 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
    <geom name="pallet_b_deck_4" type="box" pos="-0.3275 0 0.133" size="0.0725 0.6 0.011" rgba="0.85 0.7 0.5 1"/>
  </body>
</mujoco>
