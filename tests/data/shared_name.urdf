<?xml version="1.0"?>
<!-- A joint and a link share the name "tool" (as example-robot-data's so100 with "gripper"):
     Pinocchio's buildReducedModel refused to lock that joint ("Several frames match"). -->
<robot name="shared_name">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="tool"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="tool">
    <inertial><mass value="1.0"/><origin xyz="0.1 0 0"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="tool" type="revolute">
    <parent link="tool"/><child link="jaw"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
  <link name="jaw">
    <inertial><mass value="0.5"/><origin xyz="0.05 0 0.02"/>
      <inertia ixx="0.002" iyy="0.003" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
