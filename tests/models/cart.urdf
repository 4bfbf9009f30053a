<?xml version="1.0"?>
<!-- A cart of 10 kg on a horizontal rail, pushed by a bounded force: the closed-form case. -->
<robot name="cart">
  <link name="world"/>
  <link name="cart">
    <inertial>
      <mass value="10.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
    <visual><geometry><box size="0.4 0.3 0.2"/></geometry></visual>
  </link>
  <joint name="rail" type="prismatic">
    <parent link="world"/>
    <child link="cart"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="3" effort="50" velocity="10"/>
  </joint>
  <link name="deck"/>
  <joint name="deck_fixed" type="fixed">
    <parent link="cart"/>
    <child link="deck"/>
    <origin xyz="0 0 0.1"/>
  </joint>
</robot>
