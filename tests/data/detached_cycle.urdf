<?xml version="1.0"?>
<!-- Links a and b carry each other (a cycle apart from the root link "base"): the URDF
     parser drops them silently; the loader refuses it. -->
<robot name="detached_cycle">
  <link name="base"/>
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="b">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="ja" type="revolute">
    <parent link="b"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="jb" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>
