<?xml version="1.0"?>
<!-- A floating-base robot of our own: world -floating-> pelvis, a leg, a waist joint, a torso
     carrying a head and an arm (3 joints) with a hand, a camera and a gripper finger.
     tests/test_any_urdf.py cuts the arm out with chain=("torso", "hand"). -->
<robot name="floating_torso">
  <link name="world"/>
  <joint name="root" type="floating"><parent link="world"/><child link="pelvis"/></joint>
  <link name="pelvis">
    <inertial><mass value="8"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="hip" type="revolute">
    <parent link="pelvis"/><child link="thigh"/><origin xyz="0 0.1 -0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="100" velocity="3"/>
  </joint>
  <link name="thigh">
    <inertial><origin xyz="0 0 -0.2"/><mass value="3"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="waist" type="revolute">
    <parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.2" rpy="0 0.05 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="3"/>
  </joint>
  <link name="torso">
    <inertial><origin xyz="0 0 0.2"/><mass value="10"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="neck" type="continuous">
    <parent link="torso"/><child link="head"/><origin xyz="0 0 0.45"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="3"/>
  </joint>
  <link name="head">
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="shoulder_mount" type="fixed">
    <parent link="torso"/><child link="arm_mount"/><origin xyz="0 -0.2 0.35" rpy="0.3 0 -0.4"/>
  </joint>
  <link name="arm_mount"/>
  <joint name="shoulder" type="revolute">
    <parent link="arm_mount"/><child link="upper_arm"/><origin xyz="0 -0.05 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="60" velocity="3"/>
  </joint>
  <link name="upper_arm">
    <inertial><origin xyz="0 0 -0.15"/><mass value="1.5"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="upper_arm_roll" type="continuous">
    <parent link="upper_arm"/><child link="elbow_link"/><origin xyz="0 0 -0.3"/>
    <axis xyz="0 0 1"/><limit effort="30" velocity="3"/>
  </joint>
  <link name="elbow_link">
    <inertial><origin xyz="0 0 -0.02"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="elbow_link"/><child link="hand"/><origin xyz="0 0 -0.05"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="0.1" effort="30" velocity="3"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 -0.12"/><mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="upper_arm"/><child link="camera"/><origin xyz="0.05 0 -0.1"/>
  </joint>
  <link name="camera">
    <inertial><mass value="0.3"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="finger" type="prismatic">
    <parent link="hand"/><child link="finger_link"/><origin xyz="0 0.02 -0.25"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="finger_link">
    <inertial><origin xyz="0 0 -0.02"/><mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="hand"/><child link="tool"/><origin xyz="0 0 -0.3"/>
  </joint>
  <link name="tool"/>
</robot>
