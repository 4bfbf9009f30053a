<?xml version="1.0"?>
<!-- A two-link arm in the x-z plane on a horizontal rail: a carriage of 5 kg on the rail (x), a
     shoulder 0.3 m above it and an elbow, both about y, links of 0.5 m with their mass at their
     middle. Three joints for a Cartesian (x, z) end: one degree of redundancy, the rail. -->
<robot name="rail_arm">
  <link name="world"/>
  <link name="carriage">
    <inertial><mass value="5.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
  <joint name="rail" type="prismatic">
    <parent link="world"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5" effort="200" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.25 0 0"/><mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="carriage"/><child link="upper"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="60" velocity="3"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.25 0 0"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="25" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_fixed" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0.5 0 0"/>
  </joint>
</robot>
