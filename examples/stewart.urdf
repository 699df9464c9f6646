<?xml version="1.0"?>
<!-- A 6-UPS Stewart-Gough platform: base joints at radius 0.50 m (angles [-10, 10, 110, 130, 230, 250] deg), platform joints at
     radius 0.30 m (angles [-50, 50, 70, 170, 190, 290] deg), platform centre 0.70 m above the base at home (all joints 0).
     Each leg: U (legN_u1, legN_u2) - P (legN_act, actuated, along the leg) - S (legN_s1, legN_s2, legN_s3,
     three orthogonal revolutes); the fixed joint legN_platform puts legN_tip at the platform centre with the
     base orientation. -->
<robot name="stewart-6ups">
  <link name="base"/>
  <link name="leg1_u"/>
  <link name="leg1_lower"/>
  <link name="leg1_upper"/>
  <link name="leg1_s_a"/>
  <link name="leg1_s_b"/>
  <link name="leg1_s_c"/>
  <link name="leg1_tip"/>
  <joint name="leg1_u1" type="continuous">
    <parent link="base"/>
    <child link="leg1_u"/>
    <origin xyz="0.492403876506104 -0.08682408883346517 0" rpy="0.44279980394230356 0 -1.125457759158967"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg1_u2" type="continuous">
    <parent link="leg1_u"/>
    <child link="leg1_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg1_act" type="prismatic">
    <parent link="leg1_lower"/>
    <child link="leg1_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg1_s1" type="continuous">
    <parent link="leg1_upper"/>
    <child link="leg1_s_a"/>
    <origin xyz="0 0 0.7747171529431283" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg1_s2" type="continuous">
    <parent link="leg1_s_a"/>
    <child link="leg1_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg1_s3" type="continuous">
    <parent link="leg1_s_b"/>
    <child link="leg1_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg1_platform" type="fixed">
    <parent link="leg1_s_c"/>
    <child link="leg1_tip"/>
    <origin xyz="-0.29046528326356696 -0.06779629331454522 0.03214936751203583" rpy="-0.20149827211447163 0.3970287823039751 1.0847914921379354"/>
  </joint>
  <link name="leg2_u"/>
  <link name="leg2_lower"/>
  <link name="leg2_upper"/>
  <link name="leg2_s_a"/>
  <link name="leg2_s_b"/>
  <link name="leg2_s_c"/>
  <link name="leg2_tip"/>
  <joint name="leg2_u1" type="continuous">
    <parent link="base"/>
    <child link="leg2_u"/>
    <origin xyz="0.492403876506104 0.08682408883346517 0" rpy="0.44279980394230356 0 -2.0161348944308264"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg2_u2" type="continuous">
    <parent link="leg2_u"/>
    <child link="leg2_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg2_act" type="prismatic">
    <parent link="leg2_lower"/>
    <child link="leg2_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg2_s1" type="continuous">
    <parent link="leg2_upper"/>
    <child link="leg2_s_a"/>
    <origin xyz="0 0 0.7747171529431283" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg2_s2" type="continuous">
    <parent link="leg2_s_a"/>
    <child link="leg2_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg2_s3" type="continuous">
    <parent link="leg2_s_b"/>
    <child link="leg2_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg2_platform" type="fixed">
    <parent link="leg2_s_c"/>
    <child link="leg2_tip"/>
    <origin xyz="0.29046528326356696 -0.06779629331454522 0.03214936751203583" rpy="0.20149827211447163 0.3970287823039751 2.0568011614518578"/>
  </joint>
  <link name="leg3_u"/>
  <link name="leg3_lower"/>
  <link name="leg3_upper"/>
  <link name="leg3_s_a"/>
  <link name="leg3_s_b"/>
  <link name="leg3_s_c"/>
  <link name="leg3_tip"/>
  <joint name="leg3_u1" type="continuous">
    <parent link="base"/>
    <child link="leg3_u"/>
    <origin xyz="-0.17101007166283436 0.4698463103929542 0" rpy="0.44279980394230367 0 0.9689373432342285"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg3_u2" type="continuous">
    <parent link="leg3_u"/>
    <child link="leg3_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg3_act" type="prismatic">
    <parent link="leg3_lower"/>
    <child link="leg3_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg3_s1" type="continuous">
    <parent link="leg3_upper"/>
    <child link="leg3_s_a"/>
    <origin xyz="0 0 0.7747171529431284" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg3_s2" type="continuous">
    <parent link="leg3_s_a"/>
    <child link="leg3_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg3_s3" type="continuous">
    <parent link="leg3_s_b"/>
    <child link="leg3_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg3_platform" type="fixed">
    <parent link="leg3_s_c"/>
    <child link="leg3_tip"/>
    <origin xyz="-0.29046528326356696 -0.06779629331454522 0.03214936751203583" rpy="-0.26229793574090526 -0.3609700668353026 -0.9208086473155246"/>
  </joint>
  <link name="leg4_u"/>
  <link name="leg4_lower"/>
  <link name="leg4_upper"/>
  <link name="leg4_s_a"/>
  <link name="leg4_s_b"/>
  <link name="leg4_s_c"/>
  <link name="leg4_tip"/>
  <joint name="leg4_u1" type="continuous">
    <parent link="base"/>
    <child link="leg4_u"/>
    <origin xyz="-0.3213938048432697 0.383022221559489 0" rpy="0.44279980394230367 0 0.07826020796236935"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg4_u2" type="continuous">
    <parent link="leg4_u"/>
    <child link="leg4_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg4_act" type="prismatic">
    <parent link="leg4_lower"/>
    <child link="leg4_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg4_s1" type="continuous">
    <parent link="leg4_upper"/>
    <child link="leg4_s_a"/>
    <origin xyz="0 0 0.7747171529431284" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg4_s2" type="continuous">
    <parent link="leg4_s_a"/>
    <child link="leg4_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg4_s3" type="continuous">
    <parent link="leg4_s_b"/>
    <child link="leg4_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg4_platform" type="fixed">
    <parent link="leg4_s_c"/>
    <child link="leg4_tip"/>
    <origin xyz="0.29046528326356696 -0.06779629331454523 0.03214936751203584" rpy="-0.4416141704681128 -0.03350427278278169 -0.07073893560098608"/>
  </joint>
  <link name="leg5_u"/>
  <link name="leg5_lower"/>
  <link name="leg5_upper"/>
  <link name="leg5_s_a"/>
  <link name="leg5_s_b"/>
  <link name="leg5_s_c"/>
  <link name="leg5_tip"/>
  <joint name="leg5_u1" type="continuous">
    <parent link="base"/>
    <child link="leg5_u"/>
    <origin xyz="-0.32139380484326974 -0.38302222155948895 0" rpy="0.44279980394230356 0 3.063332445627424"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg5_u2" type="continuous">
    <parent link="leg5_u"/>
    <child link="leg5_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg5_act" type="prismatic">
    <parent link="leg5_lower"/>
    <child link="leg5_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg5_s1" type="continuous">
    <parent link="leg5_upper"/>
    <child link="leg5_s_a"/>
    <origin xyz="0 0 0.7747171529431283" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg5_s2" type="continuous">
    <parent link="leg5_s_a"/>
    <child link="leg5_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg5_s3" type="continuous">
    <parent link="leg5_s_b"/>
    <child link="leg5_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg5_platform" type="fixed">
    <parent link="leg5_s_c"/>
    <child link="leg5_tip"/>
    <origin xyz="-0.29046528326356696 -0.06779629331454534 0.03214936751203589" rpy="0.4416141704681127 -0.033504272782781765 -3.070853717988807"/>
  </joint>
  <link name="leg6_u"/>
  <link name="leg6_lower"/>
  <link name="leg6_upper"/>
  <link name="leg6_s_a"/>
  <link name="leg6_s_b"/>
  <link name="leg6_s_c"/>
  <link name="leg6_tip"/>
  <joint name="leg6_u1" type="continuous">
    <parent link="base"/>
    <child link="leg6_u"/>
    <origin xyz="-0.17101007166283427 -0.4698463103929542 0" rpy="0.44279980394230367 0 2.1726553103555646"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg6_u2" type="continuous">
    <parent link="leg6_u"/>
    <child link="leg6_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg6_act" type="prismatic">
    <parent link="leg6_lower"/>
    <child link="leg6_upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-0.25" upper="0.25" effort="100" velocity="10"/>
  </joint>
  <joint name="leg6_s1" type="continuous">
    <parent link="leg6_upper"/>
    <child link="leg6_s_a"/>
    <origin xyz="0 0 0.7747171529431284" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
  </joint>
  <joint name="leg6_s2" type="continuous">
    <parent link="leg6_s_a"/>
    <child link="leg6_s_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
  </joint>
  <joint name="leg6_s3" type="continuous">
    <parent link="leg6_s_b"/>
    <child link="leg6_s_c"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
  </joint>
  <joint name="leg6_platform" type="fixed">
    <parent link="leg6_s_c"/>
    <child link="leg6_tip"/>
    <origin xyz="0.290465283263567 -0.06779629331454518 0.03214936751203581" rpy="0.26229793574090526 -0.3609700668353026 -2.2207840062742688"/>
  </joint>
</robot>
