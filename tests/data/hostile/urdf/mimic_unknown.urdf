<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="finger" type="prismatic">
    <parent link="a"/>
    <child link="b"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
    <mimic joint="nobody"/>
  </joint>
</robot>
