<!--
  bartop: the simulated ARM-S robot (torso, 7-DOF Barrett-WAM-like arm, 6-axis F/T sensor,
  BarrettHand-like 3-finger hand with 4 x 24-cell tactile pads, 4-axis neck with cameras and
  microphones). One source of truth: MuJoCo simulates this file and pinocchio builds its
  kinematic/dynamic model from it (pinocchio.buildModelFromMJCF), so:
    * no <frame>, no <equality>, no tendons: pinocchio rejects or ignores them;
    * every moving body has an explicit <inertial> (MuJoCo must not derive inertia from geoms,
      pinocchio never does), so both engines see exactly the same mass properties;
    * joint armature is set on the joints (both engines add it to the mass matrix); damping is a
      MuJoCo passive force only (qfrc_passive), pinocchio's RNEA does not use it.
  tests/robot/test_robot_kinematics.py checks FK, Jacobians, mass matrix and bias forces agree to
  < 1e-9; tests/robot/test_robot_assets.py checks the rest of what this file promises.

  Units SI, angles radian, world z up. The robot faces +x: the table is in front (+x), y is left.

  Collision bit scheme (contype / conaffinity; MuJoCo collides a pair when
  (contype1 & conaffinity2) || (contype2 & conaffinity1)):
      bit 0 (1) = robot, bit 1 (2) = environment (table, objects, floor), bit 2 (4) reserved.
      robot geoms        contype=1 conaffinity=2
      environment geoms  contype=2 conaffinity=3   (the main default below)
      visual-only geoms  contype=0 conaffinity=0   (head, neck, decor)
    robot-robot: 1&2 = 0 -> never collide (no arm self-collision, no palm<->proximal, no
                 finger<->finger contacts; MuJoCo alone would only filter parent-child pairs);
    robot-env:   1&3 = 1 -> collide (fingers, palm and arm links touch objects and the table);
    env-env:     2&3 = 2 -> collide (objects rest on the table and on each other).
  A scene file defines its own environment classes with the same bits (see scene_bench.xml).

  Contact parameters (FACTS.md "Grasping in MuJoCo", measured with a 3-finger capsule hand):
    MuJoCo's defaults (pyramidal cone, impratio 1, condim 3, solref 0.02) held nothing through a
    carry. What held objects: cone="elliptic" impratio="10", Newton with 100 iterations and
    50 line-search iterations, friction "1 0.02 0.0001" (torsional 0.02 keeps off-centre tools from
    twisting out; friction 1.5 did worse), condim 4 on fingertips, and stiff contacts
    solref="0.005 1" solimp="0.95 0.99 0.001" (penetration 35-45 mm -> <= 2 mm at no speed cost;
    solref's time constant 0.005 s stays >= 2x the 0.002 s timestep). All contact-capable geoms
    here use the same friction/solref/solimp, so MuJoCo's per-pair mixing leaves them unchanged.
-->
<mujoco model="arms">
  <compiler angle="radian" autolimits="true"/>

  <!-- dt 2 ms is the project's physics step (DESIGN.md "Timing"); see the contact note above for
       cone/impratio/solver. implicitfast integrates joint damping implicitly (stable with the
       light finger links). -->
  <option timestep="0.002" gravity="0 0 -9.81" integrator="implicitfast" cone="elliptic"
          impratio="10" solver="Newton" iterations="100" ls_iterations="50"/>

  <!-- Offscreen rendering cost is dominated by the shadow map (FACTS: 71 ms -> 14 ms at 320x240
       going from 4096 to 1024). offwidth/offheight cover the largest head camera. -->
  <visual>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <default>
    <!-- Main default = environment bits; the scene files define their own environment classes
         (env, env_roll, env_visual) with these values. -->
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <site group="4"/>

    <!-- Arm: robot collision bits. Armature = reflected rotor inertia of the geared WAM motors;
         the same values are read by pinocchio (model.armature) and added to its mass matrix. -->
    <default class="arm">
      <joint type="hinge" axis="0 0 1" damping="0.8" armature="0.05" solreflimit="0.005 1" solimplimit="0.95 0.99 0.001"/>
      <geom contype="1" conaffinity="2" group="0" rgba="0.82 0.82 0.85 1"/>
      <default class="arm_wrist">
        <joint damping="0.2" armature="0.01"/>
      </default>
    </default>
    <default class="robot_static">
      <geom contype="1" conaffinity="2" group="0" rgba="0.35 0.37 0.42 1"/>
    </default>

    <!-- Hand: robot bits (so no palm/finger self-contacts), condim 4 (torsional friction) on
         everything that touches an object. -->
    <default class="hand">
      <!-- Stiff joint limits: with MuJoCo's default limit softness (solref 0.02) full finger torque
           drove the joints 0.05-0.11 rad past their limits; 0.005 s keeps it to a few mrad. -->
      <joint type="hinge" damping="0.1" armature="0.001" solreflimit="0.005 1" solimplimit="0.95 0.99 0.001"/>
      <geom contype="1" conaffinity="2" condim="4" group="0" rgba="0.25 0.25 0.28 1"/>
      <default class="fingertip">
        <geom type="capsule" condim="4" rgba="0.15 0.15 0.17 1"/>
      </default>
    </default>

    <!-- Neck and head never collide (they are above the workspace). -->
    <default class="neck">
      <joint damping="1.0" armature="0.01" solreflimit="0.005 1" solimplimit="0.95 0.99 0.001"/>
      <geom contype="0" conaffinity="0" group="1" rgba="0.3 0.32 0.36 1"/>
    </default>

    <!-- Tactile cells: small boxes just proud of the pad surface, overlapping where contact points
         lie (a touch sensor sums the normal force of contacts of its body whose point is inside
         the site volume). Neighbouring cells overlap by 0.05-0.1 mm so a contact exactly on a
         cell border (e.g. an object centred on the palm, whose centre is a 4-cell corner) is never
         lost; it may then count in two cells. Group 4 keeps them out of camera images. -->
    <default class="tactile">
      <site type="box" group="4" rgba="1 0.4 0.1 0.35"/>
    </default>
    <default class="marker">
      <site type="sphere" size="0.006" group="4" rgba="0 1 0 0.6"/>
    </default>
  </default>

  <worldbody>
    <!-- Fixed torso: a column behind the arm. Its frame is the world frame. -->
    <body name="torso" pos="0 0 0">
      <inertial pos="-0.25 0 0.65" mass="40" diaginertia="5.7 5.4 0.6"/>
      <geom name="torso_column" class="robot_static" type="box" pos="-0.25 0 0.65" size="0.12 0.16 0.65"/>
      <geom name="arm_mount" class="robot_static" type="box" pos="-0.07 0 0.70" size="0.08 0.09 0.05"/>

      <!-- ===================== Arm: Barrett WAM public DH parameters =====================
           standard DH, T(i-1 -> i) = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i):
             i   a       alpha   d
             1   0       -pi/2   0
             2   0        pi/2   0
             3   0.045   -pi/2   0.55
             4  -0.045    pi/2   0
             5   0       -pi/2   0.3
             6   0        pi/2   0
             7   0        0      0.06
           Mapping: body wam_link<i> sits at DH frame i-1 and carries hinge wam_j<i> about its own z
           (= z_{i-1}); so body wam_link<i> = F_{i-1} Rz(q_i), and body wam_link<i+1> is placed in
           wam_link<i> at pos (a_i, 0, d_i), quat Rx(alpha_i). The only deviation: d5 = 0.3 lies
           along the j5 axis, so wam_link5 is placed at the wrist end of the forearm,
           pos = Tx(a4) Rx(alpha4) Tz(d5) = (-0.045, -0.3, 0); sliding a hinge along its own axis
           leaves the kinematics unchanged and keeps the forearm tube on link 4, as on the robot.
           Rx(-pi/2) = quat (0.7071.. -0.7071.. 0 0), Rx(pi/2) = (0.7071.. 0.7071.. 0 0).
           The base frame F0 = shoulder point at world (0, 0, 0.95), x forward, z up; at q = 0 the
           arm points straight up. Masses follow the WAM's published link masses; inertias are
           estimated from the capsule shapes. -->
      <body name="wam_base" pos="0 0 0.95">
        <inertial pos="0 0 -0.2" mass="8" diaginertia="0.1 0.1 0.1"/>
        <body name="wam_link1" childclass="arm">
          <joint name="wam_j1" range="-2.6 2.6" armature="0.1"/>
          <inertial pos="0 0 -0.1" mass="10.77" diaginertia="0.12 0.12 0.045"/>
          <geom name="wam_link1_geom" type="cylinder" pos="0 0 -0.1" size="0.08 0.1"/>
          <body name="wam_link2" quat="0.7071067811865476 -0.7071067811865476 0 0">
            <joint name="wam_j2" range="-2.0 2.0" armature="0.1"/>
            <inertial pos="0 -0.03 0" mass="3.87" diaginertia="0.016 0.012 0.014"/>
            <geom name="wam_link2_geom" type="capsule" fromto="0 0 -0.07 0 0 0.07" size="0.065"/>
            <body name="wam_link3" quat="0.7071067811865476 0.7071067811865476 0 0">
              <joint name="wam_j3" range="-2.8 2.8"/>
              <inertial pos="0.01 0 0.3" mass="1.80" diaginertia="0.04 0.04 0.002"/>
              <geom name="wam_link3_geom" type="capsule" fromto="0 0 0.07 0 0 0.47" size="0.042"/>
              <geom name="wam_link3_elbow" type="capsule" fromto="0 0 0.47 0.045 0 0.55" size="0.042"/>
              <body name="wam_link4" pos="0.045 0 0.55" quat="0.7071067811865476 -0.7071067811865476 0 0">
                <joint name="wam_j4" range="-0.9 3.1"/>
                <inertial pos="-0.035 -0.12 0" mass="2.40" diaginertia="0.022 0.004 0.022"/>
                <geom name="wam_link4_elbow" type="capsule" fromto="0 0 0 -0.045 0 0" size="0.045"/>
                <geom name="wam_link4_geom" type="capsule" fromto="-0.045 -0.02 0 -0.045 -0.24 0" size="0.04"/>
                <body name="wam_link5" pos="-0.045 -0.3 0" quat="0.7071067811865476 0.7071067811865476 0 0">
                  <joint name="wam_j5" class="arm_wrist" range="-4.76 1.24"/>
                  <inertial pos="0 0 -0.02" mass="0.124" diaginertia="1.2e-4 1.2e-4 9e-5"/>
                  <geom name="wam_link5_geom" type="capsule" fromto="0 0 -0.05 0 0 -0.01" size="0.035"/>
                  <body name="wam_link6" quat="0.7071067811865476 -0.7071067811865476 0 0">
                    <joint name="wam_j6" class="arm_wrist" range="-1.6 1.6"/>
                    <inertial pos="0 -0.02 0" mass="0.418" diaginertia="5e-4 3.5e-4 5e-4"/>
                    <geom name="wam_link6_geom" type="capsule" fromto="0 0 -0.035 0 0 0.035" size="0.035"/>
                    <body name="wam_link7" quat="0.7071067811865476 0.7071067811865476 0 0">
                      <joint name="wam_j7" class="arm_wrist" range="-3.0 3.0" armature="0.005"/>
                      <inertial pos="0 0 0.04" mass="0.069" diaginertia="4e-5 4e-5 3e-5"/>
                      <geom name="wam_link7_geom" type="cylinder" pos="0 0 0.045" size="0.03 0.015"/>

                      <!-- ============ 6-axis F/T sensor at the tool flange (DH frame 7) ============
                           MuJoCo's force/torque sensors report the interaction between the site's
                           body (ft_sensor, with the whole hand below it) and its parent (wam_link7),
                           in the ft_site frame (axes = flange frame, z toward the hand), torque about
                           the site origin. Sign: it is the force/torque the wrist exerts ON the
                           sensor+hand (hanging palm-down at rest it reads f_z = -13.1 N, i.e. upward
                           support); what the hand exerts on the wrist is its negative. The reading
                           includes the sensor's own 0.15 kg tool-side mass. -->
                      <body name="ft_sensor" pos="0 0 0.06">
                        <inertial pos="0 0 0.0175" mass="0.15" diaginertia="7e-5 7e-5 1.2e-4"/>
                        <geom name="ft_sensor_geom" class="hand" type="cylinder" pos="0 0 0.0175" size="0.04 0.0175" rgba="0.6 0.6 0.62 1"/>
                        <site name="ft_site" class="marker" pos="0 0 0.0175"/>
                        <!-- Tool frame "ee_site": palm centre (palm face, 0.115 above the flange), z out
                             of the palm (approach direction), x toward finger 3. "grasp_site": 0.1 m
                             further, between the fingertips when closed on a ~5 cm object.
                             Both belong to the rigid hand but are declared on ft_sensor (same pose):
                             pinocchio 4.1's MJCF parser misplaces sites on a fixed body nested in
                             another fixed body (a site on hand_palm came out 0.06 m short: the
                             ft_sensor offset was dropped), while sites one fixed level below a jointed
                             body are parsed exactly. Keep these two here. -->
                        <site name="ee_site" class="marker" pos="0 0 0.115" rgba="1 0 0 0.6"/>
                        <site name="grasp_site" class="marker" pos="0 0 0.215" rgba="0 0 1 0.6"/>

                        <!-- ================= Hand (BarrettHand-like, ~1.19 kg) =================
                             hand_palm frame = flange frame: z = approach direction out of the palm,
                             x toward finger 3 (the lone finger), fingers 1 (+y) and 2 (-y) on the
                             -x side. Palm: cylinder r 0.048, face at z = 0.08 (ee_site, see above).
                             Sites on this body (tactile) are MuJoCo-only: pinocchio misplaces them. -->
                        <body name="hand_palm" childclass="hand" pos="0 0 0.035">
                          <inertial pos="0 0 0.04" mass="0.75" diaginertia="8.3e-4 8.3e-4 8.6e-4"/>
                          <geom name="hand_palm_geom" type="cylinder" pos="0 0 0.04" size="0.048 0.04"/>
                          <!-- Palm pad: 4 x 6 cells of 10 x 10 mm on the palm face (z = 0.08);
                               index = 4 * row + col, row along y (-y -> +y), col along x (-x -> +x). -->
                          <site name="tactile_palm_00" class="tactile" pos="-0.01500 -0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_01" class="tactile" pos="-0.00500 -0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_02" class="tactile" pos="0.00500 -0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_03" class="tactile" pos="0.01500 -0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_04" class="tactile" pos="-0.01500 -0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_05" class="tactile" pos="-0.00500 -0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_06" class="tactile" pos="0.00500 -0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_07" class="tactile" pos="0.01500 -0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_08" class="tactile" pos="-0.01500 -0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_09" class="tactile" pos="-0.00500 -0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_10" class="tactile" pos="0.00500 -0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_11" class="tactile" pos="0.01500 -0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_12" class="tactile" pos="-0.01500 0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_13" class="tactile" pos="-0.00500 0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_14" class="tactile" pos="0.00500 0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_15" class="tactile" pos="0.01500 0.00500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_16" class="tactile" pos="-0.01500 0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_17" class="tactile" pos="-0.00500 0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_18" class="tactile" pos="0.00500 0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_19" class="tactile" pos="0.01500 0.01500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_20" class="tactile" pos="-0.01500 0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_21" class="tactile" pos="-0.00500 0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_22" class="tactile" pos="0.00500 0.02500 0.08000" size="0.00505 0.00505 0.00300"/>
                          <site name="tactile_palm_23" class="tactile" pos="0.01500 0.02500 0.08000" size="0.00505 0.00505 0.00300"/>

                          <!-- Fingers. Spread pivots 0.025 m off the palm axis, a 0.03 m knuckle link out
                               to the proximal hinge (0.055 m off the axis, as on the BarrettHand), so the
                               open fingers clear a 9 cm object (0.11 m between opposing hinge axes).
                               Knuckles sit almost flush (top 4 mm above the palm face, from 30 mm off
                               the axis) so an object pressed on the palm reaches the palm pad.
                               Each knuckle frame has x pointing inward (the closing direction),
                               z along the palm normal. Spread (f1, f2): hinge about the palm normal,
                               mirrored axes (f1 -z, f2 +z) so increasing spread turns both fingers from
                               opposing finger 3 (0) toward opposing each other (pi/2) and beyond (pi).
                               Proximal/distal hinges about knuckle y: positive curls the finger inward.
                               Open (0) = fingers straight out along the approach direction. Distal is
                               driven at ~prox/3 by the controller (BarrettHand's coupling), no tendon.
                               Tactile pad on each distal link's inner (+x) face: 4 x 6 cells,
                               index = 4 * row + col, row along the link (base -> tip), col along y. -->
                          <body name="hand_f1_knuckle" pos="-0.025 0.025 0.08">
                            <joint name="hand_f1_spread" axis="0 0 -1" range="0 3.141592653589793"/>
                            <inertial pos="-0.02 0 -0.002" mass="0.03" diaginertia="1.4e-6 3e-6 3.3e-6"/>
                            <geom name="hand_f1_knuckle_geom" type="box" pos="-0.02 0 -0.002" size="0.015 0.01 0.006"/>
                            <body name="hand_f1_prox" pos="-0.03 0 0.008">
                              <joint name="hand_f1_prox" axis="0 1 0" range="0 2.44"/>
                              <inertial pos="0 0 0.035" mass="0.07" diaginertia="3e-5 3e-5 3.2e-6"/>
                              <geom name="hand_f1_prox_geom" class="fingertip" fromto="0 0 0 0 0 0.07" size="0.0095"/>
                              <body name="hand_f1_dist" pos="0 0 0.07">
                                <joint name="hand_f1_dist" axis="0 1 0" range="0 0.84"/>
                                <inertial pos="0 0 0.025" mass="0.045" diaginertia="1.2e-5 1.2e-5 1.6e-6"/>
                                <geom name="hand_f1_dist_geom" class="fingertip" fromto="0 0 0 0 0 0.05" size="0.0085"/>
                                <site name="tactile_f1_00" class="tactile" pos="0.00600 -0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_01" class="tactile" pos="0.00600 -0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_02" class="tactile" pos="0.00600 0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_03" class="tactile" pos="0.00600 0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_04" class="tactile" pos="0.00600 -0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_05" class="tactile" pos="0.00600 -0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_06" class="tactile" pos="0.00600 0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_07" class="tactile" pos="0.00600 0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_08" class="tactile" pos="0.00600 -0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_09" class="tactile" pos="0.00600 -0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_10" class="tactile" pos="0.00600 0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_11" class="tactile" pos="0.00600 0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_12" class="tactile" pos="0.00600 -0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_13" class="tactile" pos="0.00600 -0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_14" class="tactile" pos="0.00600 0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_15" class="tactile" pos="0.00600 0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_16" class="tactile" pos="0.00600 -0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_17" class="tactile" pos="0.00600 -0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_18" class="tactile" pos="0.00600 0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_19" class="tactile" pos="0.00600 0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_20" class="tactile" pos="0.00600 -0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_21" class="tactile" pos="0.00600 -0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_22" class="tactile" pos="0.00600 0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f1_23" class="tactile" pos="0.00600 0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                              </body>
                            </body>
                          </body>
                          <body name="hand_f2_knuckle" pos="-0.025 -0.025 0.08">
                            <joint name="hand_f2_spread" axis="0 0 1" range="0 3.141592653589793"/>
                            <inertial pos="-0.02 0 -0.002" mass="0.03" diaginertia="1.4e-6 3e-6 3.3e-6"/>
                            <geom name="hand_f2_knuckle_geom" type="box" pos="-0.02 0 -0.002" size="0.015 0.01 0.006"/>
                            <body name="hand_f2_prox" pos="-0.03 0 0.008">
                              <joint name="hand_f2_prox" axis="0 1 0" range="0 2.44"/>
                              <inertial pos="0 0 0.035" mass="0.07" diaginertia="3e-5 3e-5 3.2e-6"/>
                              <geom name="hand_f2_prox_geom" class="fingertip" fromto="0 0 0 0 0 0.07" size="0.0095"/>
                              <body name="hand_f2_dist" pos="0 0 0.07">
                                <joint name="hand_f2_dist" axis="0 1 0" range="0 0.84"/>
                                <inertial pos="0 0 0.025" mass="0.045" diaginertia="1.2e-5 1.2e-5 1.6e-6"/>
                                <geom name="hand_f2_dist_geom" class="fingertip" fromto="0 0 0 0 0 0.05" size="0.0085"/>
                                <site name="tactile_f2_00" class="tactile" pos="0.00600 -0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_01" class="tactile" pos="0.00600 -0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_02" class="tactile" pos="0.00600 0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_03" class="tactile" pos="0.00600 0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_04" class="tactile" pos="0.00600 -0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_05" class="tactile" pos="0.00600 -0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_06" class="tactile" pos="0.00600 0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_07" class="tactile" pos="0.00600 0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_08" class="tactile" pos="0.00600 -0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_09" class="tactile" pos="0.00600 -0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_10" class="tactile" pos="0.00600 0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_11" class="tactile" pos="0.00600 0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_12" class="tactile" pos="0.00600 -0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_13" class="tactile" pos="0.00600 -0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_14" class="tactile" pos="0.00600 0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_15" class="tactile" pos="0.00600 0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_16" class="tactile" pos="0.00600 -0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_17" class="tactile" pos="0.00600 -0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_18" class="tactile" pos="0.00600 0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_19" class="tactile" pos="0.00600 0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_20" class="tactile" pos="0.00600 -0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_21" class="tactile" pos="0.00600 -0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_22" class="tactile" pos="0.00600 0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f2_23" class="tactile" pos="0.00600 0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                              </body>
                            </body>
                          </body>
                          <!-- Finger 3: no spread; knuckle turned by pi about z so its x points inward. -->
                          <body name="hand_f3_knuckle" pos="0.025 0 0.08" quat="0 0 0 1">
                            <inertial pos="-0.02 0 -0.002" mass="0.03" diaginertia="1.4e-6 3e-6 3.3e-6"/>
                            <geom name="hand_f3_knuckle_geom" type="box" pos="-0.02 0 -0.002" size="0.015 0.01 0.006"/>
                            <body name="hand_f3_prox" pos="-0.03 0 0.008">
                              <joint name="hand_f3_prox" axis="0 1 0" range="0 2.44"/>
                              <inertial pos="0 0 0.035" mass="0.07" diaginertia="3e-5 3e-5 3.2e-6"/>
                              <geom name="hand_f3_prox_geom" class="fingertip" fromto="0 0 0 0 0 0.07" size="0.0095"/>
                              <body name="hand_f3_dist" pos="0 0 0.07">
                                <joint name="hand_f3_dist" axis="0 1 0" range="0 0.84"/>
                                <inertial pos="0 0 0.025" mass="0.045" diaginertia="1.2e-5 1.2e-5 1.6e-6"/>
                                <geom name="hand_f3_dist_geom" class="fingertip" fromto="0 0 0 0 0 0.05" size="0.0085"/>
                                <site name="tactile_f3_00" class="tactile" pos="0.00600 -0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_01" class="tactile" pos="0.00600 -0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_02" class="tactile" pos="0.00600 0.00225 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_03" class="tactile" pos="0.00600 0.00675 0.00850" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_04" class="tactile" pos="0.00600 -0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_05" class="tactile" pos="0.00600 -0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_06" class="tactile" pos="0.00600 0.00225 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_07" class="tactile" pos="0.00600 0.00675 0.01750" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_08" class="tactile" pos="0.00600 -0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_09" class="tactile" pos="0.00600 -0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_10" class="tactile" pos="0.00600 0.00225 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_11" class="tactile" pos="0.00600 0.00675 0.02650" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_12" class="tactile" pos="0.00600 -0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_13" class="tactile" pos="0.00600 -0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_14" class="tactile" pos="0.00600 0.00225 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_15" class="tactile" pos="0.00600 0.00675 0.03550" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_16" class="tactile" pos="0.00600 -0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_17" class="tactile" pos="0.00600 -0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_18" class="tactile" pos="0.00600 0.00225 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_19" class="tactile" pos="0.00600 0.00675 0.04450" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_20" class="tactile" pos="0.00600 -0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_21" class="tactile" pos="0.00600 -0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_22" class="tactile" pos="0.00600 0.00225 0.05350" size="0.00600 0.00230 0.00455"/>
                                <site name="tactile_f3_23" class="tactile" pos="0.00600 0.00675 0.05350" size="0.00600 0.00230 0.00455"/>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ======================== Neck (pan, tilt, forward, tilt) ========================
           On top of the torso column, behind and above the arm base. neck_forward slides along
           the neck's forward x (horizontal at zero tilt). The head body carries a fixed 0.88 rad
           (50 deg) downward pitch, so at neck pose zero the cameras look forward/down at the table
           workspace. Head frame: x = optical axis (forward/down), y left, z head-up.
           MuJoCo cameras look along their -z with +y up: xyaxes="0 -1 0 0 0 1" makes camera
           x = -head y (image right), camera y = head z (image up), camera -z = head x. -->
      <body name="neck_base" pos="-0.25 0 1.30">
        <inertial pos="0 0 0.02" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
        <geom name="neck_base_geom" class="neck" type="cylinder" pos="0 0 0.02" size="0.06 0.02"/>
        <body name="neck_pan_link" childclass="neck" pos="0 0 0.04">
          <joint name="neck_pan" type="hinge" axis="0 0 1" range="-1.57 1.57"/>
          <inertial pos="0 0 0.03" mass="0.3" diaginertia="3e-4 3e-4 2e-4"/>
          <geom name="neck_pan_geom" type="cylinder" pos="0 0 0.03" size="0.04 0.03"/>
          <body name="neck_tilt_link" pos="0 0 0.06">
            <joint name="neck_tilt" type="hinge" axis="0 1 0" range="-0.5 0.9"/>
            <inertial pos="0 0 0.09" mass="0.3" diaginertia="8e-4 8e-4 1e-4"/>
            <geom name="neck_tilt_geom" type="capsule" fromto="0 0 0 0 0 0.17" size="0.025"/>
            <body name="neck_slide_link" pos="0 0 0.18">
              <joint name="neck_forward" type="slide" axis="1 0 0" range="0 0.10"/>
              <inertial pos="0.03 0 0.03" mass="0.25" diaginertia="3e-4 4e-4 2e-4"/>
              <geom name="neck_slide_geom" type="box" pos="0.03 0 0" size="0.05 0.03 0.015"/>
              <!-- The head rides 0.14 m above the slide so the cameras, 1 cm in front of the head box,
                   look past every neck geom (ray-cast depth would otherwise hit them). -->
              <geom name="neck_post_geom" type="capsule" fromto="0.03 0 0.015 0.03 0 0.12" size="0.012"/>
              <body name="head" pos="0.06 0 0.14" quat="0.9047516632199634 0 0.4259394650659996 0">
                <joint name="neck_tilt2" type="hinge" axis="0 1 0" range="-0.6 0.9"/>
                <inertial pos="0 0 0" mass="1.5" diaginertia="6e-3 3e-3 6e-3"/>
                <geom name="head_geom" type="box" size="0.055 0.11 0.05"/>
                <!-- Cameras 1 cm in front of the head box so rays/renders start outside it.
                     Intended resolutions (robot/_sensors.py CAMERAS; `resolution` is informative):
                     head_rgb 640x480 (high-res RGB, fovy 45), stereo pair 320x240 with a 0.12 m
                     baseline (fovy 50), tof 176x144 like the SwissRanger SR4000 (fovy 43.6). -->
                <camera name="head_rgb" pos="0.065 0 0.03" xyaxes="0 -1 0 0 0 1" fovy="45" resolution="640 480"/>
                <camera name="stereo_left" pos="0.065 0.06 -0.005" xyaxes="0 -1 0 0 0 1" fovy="50" resolution="320 240"/>
                <camera name="stereo_right" pos="0.065 -0.06 -0.005" xyaxes="0 -1 0 0 0 1" fovy="50" resolution="320 240"/>
                <camera name="tof" pos="0.065 0 -0.035" xyaxes="0 -1 0 0 0 1" fovy="43.6" resolution="176 144"/>
                <site name="mic_left" class="marker" pos="0 0.115 0"/>
                <site name="mic_right" class="marker" pos="0 -0.115 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Motor (torque) actuators, gear 1: ctrl is joint torque [N m] (force [N] for the slide).
       Arm limits hold arm + hand + a 2 kg object in any pose (tests/robot/test_robot_assets.py
       checks the worst static gravity torque). Finger 3 opposes two fingers, so it gets twice the torque. -->
  <actuator>
    <motor name="act_wam_j1" joint="wam_j1" gear="1" ctrllimited="true" ctrlrange="-80 80"/>
    <motor name="act_wam_j2" joint="wam_j2" gear="1" ctrllimited="true" ctrlrange="-80 80"/>
    <motor name="act_wam_j3" joint="wam_j3" gear="1" ctrllimited="true" ctrlrange="-40 40"/>
    <motor name="act_wam_j4" joint="wam_j4" gear="1" ctrllimited="true" ctrlrange="-40 40"/>
    <motor name="act_wam_j5" joint="wam_j5" gear="1" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="act_wam_j6" joint="wam_j6" gear="1" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="act_wam_j7" joint="wam_j7" gear="1" ctrllimited="true" ctrlrange="-5 5"/>
    <motor name="act_hand_f1_spread" joint="hand_f1_spread" gear="1" ctrllimited="true" ctrlrange="-2 2"/>
    <motor name="act_hand_f2_spread" joint="hand_f2_spread" gear="1" ctrllimited="true" ctrlrange="-2 2"/>
    <motor name="act_hand_f1_prox" joint="hand_f1_prox" gear="1" ctrllimited="true" ctrlrange="-4 4"/>
    <motor name="act_hand_f1_dist" joint="hand_f1_dist" gear="1" ctrllimited="true" ctrlrange="-2 2"/>
    <motor name="act_hand_f2_prox" joint="hand_f2_prox" gear="1" ctrllimited="true" ctrlrange="-4 4"/>
    <motor name="act_hand_f2_dist" joint="hand_f2_dist" gear="1" ctrllimited="true" ctrlrange="-2 2"/>
    <motor name="act_hand_f3_prox" joint="hand_f3_prox" gear="1" ctrllimited="true" ctrlrange="-8 8"/>
    <motor name="act_hand_f3_dist" joint="hand_f3_dist" gear="1" ctrllimited="true" ctrlrange="-4 4"/>
    <motor name="act_neck_pan" joint="neck_pan" gear="1" ctrllimited="true" ctrlrange="-5 5"/>
    <motor name="act_neck_tilt" joint="neck_tilt" gear="1" ctrllimited="true" ctrlrange="-15 15"/>
    <motor name="act_neck_forward" joint="neck_forward" gear="1" ctrllimited="true" ctrlrange="-50 50"/>
    <motor name="act_neck_tilt2" joint="neck_tilt2" gear="1" ctrllimited="true" ctrlrange="-8 8"/>
  </actuator>

  <sensor>
    <force name="ft_force" site="ft_site"/>
    <torque name="ft_torque" site="ft_site"/>
    <!-- 96 tactile cells: tactile_{palm,f1,f2,f3}_{00..23}, each named like its site. -->
    <touch name="tactile_palm_00" site="tactile_palm_00"/>
    <touch name="tactile_palm_01" site="tactile_palm_01"/>
    <touch name="tactile_palm_02" site="tactile_palm_02"/>
    <touch name="tactile_palm_03" site="tactile_palm_03"/>
    <touch name="tactile_palm_04" site="tactile_palm_04"/>
    <touch name="tactile_palm_05" site="tactile_palm_05"/>
    <touch name="tactile_palm_06" site="tactile_palm_06"/>
    <touch name="tactile_palm_07" site="tactile_palm_07"/>
    <touch name="tactile_palm_08" site="tactile_palm_08"/>
    <touch name="tactile_palm_09" site="tactile_palm_09"/>
    <touch name="tactile_palm_10" site="tactile_palm_10"/>
    <touch name="tactile_palm_11" site="tactile_palm_11"/>
    <touch name="tactile_palm_12" site="tactile_palm_12"/>
    <touch name="tactile_palm_13" site="tactile_palm_13"/>
    <touch name="tactile_palm_14" site="tactile_palm_14"/>
    <touch name="tactile_palm_15" site="tactile_palm_15"/>
    <touch name="tactile_palm_16" site="tactile_palm_16"/>
    <touch name="tactile_palm_17" site="tactile_palm_17"/>
    <touch name="tactile_palm_18" site="tactile_palm_18"/>
    <touch name="tactile_palm_19" site="tactile_palm_19"/>
    <touch name="tactile_palm_20" site="tactile_palm_20"/>
    <touch name="tactile_palm_21" site="tactile_palm_21"/>
    <touch name="tactile_palm_22" site="tactile_palm_22"/>
    <touch name="tactile_palm_23" site="tactile_palm_23"/>
    <touch name="tactile_f1_00" site="tactile_f1_00"/>
    <touch name="tactile_f1_01" site="tactile_f1_01"/>
    <touch name="tactile_f1_02" site="tactile_f1_02"/>
    <touch name="tactile_f1_03" site="tactile_f1_03"/>
    <touch name="tactile_f1_04" site="tactile_f1_04"/>
    <touch name="tactile_f1_05" site="tactile_f1_05"/>
    <touch name="tactile_f1_06" site="tactile_f1_06"/>
    <touch name="tactile_f1_07" site="tactile_f1_07"/>
    <touch name="tactile_f1_08" site="tactile_f1_08"/>
    <touch name="tactile_f1_09" site="tactile_f1_09"/>
    <touch name="tactile_f1_10" site="tactile_f1_10"/>
    <touch name="tactile_f1_11" site="tactile_f1_11"/>
    <touch name="tactile_f1_12" site="tactile_f1_12"/>
    <touch name="tactile_f1_13" site="tactile_f1_13"/>
    <touch name="tactile_f1_14" site="tactile_f1_14"/>
    <touch name="tactile_f1_15" site="tactile_f1_15"/>
    <touch name="tactile_f1_16" site="tactile_f1_16"/>
    <touch name="tactile_f1_17" site="tactile_f1_17"/>
    <touch name="tactile_f1_18" site="tactile_f1_18"/>
    <touch name="tactile_f1_19" site="tactile_f1_19"/>
    <touch name="tactile_f1_20" site="tactile_f1_20"/>
    <touch name="tactile_f1_21" site="tactile_f1_21"/>
    <touch name="tactile_f1_22" site="tactile_f1_22"/>
    <touch name="tactile_f1_23" site="tactile_f1_23"/>
    <touch name="tactile_f2_00" site="tactile_f2_00"/>
    <touch name="tactile_f2_01" site="tactile_f2_01"/>
    <touch name="tactile_f2_02" site="tactile_f2_02"/>
    <touch name="tactile_f2_03" site="tactile_f2_03"/>
    <touch name="tactile_f2_04" site="tactile_f2_04"/>
    <touch name="tactile_f2_05" site="tactile_f2_05"/>
    <touch name="tactile_f2_06" site="tactile_f2_06"/>
    <touch name="tactile_f2_07" site="tactile_f2_07"/>
    <touch name="tactile_f2_08" site="tactile_f2_08"/>
    <touch name="tactile_f2_09" site="tactile_f2_09"/>
    <touch name="tactile_f2_10" site="tactile_f2_10"/>
    <touch name="tactile_f2_11" site="tactile_f2_11"/>
    <touch name="tactile_f2_12" site="tactile_f2_12"/>
    <touch name="tactile_f2_13" site="tactile_f2_13"/>
    <touch name="tactile_f2_14" site="tactile_f2_14"/>
    <touch name="tactile_f2_15" site="tactile_f2_15"/>
    <touch name="tactile_f2_16" site="tactile_f2_16"/>
    <touch name="tactile_f2_17" site="tactile_f2_17"/>
    <touch name="tactile_f2_18" site="tactile_f2_18"/>
    <touch name="tactile_f2_19" site="tactile_f2_19"/>
    <touch name="tactile_f2_20" site="tactile_f2_20"/>
    <touch name="tactile_f2_21" site="tactile_f2_21"/>
    <touch name="tactile_f2_22" site="tactile_f2_22"/>
    <touch name="tactile_f2_23" site="tactile_f2_23"/>
    <touch name="tactile_f3_00" site="tactile_f3_00"/>
    <touch name="tactile_f3_01" site="tactile_f3_01"/>
    <touch name="tactile_f3_02" site="tactile_f3_02"/>
    <touch name="tactile_f3_03" site="tactile_f3_03"/>
    <touch name="tactile_f3_04" site="tactile_f3_04"/>
    <touch name="tactile_f3_05" site="tactile_f3_05"/>
    <touch name="tactile_f3_06" site="tactile_f3_06"/>
    <touch name="tactile_f3_07" site="tactile_f3_07"/>
    <touch name="tactile_f3_08" site="tactile_f3_08"/>
    <touch name="tactile_f3_09" site="tactile_f3_09"/>
    <touch name="tactile_f3_10" site="tactile_f3_10"/>
    <touch name="tactile_f3_11" site="tactile_f3_11"/>
    <touch name="tactile_f3_12" site="tactile_f3_12"/>
    <touch name="tactile_f3_13" site="tactile_f3_13"/>
    <touch name="tactile_f3_14" site="tactile_f3_14"/>
    <touch name="tactile_f3_15" site="tactile_f3_15"/>
    <touch name="tactile_f3_16" site="tactile_f3_16"/>
    <touch name="tactile_f3_17" site="tactile_f3_17"/>
    <touch name="tactile_f3_18" site="tactile_f3_18"/>
    <touch name="tactile_f3_19" site="tactile_f3_19"/>
    <touch name="tactile_f3_20" site="tactile_f3_20"/>
    <touch name="tactile_f3_21" site="tactile_f3_21"/>
    <touch name="tactile_f3_22" site="tactile_f3_22"/>
    <touch name="tactile_f3_23" site="tactile_f3_23"/>
  </sensor>

  <!-- home: ee_site at (0.25, -0.50, 1.10), i.e. 0.35 m above the table top (z 0.75) over its
       front-right corner, palm exactly down, x (finger 3) toward world -y, fingers open, neck at
       zero (looking at the table). The arm is tucked to the right with the elbow out so it covers
       only ~8 % of the tof image (a centred elbow-up pose hid 18 %, including the near objects).
       Scenes that include this file get the key padded with their objects' default poses
       (MuJoCo fills missing qpos with qpos0). -->
  <keyframe>
    <key name="home" qpos="-1.63538698 0.61878111 0.94229003 1.73683780 -0.56082398 1.08040307 -2.07629919  0 0 0 0 0 0 0 0  0 0 0 0"/>
  </keyframe>
</mujoco>
