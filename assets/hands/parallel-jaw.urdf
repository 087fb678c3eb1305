<?xml version="1.0"?>
<!-- Common flat two-finger parallel gripper (2F-85 class): opening 0-8.5 cm. q = half the opening; right_jaw mimics left_jaw (1 actuated DOF). Flat pads 22 x 50 mm. -->
<robot name="parallel-jaw">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="4.850e-04" ixy="0" ixz="0" iyy="4.850e-04" iyz="0" izz="4.800e-04"/>
    </inertial>
    <visual name="body">
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0.005 0.03" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.285e-05" ixy="0" ixz="0" iyy="1.361e-05" iyz="0" izz="2.467e-06"/>
    </inertial>
    <visual name="knuckle">
      <origin xyz="0 0.008 0.005" rpy="0 0 0"/>
      <geometry><box size="0.02 0.016 0.01"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="pad">
      <origin xyz="0 0.004 0.035" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="knuckle">
      <origin xyz="0 0.008 0.005" rpy="0 0 0"/>
      <geometry><box size="0.02 0.016 0.01"/></geometry>
    </collision>
    <collision name="pad">
      <origin xyz="0 0.004 0.035" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_jaw" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="100" velocity="0.15"/>
  </joint>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 -0.005 0.03" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.285e-05" ixy="0" ixz="0" iyy="1.361e-05" iyz="0" izz="2.467e-06"/>
    </inertial>
    <visual name="knuckle">
      <origin xyz="0 -0.008 0.005" rpy="0 0 0"/>
      <geometry><box size="0.02 0.016 0.01"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="pad">
      <origin xyz="0 -0.004 0.035" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="knuckle">
      <origin xyz="0 -0.008 0.005" rpy="0 0 0"/>
      <geometry><box size="0.02 0.016 0.01"/></geometry>
    </collision>
    <collision name="pad">
      <origin xyz="0 -0.004 0.035" rpy="0 0 0"/>
      <geometry><box size="0.022 0.008 0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_jaw" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="100" velocity="0.15"/>
    <mimic joint="left_jaw" multiplier="1" offset="0"/>
  </joint>
</robot>
