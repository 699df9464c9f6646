<?xml version="1.0"?>
<!-- A revolute joint with a zero axis: must be refused. -->
<robot name="zero_axis">
  <link name="base"/>
  <link name="l1"/>
  <link name="tip"/>
  <joint name="good" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="no_axis" type="revolute">
    <parent link="l1"/>
    <child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
