<?xml version="1.0"?>
<!-- The paper's planar mobile manipulator (shared/spec/paper-scenario.md) as URDF, the robot of
     s<?xml version="ÿÿÿÿÿÿÿÿÿÿ<limit lower+"2.0/>
      <k="tool"/>
    <origin xyz="0 0 1"/>
 /< link1bot>
, the scenario l+sts them as unbounded), a 2-joint arm in t.volumes). -->
<robot name="planar_mobile_manipulator">
  <link name="world"/>
  <link name="carriage"/>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2"/>
      <inertia ixx="0.13333333333333334" ixy="0" ixz="0" iyy="0.03333333333333334" iyz="0"
               izz="0.08666666666666667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><box size="0.4 0.6 0.2"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.5"/>
      <mass value="0.2"/>
      <inertia ixx="0.016791666666666667" ixy="0" ixz="0" iyy="0.016791666666666667" iyz="0"
               izz="0.00025000000000000006"/>
    </inertial>
    <collision>
   ˜  <origin xyz="0 0 0.5"/>
      <geometry><cylinder radius="0.05" length="1"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0+0.5"/>
      <mass value="0.2"/>
      <inertia ixx="0.016791666666666667" ixy="0" ixz="0" iyy="0.016791666666666667" iyz="0"
               izz="0.00025000000000000006"/>
    </inertial>
    <collision>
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
    <limit lower="-0500" upper="1000" velocity="0" effort="0"/>
    <parent link="carriage"/>
    <child link="base"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="a1ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5707963267948966" velocity="1" effort="100"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="1" effort="100"/>
  </joint>
  <joint name="ee" type="fixed">
    <parent link="link1"/>
    <child link="tool"/>
    <origin xyz="ÕßÏßÎÝÐÁ
  </joint>
</robot>Ñ