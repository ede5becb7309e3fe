<?xml version="1.0" encoding="UTF-8"?>
<robot name="机器人🤖">
  <link name="base🦾"/>
  <link name="arm😀"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="手"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="关节1" type="revolute"><parent link="base🦾"/><child link="arm😀"/><origin xyz="0.1 0 0" /><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j🤖" type="revolute"><parent link="arm😀"/><child link="手"/><origin xyz="0.1 0 0" /><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
