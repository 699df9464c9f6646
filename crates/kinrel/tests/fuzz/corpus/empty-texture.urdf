<?xml version="1.0"?>
<!-- Reproducer: an empty <texture/> in a <material>, as in the iCub and Romeo descriptions; accepted (visual-only elements are ignored), was refused with "missing field `filename`". -->
<robot name="textured">
  <material name="skin"><color rgba="1 1 1 1"/><texture/></material>
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry><material name="skin"><texture/></material></visual></link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
