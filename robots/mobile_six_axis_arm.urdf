<?xml version="1.0"?>
<!-- A mobile manipulator (our own dimensions and masses): an omnidirectional base that moves in
     the plane (a URDF planar joint: x, y and yaw, unbounded, no speed bound) with a 0.6 x 0.5 x
     0.3 m chassis of 40 kg, and robots/six_axis_arm.urdf's six-axis arm mounted on its top,
     0.3 m above the floor, at the chassis' centre. 9 joints for a 6-D task: the three the task
     leaves free are held by the robot's null-space controller. Used by
     scenarios/urdf_mobile_arms_6d.yaml. -->
<robot name="mobile_six_axis_arm">
  <link name="world"/>
  <joint name="base" type="planar">
    <parent link="world"/><child link="chassis"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="chassis">
    <inertial><origin xyz="0 0 0.15"/><mass value="40.0"/>
      <inertia ixx="1.1333" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="2.0333"/></inertial>
    <collision><origin xyz="0 0 0.15"/>
      <geometry><box size="0.6 0.5 0.3"/></geometry></collision>
  </link>
  <joint name="mount" type="fixed">
    <parent link="chassis"/><child link="base_link"/>
    <origin xyz="0 0 0.3"/>
  </joint>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.04"/><mass value="4.0"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0113"/></inertial>
  </link>
  <link name="shoulder">
    <inertial><origin xyz="0 0 0"/><mass value="3.7"/>
      <inertia ixx="0.0103" ixy="0" ixz="0" iyy="0.0103" iyz="0" izz="0.0067"/></inertial>
    <collision><origin xyz="0 0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <link name="upper_arm">
    <inertial><origin xyz="0 0 0.2125"/><mass value="8.4"/>
      <inertia ixx="0.1339" ixy="0" ixz="0" iyy="0.1339" iyz="0" izz="0.0151"/></inertial>
    <collision><origin xyz="0 0 0.2125"/>
      <geometry><cylinder radius="0.06" length="0.5"/></geometry></collision>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0 0 0.196"/><mass value="2.33"/>
      <inertia ixx="0.0312" ixy="0" ixz="0" iyy="0.0312" iyz="0" izz="0.0041"/></inertial>
    <collision><origin xyz="0 0 0.196"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry></collision>
  </link>
  <link name="wrist1">
    <inertial><origin xyz="0 0.093 0"/><mass value="1.22"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0022" iyz="0" izz="0.0026"/></inertial>
  </link>
  <link name="wrist2">
    <inertial><origin xyz="0 0 0.095"/><mass value="1.22"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0026" iyz="0" izz="0.0022"/></inertial>
  </link>
  <link name="wrist3">
    <inertial><origin xyz="0 0.07 0"/><mass value="0.19"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.089"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14" effort="150"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.136 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14" effort="150"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 -0.120 0.425"/><axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.14" effort="150"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/><child link="wrist1"/>
    <origin xyz="0 0 0.392"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14" effort="28"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist1"/><child link="wrist2"/>
    <origin xyz="0 0.093 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14" effort="28"/>
  </joint>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist2"/><child link="wrist3"/>
    <origin xyz="0 0 0.095"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14" effort="28"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="wrist3"/><child link="tool0"/>
    <origin xyz="0 0.082 0"/>
  </joint>
</robot>
