<?xml version="1.0"?>
<!--
  A test chain for kinrel (metres, radians): joint axes that are not coordinate axes, an axis
  along -z, a prismatic joint, fixed joints inside the chain and at its end, a continuous joint,
  and a side branch off the path. tests/urdf.rs repeats these numbers in an independent hand
  computation (Rodrigues formula); keep both in step.
-->
<robot name="tilted">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="flange"/>
  <link name="tool"/>
  <link name="camera"/>

  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0.1 -0.05 0.3" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="1"/>
  </joint>

  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0.2 0" rpy="0.5 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.25" effort="10" velocity="1"/>
  </joint>

  <joint name="j3" type="fixed">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.05 0 0.1" rpy="0 0.7 -0.4"/>
  </joint>

  <joint name="j4" type="continuous">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.2 0 0" rpy="0 0 0.25"/>
    <axis xyz="0 0 -1"/>
  </joint>

  <joint name="j5" type="revolute">
    <parent link="l4"/>
    <child link="flange"/>
    <origin xyz="0 0 0.15" rpy="-0.3 0.2 0.1"/>
    <axis xyz="0 0.6 -0.8"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/>
  </joint>

  <joint name="j6" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0 0 1.2"/>
  </joint>

  <joint name="camera_mount" type="fixed">
    <parent link="l1"/>
    <child link="camera"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
