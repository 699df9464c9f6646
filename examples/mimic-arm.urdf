<?xml version="1.0"?>
<!-- A small arm with coupled joints, as people write them with <mimic>: the forearm joint follows
     the elbow (a four-bar or belt coupling, q_forearm = -0.5 q_elbow + 0.1 rad) and a telescopic
     slide follows the shoulder (q_slide = 0.05 m/rad q_shoulder + 0.02 m). Three independent
     joints: shoulder, elbow, wrist. Metres and radians, as URDF is. -->
<robot name="mimic_arm">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/>
  </joint>
  <joint name="forearm" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.25 0 0" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="10" velocity="1"/>
    <mimic joint="elbow" multiplier="-0.5" offset="0.1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="10" velocity="1"/>
    <mimic joint="shoulder" multiplier="0.05" offset="0.02"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="link5"/>
    <child link="tool"/>
    <origin xyz="0.0 0.06 0.08" rpy="0 0.2 0"/>
  </joint>
</robot>
