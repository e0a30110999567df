<!--
  bartop "manip" scene: the ARM-S robot's table (the bench scene's: top at z = 0.75, 0.8 m deep x
  1.2 m wide, in front of the arm) with the articulated Table I fixtures. Each fixture is its own
  fragment under fixtures/, included below; its Python side (ground truth, latches) is in
  robot/fixtures/_<name>.py and the scene's spec (robot/scenes/manip.py) lists it.

  Classes (same collision bits and contact values as scene_bench.xml, see arms_robot.xml):
    env          environment geoms: collide with the robot and with each other;
    env_roll     condim 6 (rolling friction) for things that roll;
    env_visual   seen, never touched;
    fixture_part a fixture's moving part that only the robot touches (contype 4, the reserved
                 bit, conaffinity 1): a stapler arm's stroke then ends at its joint limit, not on
                 the sheets or the base it is hinged to.
-->
<mujoco model="manip">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <site group="4"/>
    <default class="env">
      <geom contype="2" conaffinity="3"/>
    </default>
    <default class="env_roll">
      <geom contype="2" conaffinity="3" condim="6" friction="1 0.02 0.001"/>
    </default>
    <default class="env_visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="fixture_part">
      <geom contype="4" conaffinity="1"/>
    </default>
  </default>

  <worldbody>
    <light name="key_light" pos="0.6 0.3 2.6" dir="0 -0.1 -1" directional="true" castshadow="true" diffuse="0.7 0.7 0.7"/>
    <light name="fill_light" pos="-0.5 -1.0 2.0" dir="0.4 0.5 -0.8" directional="true" castshadow="false" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.5 0.52 0.55 1"/>

    <!-- The bench scene's table: top at z = 0.75 (x 0.2 .. 1.0, y -0.6 .. 0.6); legs visual only. -->
    <body name="table" pos="0.6 0 0">
      <geom name="table_top" type="box" pos="0 0 0.73" size="0.4 0.6 0.02" rgba="0.55 0.40 0.27 1"/>
      <geom name="table_leg_fl" class="env_visual" type="box" pos="0.37 0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_fr" class="env_visual" type="box" pos="0.37 -0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_bl" class="env_visual" type="box" pos="-0.37 0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_br" class="env_visual" type="box" pos="-0.37 -0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
    </body>
  </worldbody>

  <include file="fixtures/stapler.xml"/>
  <include file="fixtures/flashlight.xml"/>
  <include file="fixtures/phone.xml"/>
  <!-- door: the door in its frame beside the table (fixed) and its key on the table -->
  <include file="fixtures/door.xml"/>
  <include file="fixtures/key.xml"/>
</mujoco>
