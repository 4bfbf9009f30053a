<?xml version="1.0"?>
<!-- The differential-drive cart of diff_cart.urdf with a mast: its chassis's centre of mass 0.1 m
     behind the axle, the caster 0.3 m behind it, and a frame 1 m above the deck at the top of a
     massless mast, where a load makes it tip when it brakes. -->
<robot name="diff_cart_mast">
  <link name="base_footprint"/>
  <link name="chassis">
    <inertial>
      <origin xyz="-0.1 0 0"/>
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
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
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
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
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
    <origin xyz="-0.3 0 -0.07"/>
  </joint>
  <link name="deck"/>
  <joint name="deck_joint" type="fixed">
    <parent link="chassis"/>
    <child link="deck"/>
    <origin xyz="0 0 0.075"/>
  </joint>
  <link name="mast_top"/>
  <joint name="mast_joint" type="fixed">
    <parent link="chassis"/>
    <child link="mast_top"/>
    <origin xyz="-0.1 0 1.0"/>
  </joint>
</robot>
