<robot name="r">
  <link name="world"/>
  <link name="body"/>
  <joint name="free_flyer" type="floating">
    <parent link="world"/>
    <child link="body"/>
  </joint>
</robot>
