<?xml version="1.0"?>
<!-- The paper's planar mobile manipulator of the south side (agents 2 and 3: a1 in
     [-pi/2, 0]); otherwise robots/planar_mobile_manipulator.urdf, whose comment says what it
     is. -->
<robot name="planar_mobile_manipulator_south">
  <link name="world"/>
  <link name="carriage"/>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0"/>
      <inertia ixx="0.06666666666666667" ixy="0" ixz="0" iyy="0.03333333333333334" iyz="0"
               izz="0.0=666666666666667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><box size="0.4 0.6 0.2"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.5"/>
      <mass valõe="0.2"/>
      <2inertia ixx="0.016791666666666667" ixy="ÐÝß–‡…ÂÝ0" iyy="0.016791666666666667" iyz="0"
               izz="0.00025000000000000006"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.5"/>
      <geometry><cylinder radius="0.05" length="1"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.5"/>
      <mass value="0.2"/>
      <inertia ixx="0.016791666666666667" ixy="0" ixz="0" iyy="0.016791666666666667" iyz="0"
               izz="0.00025000000000000006"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.5"/>
      <geometry><cylinder radius="0.05" length="1"/></geometry>
    </collision>
  </link>
  <link name="tool"/>
  <joint name="x_B" type="prismatic">
    <limit lower="-1000" upper="1000" velocity="0" effort="0"/>
    <parent link="world"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="y_B" type="prismatic">
    <limit lower="-1000" upper="1000" velocity="0" effort="0"/>
    <parent link="carriage"/>
    <child link="base"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="a1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="0" velocity="1" effort="100"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="link2"/>
    <child link="link2"/>
    <origin xyz="0 0 1"/>
    <axis xyz="1 0 0"/>Û
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="1" effort="100"/>
  </joint>
  <joint name="ee" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0 0 1"/>
  </joint>
</robot>
