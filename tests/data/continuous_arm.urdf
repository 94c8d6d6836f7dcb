<?xml version="1.0"?>
<!-- A 3-joint arm: a continuous base yaw, a revolute shoulder, a continuous wrist roll.
     tests/test_any_urdf.py compares it with the same arm whose continuous joints are revolute. -->
<robot name="continuous_arm">
  <link name="base_link"/>
  <joint name="yaw" type="continuous">
    <parent link="base_link"/><child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="50" velocity="3"/>
  </joint>
  <link name="turret">
    <inertial><origin xyz="0.02 0.01 0.05"/><mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.025" iyz="0" izz="0.015"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper_arm"/>
    <origin xyz="0 0 0.12" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="upper_arm">
    <inertial><origin xyz="0.2 0 0.01"/><mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0005" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="roll" type="continuous">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.2"/><axis xyz="1 0 0"/>
    <limit effort="20" velocity="4"/>
  </joint>
  <link name="forearm">
    <inertial><origin xyz="0.15 0.03 0.02"/><mass value="1.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/><child link="tool"/><origin xyz="0.3 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
