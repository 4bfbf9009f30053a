<?xml version="1.0"?>
<!--
  A UR5 arm on a linear track: a seven-joint mobile manipulator (track + six arm joints).

  The arm is the UR5 of example-robot-data (robots/ur_description/urdf/ur5_robot.urdf): the same
  joint origins, axes, limits, masses, inertias and centres of mass, copied here because that
  file is a complete robot and cannot be included under a parent link. Visuals are primitive
  cylinders and boxes in place of the meshes.

  The track moves the carriage along world x; the UR5 base sits on the carriage top,
  carriage_height above the rail. At zero the UR5 arm points straight along +x (upper arm and
  forearm horizontal), the last wrist link hangs down and the flange faces +y; a negative
  shoulder lift raises the upper arm.

  Actuator limits: the UR5's own (150 N*m and 3.15 rad/s for the three large joints, 28 N*m and
  3.2 rad/s for the wrist). The track is a belt-driven axis: 400 N at stall, 2 m/s no-load.
  With no actuator constants in a task, dlcc reads K1 = effort and K2 = effort / velocity.

  Argument carriage_height: height of the UR5 base above the rail [m], 0.10 by default.
-->
<robot name="ur5_track" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="carriage_height" default="0.10"/>
  <xacro:property name="hc" value="$(arg carriage_height)"/>

  <material name="track_grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <material name="carriage_blue"><color rgba="0.15 0.35 0.70 1"/></material>
  <material name="ur_silver"><color rgba="0.78 0.80 0.82 1"/></material>
  <material name="ur_cap"><color rgba="0.25 0.55 0.80 1"/></material>

  <!-- A link's inertial block: mass [kg], centre of mass z [m], diagonal inertia [kg*m^2]. -->
  <xacro:macro name="inertial" params="mass z:=0 ixx iyy izz">
    <inertial>
      <origin xyz="0 0 ${z}"/>
      <mass value="${mass}"/>
      <inertia ixx="${ixx}" ixy="0" ixz="0" iyy="${iyy}" iyz="0" izz="${izz}"/>
    </inertial>
  </xacro:macro>

  <!-- A cylinder visual: radius, length [m], placed by xyz/rpy. -->
  <xacro:macro name="cylinder_visual" params="radius length xyz:='0 0 0' rpy:='0 0 0' material:=ur_silver">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- The rail: fixed to the world, 3 m of travel along x. -->
  <link name="world"/>
  <link name="rail">
    <visual>
      <origin xyz="1.5 0 -0.02"/>
      <geometry><box size="3.6 0.30 0.04"/></geometry>
      <material name="track_grey"/>
    </visual>
  </link>
  <joint name="rail_fixed" type="fixed">
    <parent link="world"/>
    <child link="rail"/>
  </joint>

  <!-- Carriage: the mobile base, 20 kg. -->
  <link name="carriage">
    <xacro:inertial mass="20.0" z="${hc/2}" ixx="0.28" iyy="0.28" izz="0.53"/>
    <visual>
      <origin xyz="0 0 ${hc/2}"/>
      <geometry><box size="0.40 0.40 ${hc}"/></geometry>
      <material name="carriage_blue"/>
    </visual>
  </link>
  <joint name="track" type="prismatic">
    <parent link="rail"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="3.0" effort="400.0" velocity="2.0"/>
  </joint>

  <!-- The UR5, from here on as in example-robot-data's ur5_robot.urdf. -->
  <link name="base_link">
    <xacro:inertial mass="4.0" ixx="0.00443333156" iyy="0.00443333156" izz="0.0072"/>
    <xacro:cylinder_visual radius="0.075" length="0.086" xyz="0 0 0.043"/>
  </link>
  <joint name="carriage_fixed" type="fixed">
    <parent link="carriage"/>
    <child link="base_link"/>
    <origin xyz="0 0 ${hc}"/>
  </joint>

  <link name="shoulder_link">
    <xacro:inertial mass="3.7" ixx="0.010267495893" iyy="0.010267495893" izz="0.00666"/>
    <xacro:cylinder_visual radius="0.06" length="0.15" material="ur_cap"/>
    <xacro:cylinder_visual radius="0.06" length="0.14" xyz="0 0.07 0" rpy="${pi/2} 0 0"/>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.0 0.0 0.089159"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" lower="${-2*pi}" upper="${2*pi}" velocity="3.15"/>
  </joint>

  <link name="upper_arm_link">
    <xacro:inertial mass="8.393" z="0.28" ixx="0.22689067591" iyy="0.22689067591" izz="0.0151074"/>
    <xacro:cylinder_visual radius="0.054" length="0.425" xyz="0 0 0.2125"/>
    <xacro:cylinder_visual radius="0.06" length="0.14" rpy="${pi/2} 0 0" material="ur_cap"/>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.0 0.13585 0.0" rpy="0.0 ${pi/2} 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="150.0" lower="${-2*pi}" upper="${2*pi}" velocity="3.15"/>
  </joint>

  <link name="forearm_link">
    <xacro:inertial mass="2.275" z="0.25" ixx="0.049443313556" iyy="0.049443313556" izz="0.004095"/>
    <xacro:cylinder_visual radius="0.04" length="0.39225" xyz="0 0 0.196125"/>
    <xacro:cylinder_visual radius="0.05" length="0.12" rpy="${pi/2} 0 0" material="ur_cap"/>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.0 -0.1197 0.425"/>
    <axis xyz="0 1 0"/>
    <limit effort="150.0" lower="${-pi}" upper="${pi}" velocity="3.15"/>
  </joint>

  <link name="wrist_1_link">
    <xacro:inertial mass="1.219" ixx="0.111172755531" iyy="0.111172755531" izz="0.21942"/>
    <xacro:cylinder_visual radius="0.04" length="0.10" xyz="0 0.05 0" rpy="${pi/2} 0 0" material="ur_cap"/>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0.0 0.0 0.39225" rpy="0.0 ${pi/2} 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="28.0" lower="${-2*pi}" upper="${2*pi}" velocity="3.2"/>
  </joint>

  <link name="wrist_2_link">
    <xacro:inertial mass="1.219" ixx="0.111172755531" iyy="0.111172755531" izz="0.21942"/>
    <xacro:cylinder_visual radius="0.04" length="0.10" xyz="0 0 0.05" material="ur_cap"/>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.0 0.093 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="28.0" lower="${-2*pi}" upper="${2*pi}" velocity="3.2"/>
  </joint>

  <link name="wrist_3_link">
    <xacro:inertial mass="0.1879" ixx="0.0171364731454" iyy="0.0171364731454" izz="0.033822"/>
    <xacro:cylinder_visual radius="0.04" length="0.08" xyz="0 0.04 0" rpy="${pi/2} 0 0"/>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.0 0.0 0.09465"/>
    <axis xyz="0 1 0"/>
    <limit effort="28.0" lower="${-2*pi}" upper="${2*pi}" velocity="3.2"/>
  </joint>

  <!-- The tool flange, where the payload is carried. -->
  <link name="ee_link"/>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0.0 0.0823 0.0" rpy="0.0 0.0 ${pi/2}"/>
  </joint>
</robot>
