<?xml version="1.0"?>
<!-- Planar two-finger 4-DOF hand (thesis ch. 7-8, Fig. 7.4(a)/8.5(b)): two identical fingers 60 mm apart moving in the palm x-z plane (all axes along palm y), 2 revolute joints each in [-90, 90] deg; proximal 60 mm, distal 50 mm with a hemispherical tip. -->
<robot name="planar-two-finger">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="2.000e-05" ixy="0" ixz="0" iyy="2.600e-04" iyz="0" izz="2.600e-04"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.1 0.02 0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.1 0.02 0.02"/></geometry>
    </collision>
  </link>
  <link name="f1_proximal">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.120637157897848"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="3.860e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="f1_j1" type="revolute">
    <parent link="palm"/>
    <child link="f1_proximal"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f1_distal">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.105892616377"/>
      <inertia ixx="2.376e-05" ixy="0" ixz="0" iyy="2.376e-05" iyz="0" izz="3.389e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.042"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.042" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.042"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.042" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="f1_j2" type="revolute">
    <parent link="f1_proximal"/>
    <child link="f1_distal"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f2_proximal">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.120637157897848"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="3.860e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="f2_j1" type="revolute">
    <parent link="palm"/>
    <child link="f2_proximal"/>
    <origin xyz="0.03 0 0" rpy="0 0 3.14159265358979"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f2_distal">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.105892616377"/>
      <inertia ixx="2.376e-05" ixy="0" ixz="0" iyy="2.376e-05" iyz="0" izz="3.389e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.042"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.042" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.042"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.042" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="f2_j2" type="revolute">
    <parent link="f2_proximal"/>
    <child link="f2_distal"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
</robot>
