<?xml version="1.0"?>
<!-- Three-finger 9-DOF hand (thesis ch. 7 and 9, Fig. 9.4(b)): fingers 120 deg apart on a 30 mm circle, each with J1 (base flexion), J2 (lateral, same place) and J3 (distal flexion), all in [-90, 90] deg; proximal 50 mm, distal 40 mm with a hemispherical tip, radius 8 mm, density 10000 kg/m^3 as in ch. 8-9. -->
<robot name="three-finger-9dof">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.619e-04" ixy="0" ixz="0" iyy="1.619e-04" iyz="0" izz="3.037e-04"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="f1_knuckle">
  </link>
  <joint name="f1_j1" type="revolute">
    <parent link="palm"/>
    <child link="f1_knuckle"/>
    <origin xyz="0.03 0 0" rpy="0 0 3.14159265358979"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f1_proximal">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.100530964914873"/>
      <inertia ixx="2.255e-05" ixy="0" ixz="0" iyy="2.255e-05" iyz="0" izz="3.217e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="f1_j2" type="revolute">
    <parent link="f1_knuckle"/>
    <child link="f1_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f1_distal">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.0857864233940253"/>
      <inertia ixx="1.281e-05" ixy="0" ixz="0" iyy="1.281e-05" iyz="0" izz="2.745e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="f1_j3" type="revolute">
    <parent link="f1_proximal"/>
    <child link="f1_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f2_knuckle">
  </link>
  <joint name="f2_j1" type="revolute">
    <parent link="palm"/>
    <child link="f2_knuckle"/>
    <origin xyz="-0.015 0.0259807621135332 0" rpy="0 0 5.23598775598299"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f2_proximal">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.100530964914873"/>
      <inertia ixx="2.255e-05" ixy="0" ixz="0" iyy="2.255e-05" iyz="0" izz="3.217e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="f2_j2" type="revolute">
    <parent link="f2_knuckle"/>
    <child link="f2_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f2_distal">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.0857864233940253"/>
      <inertia ixx="1.281e-05" ixy="0" ixz="0" iyy="1.281e-05" iyz="0" izz="2.745e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="f2_j3" type="revolute">
    <parent link="f2_proximal"/>
    <child link="f2_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f3_knuckle">
  </link>
  <joint name="f3_j1" type="revolute">
    <parent link="palm"/>
    <child link="f3_knuckle"/>
    <origin xyz="-0.015 -0.0259807621135331 0" rpy="0 0 7.33038285837618"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f3_proximal">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.100530964914873"/>
      <inertia ixx="2.255e-05" ixy="0" ixz="0" iyy="2.255e-05" iyz="0" izz="3.217e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="f3_j2" type="revolute">
    <parent link="f3_knuckle"/>
    <child link="f3_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
  <link name="f3_distal">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.0857864233940253"/>
      <inertia ixx="1.281e-05" ixy="0" ixz="0" iyy="1.281e-05" iyz="0" izz="2.745e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0076" length="0.032"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="f3_j3" type="revolute">
    <parent link="f3_proximal"/>
    <child link="f3_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267949" upper="1.5707963267949" effort="2" velocity="2"/>
  </joint>
</robot>
