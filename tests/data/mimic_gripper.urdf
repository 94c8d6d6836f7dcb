<?xml version="1.0"?>
<!-- Two revolute joints, a gripper of two prismatic fingers (the second mimics the first),
     and a fixed joint carrying a mimic tag (as in example-robot-data's talos_arm). -->
<robot name="mimic_gripper">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="40" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.15 0 0"/><mass value="2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="40" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.12 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <joint name="finger_left" type="prismatic">
    <parent link="l2"/><child link="left"/><origin xyz="0.25 0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="left">
    <inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="finger_right" type="prismatic">
    <parent link="l2"/><child link="right"/><origin xyz="0.25 -0.01 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_left" multiplier="1" offset="0"/>
  </joint>
  <link name="right">
    <inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="pad_joint" type="fixed">
    <parent link="left"/><child link="pad"/><origin xyz="0.01 0 0"/>
    <mimic joint="finger_left" multiplier="1"/>
  </joint>
  <link name="pad"/>
</robot>
