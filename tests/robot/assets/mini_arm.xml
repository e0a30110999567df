<!--
  A minimal second robot for the robots-as-values tests: a planar base (x, y, yaw), a 3-DOF arm
  (yaw, shoulder pitch, elbow pitch) and a two-finger parallel gripper on slide joints.
  Every moving body has an explicit <inertial> so MuJoCo and pinocchio see the same masses.
  Collision bits as arms_robot.xml: robot contype=1 conaffinity=2, environment 2/3.
-->
<mujoco model="mini_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <default>
    <geom contype="2" conaffinity="3" friction="1 0.02 0.0001"/>
    <default class="robot">
      <geom contype="1" conaffinity="2" rgba="0.3 0.35 0.4 1"/>
      <joint damping="0.5" armature="0.02"/>
    </default>
  </default>
  <worldbody>
    <!-- The planar base is a carriage chain (x, then y, then yaw), one joint per body: pinocchio
         would merge joints sharing a body into one composite joint. -->
    <body name="mini_carriage_x" pos="0 0 0.05" childclass="robot">
      <joint name="base_x" type="slide" axis="1 0 0" range="-2 2"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/>
      <body name="mini_carriage_y">
      <joint name="base_y" type="slide" axis="0 1 0" range="-2 2"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/>
    <body name="mini_base">
      <joint name="base_yaw" type="hinge" axis="0 0 1" range="-3.14 3.14"/>
      <inertial pos="0 0 0" mass="8" diaginertia="0.2 0.2 0.3"/>
      <geom name="base_geom" type="box" size="0.2 0.15 0.05"/>
      <body name="mini_link1" pos="0.05 0 0.05">
        <joint name="mini_j1" type="hinge" axis="0 0 1" range="-2.5 2.5"/>
        <inertial pos="0 0 0.1" mass="1.5" diaginertia="0.01 0.01 0.004"/>
        <geom name="link1_geom" type="capsule" fromto="0 0 0 0 0 0.2" size="0.04"/>
        <body name="mini_link2" pos="0 0 0.2">
          <joint name="mini_j2" type="hinge" axis="0 1 0" range="-1.8 1.8"/>
          <inertial pos="0.15 0 0" mass="1.0" diaginertia="0.002 0.008 0.008"/>
          <geom name="link2_geom" type="capsule" fromto="0 0 0 0.3 0 0" size="0.035"/>
          <body name="mini_link3" pos="0.3 0 0">
            <joint name="mini_j3" type="hinge" axis="0 1 0" range="-2.2 2.2"/>
            <inertial pos="0.12 0 0" mass="0.7" diaginertia="0.001 0.005 0.005"/>
            <geom name="link3_geom" type="capsule" fromto="0 0 0 0.25 0 0" size="0.03"/>
            <body name="mini_palm" pos="0.27 0 0">
              <inertial pos="0.02 0 0" mass="0.3" diaginertia="0.0004 0.0004 0.0004"/>
              <geom name="palm_geom" type="box" size="0.02 0.05 0.02"/>
              <site name="mini_ee" pos="0.08 0 0"/>
              <body name="mini_finger_l" pos="0.04 0.03 0">
                <joint name="finger_l" type="slide" axis="0 -1 0" range="0 0.025"/>
                <inertial pos="0.03 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                <geom name="finger_l_geom" type="box" pos="0.03 0 0" size="0.03 0.005 0.01"/>
              </body>
              <body name="mini_finger_r" pos="0.04 -0.03 0">
                <joint name="finger_r" type="slide" axis="0 1 0" range="0 0.025"/>
                <inertial pos="0.03 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                <geom name="finger_r_geom" type="box" pos="0.03 0 0" size="0.03 0.005 0.01"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <camera name="mini_cam" pos="0.1 0 0.4" xyaxes="0 -1 0 0.6 0 0.8" fovy="60"/>
    </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="base_x_m" joint="base_x" ctrlrange="-200 200"/>
    <motor name="base_y_m" joint="base_y" ctrlrange="-200 200"/>
    <motor name="base_yaw_m" joint="base_yaw" ctrlrange="-100 100"/>
    <motor name="mini_j1_m" joint="mini_j1" ctrlrange="-40 40"/>
    <motor name="mini_j2_m" joint="mini_j2" ctrlrange="-40 40"/>
    <motor name="mini_j3_m" joint="mini_j3" ctrlrange="-20 20"/>
    <motor name="finger_l_m" joint="finger_l" ctrlrange="-20 20"/>
    <motor name="finger_r_m" joint="finger_r" ctrlrange="-20 20"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0 0 0.6 -1.2 0 0"/>
  </keyframe>
</mujoco>
