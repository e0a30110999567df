<!--
  bartop "bench" scene: the ARM-S robot (arms_robot.xml, included first so the robot's joints and
  dofs come first), a table, a letter-size target sheet and the nine ARM-S Table I objects.

  The robot is not in this file: robot.scenes composes the scene with its robot through MuJoCo's
  MjSpec (the robot's spec is the root, so its <option>, <visual> and its joints and dofs come
  first; this file is attached to it). The defaults below are the environment classes (collision
  bits contype=2 conaffinity=3, friction "1 0.02 0.0001", stiff solref/solimp, condim 3), the same
  values as the robot file's main default, so every geom below collides with the robot and with
  each other; "env_roll" (condim 6, rolling friction) is used for objects that can roll,
  "env_visual" for geoms that must not touch anything. See arms_robot.xml for the collision bit
  scheme and the FACTS.md reasons for the contact values.

  Objects: one body per object, free joint "<object>_joint", geoms with explicit masses (MuJoCo
  derives each body's inertia from its geoms; they are not part of pinocchio's model). Each body's
  default pose is its natural resting pose, lowest point 1 mm above the table top (z = 0.75); the
  world re-randomises yaw and x/y per seed, keeping the resting orientation, i.e.
  quat = Rz(yaw) * quat_rest with quat_rest the body's orientation here with yaw removed
  (identity for all objects except the maglite, which rests tilted by 0.0605 rad about its body y
  on its head rim and tail: quat_rest = (0.998543, 0, -0.030222, 0)).
