<?xml version="1.0"?>
<!-- Not well-formed XML: the joint element is never closed. -->
<robot name="broken">
  <link name="base"/>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="tip"/>
    <axis xyz="0 0 1"/>
</robot>
