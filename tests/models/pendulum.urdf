<?xml version="1.0"?>
<!-- A pendulum of 2 kg, centre of mass 0.25 m from the pivot, tip 0.5 m; held at rest. -->
<robot name="pendulum">
  <link name="world"/>
  <link name="rod">
    <inertial>
      <origin xyz="0 0 0.25"/>
      <mass value="2.0"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.001"/>
    </inertial>
    <visual><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.02" length="0.5"/></geometry></visual>
  </link>
  <joint name="pivot" type="revolute">
    <parent link="world"/>
    <child link="rod"/>
    <origin xyz="0 0 1.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="5"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_fixed" type="fixed">
    <parent link="rod"/>
    <child link="tip"/>
    <origin xyz="0 0 0.5"/>
  </joint>
</robot>
