<!--
  bartop: APPLE's robot (APPLE paper, Fig. 1): a forklift AGV carrying a 7-DOF torque-controlled
  arm with the KUKA LBR iiwa 14 R820's public kinematics (joint axes z, y, z, -y, z, y, z; offsets
  0.36 / 0.42 / 0.40 / 0.126 m between the shoulder, elbow, wrist and flange), its joint limits
  (±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±175°), speed limits and torque limits (320, 320, 176,
  176, 110, 40, 40 N·m), and an underactuated two-finger belt gripper on the flange.

  Written by hand from those public figures (no vendor mesh or model file is used): capsule links
  with explicit inertials (approximate masses 4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3 kg), so MuJoCo and
  pinocchio (buildModelFromMJCF) see the same mass properties. No <frame>; the gripper's tendon and
  equality constraints are MuJoCo-only (pinocchio ignores them, and nothing computes the gripper's
  dynamics with pinocchio).

  Base: the AGV as a planar carriage chain (base_x, base_y slides, base_yaw hinge; one joint per
  body, since pinocchio merges joints sharing a body) plus the fork lift (fork_lift slide). Its
  motion is the navigation layer's; here it holds its pose. The forks point backwards (-x): a
  forklift docks in reverse. The arm stands on a column at the front (+x).

  Belt gripper (APPLE II-C, Fig. 4): two fingers, each a proximal and a distal phalanx on hinges
  (axis x, closing toward the gripper's y = 0 plane), driven together by ONE motor on the fixed
  tendon belt_grip (the sum of the four finger angles): its force limit is the motor current
  limit. The distal joints carry a spring (0.6 N·m/rad about straight), so a free finger closes
  mostly at the proximal joint and a blocked proximal phalanx lets the distal one wrap on
  (underactuated coupling). Each phalanx's inner face is a belt: a row of four rollers coupled by
  joint equalities, driven by one velocity actuator (rad/s; positive runs the contact surface
  toward the palm, i.e. pulls an item in). Roller radius 6.5 mm: 20 rad/s is 0.13 m/s of belt.

  Collision bits as arms_robot.xml: robot contype=1 conaffinity=2 (never robot-robot),
  environment 2/3 (the main default).
-->
<mujoco model="apple">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81" integrator="implicitfast" cone="elliptic"
          impratio="10" solver="Newton" iterations="100" ls_iterations="50"/>
  <visual>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <site group="4"/>
    <default class="robot">
      <geom contype="1" conaffinity="2" rgba="0.85 0.45 0.1 1"/>
      <joint damping="2.0" armature="0.1"/>
      <default class="arm_wrist"><joint damping="0.5" armature="0.02"/></default>
      <default class="belt_finger"><joint damping="0.05" armature="0.001"/></default>
      <default class="belt_distal"><joint damping="0.02" armature="0.0005" stiffness="0.6" springref="0"/></default>
      <default class="belt_roller"><joint damping="0.0005" armature="0.0001"/></default>
      <default class="belt_surface"><geom friction="1.2 0.02 0.0001" condim="4" rgba="0.1 0.1 0.1 1"/></default>
      <default class="marker"><site type="sphere" size="0.005" rgba="1 0 0 0.6"/></default>
    </default>
  </default>
  <worldbody>
    <body name="agv_carriage_x" childclass="robot">
      <joint name="base_x" type="slide" axis="1 0 0" range="-20 20" damping="50" armature="10"/>
      <inertial pos="0 0 0.1" mass="5" diaginertia="1 1 1"/>
      <body name="agv_carriage_y">
        <joint name="base_y" type="slide" axis="0 1 0" range="-20 20" damping="50" armature="10"/>
        <inertial pos="0 0 0.1" mass="5" diaginertia="1 1 1"/>
        <body name="agv_body">
          <joint name="base_yaw" type="hinge" axis="0 0 1" range="-6.3 6.3" damping="50" armature="10"/>
          <inertial pos="0.1 0 0.3" mass="400" diaginertia="40 80 100"/>
          <!-- Palletizing (issue 20): the arm stands just ahead of the fork root (x 0.15), as on
               APPLE's CitiTruck, so it reaches both the pallet on the forks and a platform in
               front; the chassis ends 0.27 m ahead of the arm (where it did relative to the
               arm before) and the full-width mast, which stood between the arm and the
               pallet, is a thin pole at the side carrying the fork camera's bracket. -->
          <geom name="agv_chassis" type="box" pos="0.085 0 0.25" size="0.185 0.4 0.2"/>
          <geom name="agv_mast" type="box" pos="-0.15 0.38 0.9" size="0.03 0.03 0.5"/>
          <site name="base_site" pos="0 0 0"/>
          <!-- Navigation (issue 19): the 2-D laser scanner in the chassis (0.3 m above the
               floor: over the forks and pallets, under the arm) and a depth camera on the
               mast looking along the forks, down at the pallet pockets. -->
          <site name="lidar_site" pos="0.3 0 0.3"/>  <!-- ahead of the shortened chassis -->
          <camera name="fork_depth" pos="-0.25 0 1.0" xyaxes="0 1 0 -0.5 0 0.866" fovy="60"/>
          <!-- Human detection (issue 20, APPLE II-B): the safety camera high over the mast,
               looking ahead (+x) and 15 deg down, 100 deg wide at 320 x 160 (fovy 61.6). -->
          <camera name="safety_cam" pos="-0.1 0 2.0" xyaxes="0 -1 0 0.258819 0 0.965926" fovy="61.6"/>
          <body name="agv_forks" pos="-0.2 0 0.05">
            <joint name="fork_lift" type="slide" axis="0 0 1" range="0 0.25" damping="100" armature="5"/>
            <inertial pos="-0.6 0 0" mass="60" diaginertia="2 8 8"/>
            <geom name="fork_left" type="box" pos="-0.6 0.285 0" size="0.6 0.05 0.025"/>
            <geom name="fork_right" type="box" pos="-0.6 -0.285 0" size="0.6 0.05 0.025"/>
          </body>
          <body name="iiwa_base" pos="0.15 0 0.45">
            <inertial pos="0 0 0.05" mass="5" diaginertia="0.05 0.05 0.05"/>
            <geom name="iiwa_base_geom" type="cylinder" pos="0 0 0.05" size="0.1 0.05"/>
              <body name="iiwa_link1" pos="0 0 0.1575">
                <joint name="iiwa_j1" axis="0 0 1" range="-2.967 2.967"/>
                <inertial pos="0 0 0.1" mass="4.0" diaginertia="0.01570 0.01570 0.00980"/>
                <geom name="iiwa_link1_geom" type="capsule" fromto="0 0 0.02 0 0 0.180" size="0.07"/>
                <body name="iiwa_link2" pos="0 0 0.2025">
                  <joint name="iiwa_j2" axis="0 1 0" range="-2.094 2.094"/>
                  <inertial pos="0 0 0.1" mass="4.0" diaginertia="0.01570 0.01570 0.00980"/>
                  <geom name="iiwa_link2_geom" type="capsule" fromto="0 0 0.02 0 0 0.180" size="0.07"/>
                  <body name="iiwa_link3" pos="0 0 0.2045">
                    <joint name="iiwa_j3" axis="0 0 1" range="-2.967 2.967"/>
                    <inertial pos="0 0 0.1" mass="3.0" diaginertia="0.01219 0.01219 0.00634"/>
                    <geom name="iiwa_link3_geom" type="capsule" fromto="0 0 0.02 0 0 0.190" size="0.065"/>
                    <body name="iiwa_link4" pos="0 0 0.2155">
                      <joint name="iiwa_j4" axis="0 -1 0" range="-2.094 2.094"/>
                      <inertial pos="0 0 0.09" mass="2.7" diaginertia="0.00935 0.00935 0.00570"/>
                      <geom name="iiwa_link4_geom" type="capsule" fromto="0 0 0.02 0 0 0.170" size="0.065"/>
                      <body name="iiwa_link5" pos="0 0 0.1845">
                        <joint name="iiwa_j5" axis="0 0 1" range="-2.967 2.967" class="arm_wrist"/>
                        <inertial pos="0 0 0.1" mass="1.7" diaginertia="0.00664 0.00664 0.00306"/>
                        <geom name="iiwa_link5_geom" type="capsule" fromto="0 0 0.02 0 0 0.190" size="0.06"/>
                        <body name="iiwa_link6" pos="0 0 0.2155">
                          <joint name="iiwa_j6" axis="0 1 0" range="-2.094 2.094" class="arm_wrist"/>
                          <inertial pos="0 0 0.03" mass="1.8" diaginertia="0.00216 0.00216 0.00324"/>
                          <geom name="iiwa_link6_geom" type="capsule" fromto="0 0 0.02 0 0 0.060" size="0.06"/>
                          <body name="iiwa_link7" pos="0 0 0.081">
                            <joint name="iiwa_j7" axis="0 0 1" range="-3.054 3.054" class="arm_wrist"/>
                            <inertial pos="0 0 0.02" mass="0.3" diaginertia="0.00017 0.00017 0.00030"/>
                            <geom name="iiwa_link7_geom" type="capsule" fromto="0 0 0.02 0 0 0.030" size="0.045"/>
                            <body name="iiwa_flange" pos="0 0 0.045">
                              <inertial pos="0 0 0.04" mass="0.6" diaginertia="0.0008 0.0008 0.0008"/>
                              <geom name="belt_palm_geom" type="box" pos="0 0 0.01" size="0.03 0.07 0.02"/>
                              <site name="ee_site" class="marker" pos="0 0 0.1"/>
                              <camera name="palm_depth" pos="0.045 0 0.02" xyaxes="1 0 0 0 -1 0" fovy="70"/>
                              <body name="belt_palm" pos="0 0 0.0">
                                <inertial pos="0 0 0.01" mass="0.2" diaginertia="2e-4 2e-4 2e-4"/>
                                <body name="belt_f1_prox" pos="0 0.050 0.02">
                                  <joint name="belt_f1_prox" axis="1 0 0" range="-0.35 1.6" class="belt_finger"/>
                                  <inertial pos="0 0 0.03" mass="0.08" diaginertia="3e-5 3e-5 1e-5"/>
                                  <geom name="belt_f1_prox_geom" type="box" pos="0 0.004 0.03" size="0.02 0.006 0.03"/>
                                  <body name="belt_f1_prox_r0" pos="0 -0.004 0.0120">
                                    <joint name="belt_f1_prox_r0" axis="1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f1_prox_r0_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f1_prox_r1" pos="0 -0.004 0.0247">
                                    <joint name="belt_f1_prox_r1" axis="1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f1_prox_r1_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f1_prox_r2" pos="0 -0.004 0.0373">
                                    <joint name="belt_f1_prox_r2" axis="1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f1_prox_r2_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f1_prox_r3" pos="0 -0.004 0.0500">
                                    <joint name="belt_f1_prox_r3" axis="1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f1_prox_r3_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f1_dist" pos="0 0 0.06">
                                    <joint name="belt_f1_dist" axis="1 0 0" range="0 1.5" class="belt_distal"/>
                                    <inertial pos="0 0 0.025" mass="0.05" diaginertia="2e-5 2e-5 5e-6"/>
                                    <geom name="belt_f1_dist_geom" type="box" pos="0 0.004 0.025" size="0.02 0.006 0.025"/>
                                    <body name="belt_f1_dist_r0" pos="0 -0.004 0.0080">
                                      <joint name="belt_f1_dist_r0" axis="1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f1_dist_r0_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f1_dist_r1" pos="0 -0.004 0.0200">
                                      <joint name="belt_f1_dist_r1" axis="1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f1_dist_r1_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f1_dist_r2" pos="0 -0.004 0.0320">
                                      <joint name="belt_f1_dist_r2" axis="1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f1_dist_r2_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f1_dist_r3" pos="0 -0.004 0.0440">
                                      <joint name="belt_f1_dist_r3" axis="1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f1_dist_r3_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                  </body>
                                </body>
                                <body name="belt_f2_prox" pos="0 -0.050 0.02">
                                  <joint name="belt_f2_prox" axis="-1 0 0" range="-0.35 1.6" class="belt_finger"/>
                                  <inertial pos="0 0 0.03" mass="0.08" diaginertia="3e-5 3e-5 1e-5"/>
                                  <geom name="belt_f2_prox_geom" type="box" pos="0 -0.004 0.03" size="0.02 0.006 0.03"/>
                                  <body name="belt_f2_prox_r0" pos="0 0.004 0.0120">
                                    <joint name="belt_f2_prox_r0" axis="-1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f2_prox_r0_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f2_prox_r1" pos="0 0.004 0.0247">
                                    <joint name="belt_f2_prox_r1" axis="-1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f2_prox_r1_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f2_prox_r2" pos="0 0.004 0.0373">
                                    <joint name="belt_f2_prox_r2" axis="-1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f2_prox_r2_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f2_prox_r3" pos="0 0.004 0.0500">
                                    <joint name="belt_f2_prox_r3" axis="-1 0 0" class="belt_roller"/>
                                    <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                    <geom name="belt_f2_prox_r3_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                  </body>
                                  <body name="belt_f2_dist" pos="0 0 0.06">
                                    <joint name="belt_f2_dist" axis="-1 0 0" range="0 1.5" class="belt_distal"/>
                                    <inertial pos="0 0 0.025" mass="0.05" diaginertia="2e-5 2e-5 5e-6"/>
                                    <geom name="belt_f2_dist_geom" type="box" pos="0 -0.004 0.025" size="0.02 0.006 0.025"/>
                                    <body name="belt_f2_dist_r0" pos="0 0.004 0.0080">
                                      <joint name="belt_f2_dist_r0" axis="-1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f2_dist_r0_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f2_dist_r1" pos="0 0.004 0.0200">
                                      <joint name="belt_f2_dist_r1" axis="-1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f2_dist_r1_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f2_dist_r2" pos="0 0.004 0.0320">
                                      <joint name="belt_f2_dist_r2" axis="-1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f2_dist_r2_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
                                    </body>
                                    <body name="belt_f2_dist_r3" pos="0 0.004 0.0440">
                                      <joint name="belt_f2_dist_r3" axis="-1 0 0" class="belt_roller"/>
                                      <inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>
                                      <geom name="belt_f2_dist_r3_geom" type="cylinder" quat="0.7071068 0 0.7071068 0" size="0.0065 0.018" class="belt_surface"/>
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
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="belt_grip">
      <joint joint="belt_f1_prox" coef="1"/>
      <joint joint="belt_f1_dist" coef="1"/>
      <joint joint="belt_f2_prox" coef="1"/>
      <joint joint="belt_f2_dist" coef="1"/>
    </fixed>
  </tendon>
  <equality>
    <joint joint1="belt_f1_prox_r1" joint2="belt_f1_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f1_prox_r2" joint2="belt_f1_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f1_prox_r3" joint2="belt_f1_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f1_dist_r1" joint2="belt_f1_dist_r0" solref="0.004 1"/>
    <joint joint1="belt_f1_dist_r2" joint2="belt_f1_dist_r0" solref="0.004 1"/>
    <joint joint1="belt_f1_dist_r3" joint2="belt_f1_dist_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_prox_r1" joint2="belt_f2_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_prox_r2" joint2="belt_f2_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_prox_r3" joint2="belt_f2_prox_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_dist_r1" joint2="belt_f2_dist_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_dist_r2" joint2="belt_f2_dist_r0" solref="0.004 1"/>
    <joint joint1="belt_f2_dist_r3" joint2="belt_f2_dist_r0" solref="0.004 1"/>
  </equality>
  <actuator>
    <motor name="base_x_motor" joint="base_x" ctrlrange="-20000 20000"/>
    <motor name="base_y_motor" joint="base_y" ctrlrange="-20000 20000"/>
    <motor name="base_yaw_motor" joint="base_yaw" ctrlrange="-20000 20000"/>
    <motor name="fork_lift_motor" joint="fork_lift" ctrlrange="-5000 5000"/>
    <motor name="iiwa_j1_motor" joint="iiwa_j1" ctrlrange="-320 320"/>
    <motor name="iiwa_j2_motor" joint="iiwa_j2" ctrlrange="-320 320"/>
    <motor name="iiwa_j3_motor" joint="iiwa_j3" ctrlrange="-176 176"/>
    <motor name="iiwa_j4_motor" joint="iiwa_j4" ctrlrange="-176 176"/>
    <motor name="iiwa_j5_motor" joint="iiwa_j5" ctrlrange="-110 110"/>
    <motor name="iiwa_j6_motor" joint="iiwa_j6" ctrlrange="-40 40"/>
    <motor name="iiwa_j7_motor" joint="iiwa_j7" ctrlrange="-40 40"/>
    <motor name="belt_grip_motor" tendon="belt_grip" gear="1" ctrlrange="-2 2"/>
    <velocity name="belt_f1_prox_belt" joint="belt_f1_prox_r0" kv="0.01" ctrlrange="-30 30" forcerange="-0.2 0.2"/>
    <velocity name="belt_f1_dist_belt" joint="belt_f1_dist_r0" kv="0.01" ctrlrange="-30 30" forcerange="-0.2 0.2"/>
    <velocity name="belt_f2_prox_belt" joint="belt_f2_prox_r0" kv="0.01" ctrlrange="-30 30" forcerange="-0.2 0.2"/>
    <velocity name="belt_f2_dist_belt" joint="belt_f2_dist_r0" kv="0.01" ctrlrange="-30 30" forcerange="-0.2 0.2"/>
  </actuator>
  <sensor>
    <actuatorfrc name="belt_grip_current" actuator="belt_grip_motor"/>
  </sensor>
  <keyframe>
    <!-- The sensing pose over the loading zone: gripper pointing straight down at (0.75, 0,
         1.05) m, the palm camera seeing the whole platform. -->
    <key name="home" qpos="0 0 0 0 0 0.5342 0 -0.7722 0 1.835193 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