-->
<mujoco model="bench">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <site group="4"/>
    <default class="env">
      <geom contype="2" conaffinity="3"/>
    </default>
    <!-- Rolling objects: condim 6 adds rolling friction (0.001 m measured: a ball rolled at
         0.2 m/s stops after 0.10 m; see arms_robot.xml). -->
    <default class="env_roll">
      <geom contype="2" conaffinity="3" condim="6" friction="1 0.02 0.001"/>
    </default>
    <default class="env_visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <light name="key_light" pos="0.6 0.3 2.6" dir="0 -0.1 -1" directional="true" castshadow="true" diffuse="0.7 0.7 0.7"/>
    <light name="fill_light" pos="-0.5 -1.0 2.0" dir="0.4 0.5 -0.8" directional="true" castshadow="false" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.5 0.52 0.55 1"/>

    <!-- Table: top surface at z = 0.75, 0.8 m deep (x 0.2 .. 1.0) x 1.2 m wide (y -0.6 .. 0.6),
         in front of the arm base (0, 0, 0.95); the WAM reaches ~0.9 m. Legs are visual only. -->
    <body name="table" pos="0.6 0 0">
      <geom name="table_top" type="box" pos="0 0 0.73" size="0.4 0.6 0.02" rgba="0.55 0.40 0.27 1"/>
      <geom name="table_leg_fl" class="env_visual" type="box" pos="0.37 0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_fr" class="env_visual" type="box" pos="0.37 -0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_bl" class="env_visual" type="box" pos="-0.37 0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
      <geom name="table_leg_br" class="env_visual" type="box" pos="-0.37 -0.57 0.355" size="0.02 0.02 0.355" rgba="0.3 0.3 0.3 1"/>
    </body>

    <!-- Letter-size (8.5 x 11 in = 0.2159 x 0.2794 m) target sheet, portrait along x, lying flush on
         the table. contype/conaffinity 0: it is only something to see and to aim at. -->
    <body name="target_paper" pos="0.6 0 0.7505">
      <geom name="target_paper_geom" class="env_visual" type="box" size="0.1397 0.10795 0.0005" group="0" rgba="0.97 0.97 0.95 1"/>
    </body>

    <!-- rock, 0.45 kg, ~0.11 x 0.08 x 0.06 m: an ellipsoid with a lump on a slightly turned flat
         base slab (a rock that lies still; a bare ellipsoid rocks on one point). -->
    <body name="rock" pos="0.36 -0.10 0.781">
      <freejoint name="rock_joint"/>
      <geom name="rock_main" type="ellipsoid" size="0.055 0.04 0.028" mass="0.3" rgba="0.47 0.43 0.38 1"/>
      <geom name="rock_base" type="box" pos="0 0 -0.018" quat="0.98472654 0 0 0.17410814" size="0.042 0.028 0.012" mass="0.1" rgba="0.42 0.39 0.35 1"/>
      <geom name="rock_lump" type="ellipsoid" pos="0.022 0.014 0.01" size="0.03 0.026 0.022" mass="0.05" rgba="0.5 0.46 0.41 1"/>
    </body>

    <!-- maglite (2-D-cell flashlight), 0.45 kg, 0.25 m: barrel r 0.0165 (x -0.125 .. 0.065) and head
         r 0.028 (x 0.065 .. 0.125) along body x. Lying down it rests on the head's rear rim and the
         tail, tilted 0.0605 rad; here additionally turned 90 deg about z (axis along world y). -->
    <body name="maglite" pos="0.82 0.20 0.775022" quat="0.70678379 0.02136996 -0.02136996 0.70678379">
      <freejoint name="maglite_joint"/>
      <geom name="maglite_barrel" class="env_roll" type="cylinder" fromto="-0.125 0 0 0.065 0 0" size="0.0165" mass="0.33" rgba="0.12 0.14 0.45 1"/>
      <geom name="maglite_head" class="env_roll" type="cylinder" fromto="0.065 0 0 0.125 0 0" size="0.028" mass="0.12" rgba="0.18 0.2 0.55 1"/>
    </body>

    <!-- ball, tennis-ball-like: r 0.035, 0.06 kg; condim 6 (rolling friction) so it stays put. -->
    <body name="ball" pos="0.33 0 0.786">
      <freejoint name="ball_joint"/>
      <geom name="ball_geom" class="env_roll" type="sphere" size="0.035" mass="0.06" rgba="0.85 0.9 0.15 1"/>
    </body>

    <!-- radio (handheld two-way radio), 0.3 kg: 0.13 x 0.06 x 0.035 m body lying on its back, top
         end at +x with a stub antenna and a knob; turned 90 deg about z. -->
    <body name="radio" pos="0.84 -0.28 0.7685" quat="0.70710678 0 0 0.70710678">
      <freejoint name="radio_joint"/>
      <geom name="radio_body" type="box" size="0.065 0.03 0.0175" mass="0.28" rgba="0.2 0.22 0.2 1"/>
      <geom name="radio_antenna" type="capsule" fromto="0.065 -0.012 0.004 0.14 -0.012 0.004" size="0.005" mass="0.012" rgba="0.05 0.05 0.05 1"/>
      <geom name="radio_knob" type="cylinder" fromto="0.065 0.014 0.004 0.075 0.014 0.004" size="0.007" mass="0.008" rgba="0.7 0.1 0.1 1"/>
    </body>

    <!-- screwdriver, 0.1 kg: handle r 0.014 l 0.1 (x -0.1 .. 0), shaft r 0.003 l 0.1 (x 0 .. 0.1);
         rests on the handle, the shaft cantilevered; turned 90 deg about z. -->
    <body name="screwdriver" pos="0.82 -0.05 0.765" quat="0.70710678 0 0 0.70710678">
      <freejoint name="screwdriver_joint"/>
      <geom name="screwdriver_handle" class="env_roll" type="cylinder" fromto="-0.1 0 0 0 0 0" size="0.014" mass="0.08" rgba="0.85 0.1 0.1 1"/>
      <geom name="screwdriver_shaft" class="env_roll" type="cylinder" fromto="0 0 0 0.1 0 0" size="0.003" mass="0.02" rgba="0.72 0.72 0.75 1"/>
    </body>

    <!-- hammer, 0.6 kg: 0.28 m handle (x -0.14 .. 0.14) and a 0.10 x 0.025 x 0.025 head at +x,
         lying on its side (handle and head equally thick, so it lies flat). The head carries 0.45 kg:
         centre of mass 0.11 m from the handle centre, the off-centre load that twists out of weak
         grasps (FACTS). Turned -90 deg about z (handle along world -y). -->
    <body name="hammer" pos="0.33 -0.34 0.7635" quat="0.70710678 0 0 -0.70710678">
      <freejoint name="hammer_joint"/>
      <geom name="hammer_handle" type="box" size="0.14 0.015 0.0125" mass="0.15" rgba="0.66 0.46 0.26 1"/>
      <geom name="hammer_head" type="box" pos="0.1525 0.01 0" size="0.0125 0.05 0.0125" mass="0.45" rgba="0.3 0.3 0.34 1"/>
    </body>

    <!-- shovel (small camping shovel), 0.5 kg, 0.37 m: T-grip and handle (x -0.237 .. 0) and a flat
         0.13 x 0.11 blade (x 0.005 .. 0.135), all bottoms coplanar so it lies flat; turned 90 deg
         about z (blade toward +y). -->
    <body name="shovel" pos="0.33 0.30 0.763" quat="0.70710678 0 0 0.70710678">
      <freejoint name="shovel_joint"/>
      <geom name="shovel_handle" type="box" pos="-0.11 0 0" size="0.11 0.016 0.012" mass="0.18" rgba="0.2 0.45 0.2 1"/>
      <geom name="shovel_grip" type="capsule" fromto="-0.225 -0.04 0 -0.225 0.04 0" size="0.012" mass="0.07" rgba="0.1 0.1 0.1 1"/>
      <geom name="shovel_blade" type="box" pos="0.07 0 -0.01" size="0.065 0.055 0.002" mass="0.25" rgba="0.55 0.56 0.6 1"/>
    </body>

    <!-- pelican_case, 1.4 kg: 0.27 x 0.22 x 0.11 m hard case lying flat, carry handle bar on its
         long -y side with two mounts; 30 mm finger clearance between bar and shell (a real 1150's
         handle takes a gloved finger). -->
    <body name="pelican_case" pos="0.62 0.40 0.806">
      <freejoint name="pelican_case_joint"/>
      <geom name="pelican_case_shell" type="box" size="0.135 0.11 0.055" mass="1.35" rgba="0.95 0.45 0.05 1"/>
      <geom name="pelican_case_handle" type="capsule" fromto="-0.05 -0.149 0.015 0.05 -0.149 0.015" size="0.009" mass="0.03" rgba="0.15 0.15 0.15 1"/>
      <geom name="pelican_case_mount_a" type="box" pos="-0.055 -0.1295 0.015" size="0.008 0.0195 0.009" mass="0.01" rgba="0.15 0.15 0.15 1"/>
      <geom name="pelican_case_mount_b" type="box" pos="0.055 -0.1295 0.015" size="0.008 0.0195 0.009" mass="0.01" rgba="0.15 0.15 0.15 1"/>
    </body>

    <!-- floodlight (portable work light), 1.1 kg: 0.16 x 0.12 x 0.14 m housing, lens on +x, carry
         handle bar on top along x on two posts. -->
    <body name="floodlight" pos="0.62 -0.42 0.821">
      <freejoint name="floodlight_joint"/>
      <geom name="floodlight_housing" type="box" size="0.08 0.06 0.07" mass="0.95" rgba="0.2 0.5 0.85 1"/>
      <geom name="floodlight_lens" type="cylinder" fromto="0.08 0 0.005 0.09 0 0.005" size="0.05" mass="0.05" rgba="0.95 0.95 0.8 1"/>
      <geom name="floodlight_handle" type="capsule" fromto="-0.05 0 0.115 0.05 0 0.115" size="0.01" mass="0.05" rgba="0.1 0.1 0.1 1"/>
      <geom name="floodlight_post_a" type="capsule" fromto="-0.05 0 0.07 -0.05 0 0.115" size="0.008" mass="0.025" rgba="0.1 0.1 0.1 1"/>
      <geom name="floodlight_post_b" type="capsule" fromto="0.05 0 0.07 0.05 0 0.115" size="0.008" mass="0.025" rgba="0.1 0.1 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
