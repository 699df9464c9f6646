<?xml version="1.0"?>
<!-- A floating joint between base and tip (refused), and a revolute joint that alone is fine. -->
<robot name="floating">
  <link name="world"/>
  <link name="base"/>
  <link name="tip"/>
  <joint name="free_flyer" type="floating">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
  </joint>
  <joint name="arm" type="revolute">
    <parent link="base"/>
    <child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
