<?xml version="1.0"?>
<!-- The differential-drive cart of diff_cart.urdf on solid wheels: each a 0.5 kg disc of radius 0.1 m,
     spin inertia m r^2 / 2 = 0.0025 kg*m^2, which adds 2 I / r^2 = 0.5 kg to the cart's forward mass. -->
<robot name="diff_cart_solid_wheels">
  <link name="base_footprint"/>
  <link name="chassis">
    <inertial>
      <mass value="19.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.4"/>
    </inertial>
    <visual><geometry><box size="0.5 0.35 0.15"/></geometry></visual>
  </link>
  <joint name="chassis_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="chassis"/>
    <origin xyz="0 0 0.1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0012875" ixy="0" ixz="0" iyy="0.0012875" iyz="0" izz="0.0025"/>
    </inertial>
    <collision><geometry><cylinder length="0.03" radius="0.1"/></geometry></collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_right_link"/>
    <origin rpy="-1.5707963267948966 0 0" xyz="0 -0.2 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5.0" velocity="100.0"/>
  </joint>
  <link name="wheel_left_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0012875" ixy="0" ixz="0" iyy="0.0012875" iyz="0" izz="0.0025"/>
    </inertial>
    <collision><geometry><cylinder length="0.03" radius="0.1"/></geometry></collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_left_link"/>
    <origin rpy="-1.5707963267948966 0 0" xyz="0 0.2 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5.0" velocity="100.0"/>
  </joint>
  <link name="caster_link">
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="chassis"/>
    <child link="caster_link"/>
    <origin xyz="-0.2 0 -0.07"/>
  </joint>
  <link name="deck"/>
  <joint name="deck_joint" type="fixed">
    <parent link="chassis"/>
    <child link="deck"/>
    <origin xyz="0 0 0.075"/>
  </joint>
</robot>
