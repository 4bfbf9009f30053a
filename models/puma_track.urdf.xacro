<?xml version="1.0"?>
<!--
  PUMA arm without wrist on a linear track: the robot of Korayem, Ghariblu and Basu, section 7.

  Kinematics are those of eq 51 with l = 0.5 m: the track moves the carriage along world x,
  the waist turns about the vertical, and the shoulder and elbow turn about the horizontal
  axis of the waist frame. At zero the arm points straight up (theta1 is measured from the
  vertical, theta2 = 0 is a straight arm); the elbow angle of eq 50 is beta = pi + theta2.

  Masses, inertias and centres of mass are Table 1. The table gives each link in a frame
  whose x runs along the link and whose z is the proximal joint's axis; here the links run
  along z and the joints turn about y, so (Ixx, Iyy, Izz) of the table become (Iyy, Izz, Ixx)
  and a centre of mass at x = -0.25 from the distal joint sits at z = +0.25 from the
  proximal one. Link 2's 0.1 m offset lies along its joint axis (y here).

  The actuator limits: effort is the stall torque K1 of the task's torque-speed line, and
  velocity its no-load speed K1/K2 (constants as read in DESIGN.md).

  Argument shoulder_height: height of the shoulder axis above the track, the paper's
  a1 = 0.40 m by default. shoulder_height:=0 places the shoulder at z = 0, the reading in
  which the task's z is measured from the shoulder.
-->
<robot name="puma_track" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="shoulder_height" default="0.40"/>
  <xacro:property name="a1" value="0.40"/>
  <xacro:property name="l" value="0.50"/>
  <xacro:property name="z0" value="$(arg shoulder_height)"/>

  <material name="track_grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <material name="carriage_blue"><color rgba="0.15 0.35 0.70 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="joint_dark"><color rgba="0.20 0.20 0.22 1"/></material>

  <!-- The rail: fixed to the world, 2 m of travel along x. -->
  <link name="world"/>
  <link name="rail">
    <visual>
      <origin xyz="1.0 0 ${z0 - a1 - 0.06}"/>
      <geometry><box size="2.6 0.30 0.04"/></geometry>
      <material name="track_grey"/>
    </visual>
  </link>
  <joint name="rail_fixed" type="fixed">
    <parent link="world"/>
    <child link="rail"/>
  </joint>

  <!-- Carriage: the mobile base, 21 kg. -->
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 -0.04"/>
      <mass value="21.0"/>
      <inertia ixx="0.19" ixy="0" ixz="0" iyy="0.19" iyz="0" izz="0.35"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.04"/>
      <geometry><box size="0.40 0.40 0.08"/></geometry>
      <material name="carriage_blue"/>
    </visual>
  </link>
  <joint name="track" type="prismatic">
    <parent link="rail"/>
    <child link="carriage"/>
    <origin xyz="0 0 ${z0 - a1}"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="2.0" effort="40.62" velocity="6.605"/>
  </joint>

  <!-- Link 1: the waist column, 12 kg, a1 = 0.40 m, centre of mass 0.20 m below the shoulder. -->
  <link name="column">
    <inertial>
      <origin xyz="0 0 ${a1 - 0.20}"/>
      <mass value="12.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 ${a1/2}"/>
      <geometry><cylinder radius="0.06" length="${a1}"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>
  <joint name="waist" type="continuous">
    <parent link="carriage"/>
    <child link="column"/>
    <axis xyz="0 0 1"/>
    <limit effort="10.02" velocity="5.726"/>
  </joint>

  <!-- Link 2: the upper arm, 10 kg, a2 = 0.50 m. -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0.10 0.25"/>
      <mass value="10.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 ${l/2}"/>
      <geometry><cylinder radius="0.045" length="${l}"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="${pi/2} 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="column"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 ${a1}"/>
    <axis xyz="0 1 0"/>
    <limit lower="${-2*pi/3}" upper="${2*pi/3}" effort="30.0" velocity="6.410"/>
  </joint>

  <!-- Link 3: the forearm, 5 kg, a3 = 0.50 m. -->
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.25"/>
      <mass value="5.0"/>
      <inertia ixx="0.105" ixy="0" ixz="0" iyy="0.105" iyz="0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 ${l/2}"/>
      <geometry><cylinder radius="0.035" length="${l}"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="${pi/2} 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 ${l}"/>
    <axis xyz="0 1 0"/>
    <limit lower="${-pi}" upper="${pi}" effort="6.67" velocity="4.600"/>
  </joint>

  <!-- The load point at the end of the forearm. -->
  <link name="tool"/>
  <joint name="tool_fixed" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0 0 ${l}"/>
  </joint>
</robot>
