<?xml version="1.0"?>
<!-- Two revolute joints and a finger joint that moves a link without <inertial> (as the
     fingers of example-robot-data's Bravo 7): M0 is singular, the link is named at load. -->
<robot name="massless_finger">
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
  <joint name="finger_joint" type="revolute">
    <parent link="l2"/><child link="finger_link"/><origin xyz="0.25 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="1"/>
  </joint>
  <link name="finger_link"><visual><geometry><box size="0.05 0.01 0.01"/></geometry></visual></link>
</robot>
