<?xml version="1.0"?>
<!-- Reproducer: a link with two parents; refused saying so, was "does not descend from base". -->
<robot name="two_parents">
  <link name="base"/>
  <link name="other"/>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="other"/><child link="tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
