<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/>
    <mass value="2"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
