<?xml version="1.0"?>
<!-- BarrettHand BH8-282 from Barrett's published kinematics: palm 84 mm high (Dw), spread axes 25 mm from the centre (Aw), knuckle offset 50 mm (A1), proximal link 70 mm (A2), distal link 56 mm with the fixed 42 deg bend (phi3). 8 joints, 4 motors: f2_spread mimics f1_spread (opposite axes), each distal joint mimics its proximal joint with ratio 1/3 (140 deg proximal -> 46.7 deg distal). Knuckles carry no geometry (7 links with boxes, N_b = 7 of thesis ch. 6). -->
<robot name="barrett-bh8-282">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.042" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="9.848e-04" ixy="0" ixz="0" iyy="9.848e-04" iyz="0" izz="9.112e-04"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.042" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.084"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.042" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.084"/></geometry>
    </collision>
  </link>
  <link name="f1_knuckle">
    <inertial>
      <origin xyz="-0.025 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.271e-06" ixy="0" ixz="0" iyy="1.208e-05" iyz="0" izz="1.302e-05"/>
    </inertial>
  </link>
  <joint name="f1_spread" type="revolute">
    <parent link="palm"/>
    <child link="f1_knuckle"/>
    <origin xyz="0 0.025 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="3.14159265358979" effort="5" velocity="1"/>
  </joint>
  <link name="f1_proximal">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.604e-05" ixy="0" ixz="0" iyy="4.417e-05" iyz="0" izz="8.542e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
    </collision>
  </link>
  <link name="f1_distal">
    <inertial>
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.810e-05" ixy="0" ixz="0" iyy="1.730e-05" iyz="0" izz="4.040e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
    </collision>
  </link>
  <joint name="f1_proximal_joint" type="revolute">
    <parent link="f1_knuckle"/>
    <child link="f1_proximal"/>
    <origin xyz="-0.05 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44346095279206" effort="5" velocity="1"/>
  </joint>
  <joint name="f1_distal_joint" type="revolute">
    <parent link="f1_proximal"/>
    <child link="f1_distal"/>
    <origin xyz="0 0 0.07" rpy="0 0.733038285837618 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.837758040957278" effort="5" velocity="1"/>
    <mimic joint="f1_proximal_joint" multiplier="0.333333333333333" offset="0"/>
  </joint>
  <link name="f2_knuckle">
    <inertial>
      <origin xyz="-0.025 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.271e-06" ixy="0" ixz="0" iyy="1.208e-05" iyz="0" izz="1.302e-05"/>
    </inertial>
  </link>
  <joint name="f2_spread" type="revolute">
    <parent link="palm"/>
    <child link="f2_knuckle"/>
    <origin xyz="0 -0.025 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.14159265358979" effort="5" velocity="1"/>
    <mimic joint="f1_spread" multiplier="1" offset="0"/>
  </joint>
  <link name="f2_proximal">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.604e-05" ixy="0" ixz="0" iyy="4.417e-05" iyz="0" izz="8.542e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
    </collision>
  </link>
  <link name="f2_distal">
    <inertial>
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.810e-05" ixy="0" ixz="0" iyy="1.730e-05" iyz="0" izz="4.040e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
    </collision>
  </link>
  <joint name="f2_proximal_joint" type="revolute">
    <parent link="f2_knuckle"/>
    <child link="f2_proximal"/>
    <origin xyz="-0.05 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44346095279206" effort="5" velocity="1"/>
  </joint>
  <joint name="f2_distal_joint" type="revolute">
    <parent link="f2_proximal"/>
    <child link="f2_distal"/>
    <origin xyz="0 0 0.07" rpy="0 0.733038285837618 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.837758040957278" effort="5" velocity="1"/>
    <mimic joint="f2_proximal_joint" multiplier="0.333333333333333" offset="0"/>
  </joint>
  <link name="f3_knuckle">
    <inertial>
      <origin xyz="-0.025 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.271e-06" ixy="0" ixz="0" iyy="1.208e-05" iyz="0" izz="1.302e-05"/>
    </inertial>
  </link>
  <joint name="f3_base" type="fixed">
    <parent link="palm"/>
    <child link="f3_knuckle"/>
    <origin xyz="0 0 0" rpy="0 0 3.14159265358979"/>
  </joint>
  <link name="f3_proximal">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.604e-05" ixy="0" ixz="0" iyy="4.417e-05" iyz="0" izz="8.542e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.025 0.07"/></geometry>
    </collision>
  </link>
  <link name="f3_distal">
    <inertial>
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.810e-05" ixy="0" ixz="0" iyy="1.730e-05" iyz="0" izz="4.040e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.028" rpy="0 0 0"/>
      <geometry><box size="0.018 0.022 0.056"/></geometry>
    </collision>
  </link>
  <joint name="f3_proximal_joint" type="revolute">
    <parent link="f3_knuckle"/>
    <child link="f3_proximal"/>
    <origin xyz="-0.05 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44346095279206" effort="5" velocity="1"/>
  </joint>
  <joint name="f3_distal_joint" type="revolute">
    <parent link="f3_proximal"/>
    <child link="f3_distal"/>
    <origin xyz="0 0 0.07" rpy="0 0.733038285837618 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.837758040957278" effort="5" velocity="1"/>
    <mimic joint="f3_proximal_joint" multiplier="0.333333333333333" offset="0"/>
  </joint>
</robot>
