<?xml version="1.0"?>
<!--
  rapidplan-analyzer demo arm: a six-axis industrial arm with the public main dimensions of an
  ABB IRB 1600-class robot (reach ~1.45 m). Our own model, not a vendor file.
  All joint frames are parallel to the base frame at the zero configuration, which keeps hand FK simple:
    joint_1 about z at (0, 0, 0)           joint_2 about y at (0.150, 0, 0.4865)
    joint_3 about y at (0, 0, 0.700)       joint_4 about x at (0.200, 0, 0)
    joint_5 about y at (0.400, 0, 0)       joint_6 about x at (0.065, 0, 0)
  flange: fixed, rotated +90 deg about y so its z axis points out of the tool plate (ABB/ISO 9409 habit).
  Collision geometry is primitive (cylinders, spheres, boxes) so distance queries stay cheap; the cylinders
  are sized to be checked as capsules (cell.yaml: capsules: true adds the hemispherical end caps).
  Units: metres and radians (URDF convention); cell.yaml is in millimetres and degrees.
-->
<robot name="demo_arm6">
  <link name="base_link">
    <collision><origin xyz="0 0 0.125"/><geometry><box size="0.34 0.34 0.25"/></geometry></collision>
  </link>
  <link name="link_1">
    <collision><origin xyz="0.05 0 0.37"/><geometry><box size="0.34 0.26 0.22"/></geometry></collision>
  </link>
  <link name="link_2">
    <collision><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.085" length="0.70"/></geometry></collision>
  </link>
  <link name="link_3">
    <collision><origin xyz="0.06 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.08" length="0.40"/></geometry></collision>
  </link>
  <link name="link_4">
    <collision><origin xyz="0.13 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.065" length="0.20"/></geometry></collision>
  </link>
  <link name="link_5">
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="link_6">
    <collision><origin xyz="0.0 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.045" length="0.03"/></geometry></collision>
  </link>
  <link name="flange"/>
  <link name="gripper">
    <!-- a parallel gripper body, 160 mm long along the flange z axis -->
    <collision><origin xyz="0 0 0.08"/><geometry><box size="0.08 0.14 0.16"/></geometry></collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1415926536" upper="3.1415926536" effort="1000" velocity="2.6179938780"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.150 0 0.4865"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963268" upper="2.6179938780" effort="1000" velocity="2.7925268032"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.700"/><axis xyz="0 1 0"/>
    <limit lower="-4.2760566674" upper="1.1344640138" effort="1000" velocity="2.9670597284"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.200 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.4906585040" upper="3.4906585040" effort="300" velocity="5.5850536064"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.400 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0071286398" upper="2.0071286398" effort="300" velocity="6.9813170080"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.065 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6.9813170080" upper="6.9813170080" effort="300" velocity="8.0285145592"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="gripper_fixed" type="fixed">
    <parent link="flange"/><child link="gripper"/>
    <origin xyz="0 0 0.015"/>
  </joint>
</robot>
