<!--
  bartop "warehouse" scene (APPLE): the loading zone in front of the forklift AGV, a platform
  0.5 m high with a rectangular cluster of twelve Coke-like cans (358 g, diameter 58 mm, 122 mm
  tall: APPLE Table I's "Coke") packed in a 3 x 4 grid 1 mm apart, as goods arrive.

  The robot is not in this file: robot.scenes composes it with its robot through MjSpec. Per-seed
  cluster variation (position, size, the pseudo-random packing), the beer and Red Bull products,
  pallets, racks, aisles and people are the APPLE issues' to add.
-->
<mujoco model="warehouse">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <default class="can">
      <geom condim="4" rgba="0.75 0.05 0.05 1"/>
    </default>
    <default class="env_visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>
  <worldbody>
    <light name="hall_light" pos="1 0 4" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="8 8 0.1" rgba="0.45 0.47 0.5 1"/>
    <body name="loading_platform" pos="1.2 0 0">
      <geom name="platform_top" type="box" pos="0 0 0.49" size="0.3 0.4 0.01" rgba="0.55 0.4 0.25 1"/>
      <geom name="platform_base" type="box" pos="0 0 0.24" size="0.28 0.38 0.24" class="env_visual" rgba="0.4 0.3 0.2 1"/>
    </body>
    <body name="coke_00" pos="1.1400 -0.0885 0.5615">
      <freejoint name="coke_00_joint"/>
      <geom name="coke_00_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_01" pos="1.1400 -0.0295 0.5615">
      <freejoint name="coke_01_joint"/>
      <geom name="coke_01_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_02" pos="1.1400 0.0295 0.5615">
      <freejoint name="coke_02_joint"/>
      <geom name="coke_02_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_03" pos="1.1400 0.0885 0.5615">
      <freejoint name="coke_03_joint"/>
      <geom name="coke_03_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_04" pos="1.1990 -0.0885 0.5615">
      <freejoint name="coke_04_joint"/>
      <geom name="coke_04_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_05" pos="1.1990 -0.0295 0.5615">
      <freejoint name="coke_05_joint"/>
      <geom name="coke_05_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_06" pos="1.1990 0.0295 0.5615">
      <freejoint name="coke_06_joint"/>
      <geom name="coke_06_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_07" pos="1.1990 0.0885 0.5615">
      <freejoint name="coke_07_joint"/>
      <geom name="coke_07_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_08" pos="1.2580 -0.0885 0.5615">
      <freejoint name="coke_08_joint"/>
      <geom name="coke_08_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_09" pos="1.2580 -0.0295 0.5615">
      <freejoint name="coke_09_joint"/>
      <geom name="coke_09_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_10" pos="1.2580 0.0295 0.5615">
      <freejoint name="coke_10_joint"/>
      <geom name="coke_10_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
    <body name="coke_11" pos="1.2580 0.0885 0.5615">
      <freejoint name="coke_11_joint"/>
      <geom name="coke_11_geom" type="cylinder" size="0.029 0.061" mass="0.358" class="can"/>
    </body>
  </worldbody>
</mujoco>
