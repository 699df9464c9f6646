<?xml version="1.0"?>
<!-- A 3-RUU Delta robot (translational axis arrangement), dimensions of an ABB IRB 360-class picker:
     actuated axes tangent to a circle of radius 0.200 m, platform joints at radius 0.050 m, upper arms 0.350 m,
     forearms 0.800 m. Home (all joints 0): upper arms 30 deg below horizontal, platform centre at z = -0.834312 m.
     Each limb: R (actuated, limbN_act) - U (limbN_elbow1 parallel to the actuated axis, limbN_elbow2) -
     U (limbN_wrist1 parallel to limbN_elbow2, limbN_wrist2 parallel to the actuated axis); the fixed joint
     limbN_platform puts limbN_tip at the platform centre with the base orientation. -->
<robot name="delta-3ruu">
  <link name="base"/>
  <link name="limb1_upper"/>
  <link name="limb1_elbow"/>
  <link name="limb1_forearm"/>
  <link name="limb1_wrist"/>
  <link name="limb1_hand"/>
  <link name="limb1_tip"/>
  <joint name="limb1_act" type="revolute">
    <parent link="base"/>
    <child link="limb1_upper"/>
    <origin xyz="0.2 0 0" rpy="0 0.5235987755982988 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-0.9" upper="1.4" effort="100" velocity="10"/>
  </joint>
  <joint name="limb1_elbow1" type="continuous">
    <parent link="limb1_upper"/>
    <child link="limb1_elbow"/>
    <origin xyz="0.35 0 0" rpy="0 1.649311726242448 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb1_elbow2" type="continuous">
    <parent link="limb1_elbow"/>
    <child link="limb1_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb1_wrist1" type="continuous">
    <parent link="limb1_forearm"/>
    <child link="limb1_wrist"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb1_wrist2" type="continuous">
    <parent link="limb1_wrist"/>
    <child link="limb1_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb1_platform" type="fixed">
    <parent link="limb1_hand"/>
    <child link="limb1_tip"/>
    <origin xyz="0.028319305707784598 0 -0.041207000912818675" rpy="3.141592653589793 -0.9686821517490466 3.141592653589793"/>
  </joint>
  <link name="limb2_upper"/>
  <link name="limb2_elbow"/>
  <link name="limb2_forearm"/>
  <link name="limb2_wrist"/>
  <link name="limb2_hand"/>
  <link name="limb2_tip"/>
  <joint name="limb2_act" type="revolute">
    <parent link="base"/>
    <child link="limb2_upper"/>
    <origin xyz="-0.09999999999999996 0.17320508075688776 0" rpy="0 0.5235987755982988 2.0943951023931953"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-0.9" upper="1.4" effort="100" velocity="10"/>
  </joint>
  <joint name="limb2_elbow1" type="continuous">
    <parent link="limb2_upper"/>
    <child link="limb2_elbow"/>
    <origin xyz="0.35 0 0" rpy="0 1.649311726242448 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb2_elbow2" type="continuous">
    <parent link="limb2_elbow"/>
    <child link="limb2_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb2_wrist1" type="continuous">
    <parent link="limb2_forearm"/>
    <child link="limb2_wrist"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb2_wrist2" type="continuous">
    <parent link="limb2_wrist"/>
    <child link="limb2_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb2_platform" type="fixed">
    <parent link="limb2_hand"/>
    <child link="limb2_tip"/>
    <origin xyz="0.028319305707784598 0 -0.04120700091281867" rpy="2.2415994239641 0.4247247570373319 -1.254753692210786"/>
  </joint>
  <link name="limb3_upper"/>
  <link name="limb3_elbow"/>
  <link name="limb3_forearm"/>
  <link name="limb3_wrist"/>
  <link name="limb3_hand"/>
  <link name="limb3_tip"/>
  <joint name="limb3_act" type="revolute">
    <parent link="base"/>
    <child link="limb3_upper"/>
    <origin xyz="-0.10000000000000009 -0.17320508075688767 0" rpy="0 0.5235987755982988 -2.094395102393196"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-0.9" upper="1.4" effort="100" velocity="10"/>
  </joint>
  <joint name="limb3_elbow1" type="continuous">
    <parent link="limb3_upper"/>
    <child link="limb3_elbow"/>
    <origin xyz="0.35 0 0" rpy="0 1.649311726242448 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb3_elbow2" type="continuous">
    <parent link="limb3_elbow"/>
    <child link="limb3_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb3_wrist1" type="continuous">
    <parent link="limb3_forearm"/>
    <child link="limb3_wrist"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="limb3_wrist2" type="continuous">
    <parent link="limb3_wrist"/>
    <child link="limb3_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="limb3_platform" type="fixed">
    <parent link="limb3_hand"/>
    <child link="limb3_tip"/>
    <origin xyz="0.028319305707784598 0 -0.041207000912818675" rpy="-2.2415994239641 0.42472475703733253 1.2547536922107856"/>
  </joint>
</robot>
