<?xml version="1.0"?>
<!-- Four-finger 12-DOF hand (thesis ch. 7-9, Fig. 9.4(a)): four identical fingers on the sides of a 100 mm square palm, each with J1 (base flexion) in [-10, 135] deg, J2 (lateral) in [-45, 45] deg and J3 (distal flexion) in [-10, 170] deg; proximal 55 mm, distal 45 mm, radius 9 mm, density 10000 kg/m^3 as in ch. 8-9. -->
<robot name="four-finger-12dof">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="4.333e-04" ixy="0" ixz="0" iyy="4.333e-04" iyz="0" izz="8.333e-04"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.02"/></geometry>
    </collision>
  </link>
  <link name="f1_knuckle">
  </link>
  <joint name="f1_j1" type="revolute">
    <parent link="palm"/>
    <child link="f1_knuckle"/>
    <origin xyz="0.04 0 0" rpy="0 0 3.14159265358979"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.35619449019234" effort="2" velocity="2"/>
  </joint>
  <link name="f1_proximal">
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.139957952717425"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="5.668e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
    </collision>
  </link>
  <joint name="f1_j2" type="revolute">
    <parent link="f1_knuckle"/>
    <child link="f1_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163397448" upper="0.785398163397448" effort="2" velocity="2"/>
  </joint>
  <link name="f1_distal">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.122145122371571"/>
      <inertia ixx="2.309e-05" ixy="0" ixz="0" iyy="2.309e-05" iyz="0" izz="4.947e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
    </collision>
  </link>
  <joint name="f1_j3" type="revolute">
    <parent link="f1_proximal"/>
    <child link="f1_distal"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="2" velocity="2"/>
  </joint>
  <link name="f2_knuckle">
  </link>
  <joint name="f2_j1" type="revolute">
    <parent link="palm"/>
    <child link="f2_knuckle"/>
    <origin xyz="0 0.04 0" rpy="0 0 -1.5707963267949"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.35619449019234" effort="2" velocity="2"/>
  </joint>
  <link name="f2_proximal">
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.139957952717425"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="5.668e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
    </collision>
  </link>
  <joint name="f2_j2" type="revolute">
    <parent link="f2_knuckle"/>
    <child link="f2_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163397448" upper="0.785398163397448" effort="2" velocity="2"/>
  </joint>
  <link name="f2_distal">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.122145122371571"/>
      <inertia ixx="2.309e-05" ixy="0" ixz="0" iyy="2.309e-05" iyz="0" izz="4.947e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
    </collision>
  </link>
  <joint name="f2_j3" type="revolute">
    <parent link="f2_proximal"/>
    <child link="f2_distal"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="2" velocity="2"/>
  </joint>
  <link name="f3_knuckle">
  </link>
  <joint name="f3_j1" type="revolute">
    <parent link="palm"/>
    <child link="f3_knuckle"/>
    <origin xyz="-0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.35619449019234" effort="2" velocity="2"/>
  </joint>
  <link name="f3_proximal">
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.139957952717425"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="5.668e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
    </collision>
  </link>
  <joint name="f3_j2" type="revolute">
    <parent link="f3_knuckle"/>
    <child link="f3_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163397448" upper="0.785398163397448" effort="2" velocity="2"/>
  </joint>
  <link name="f3_distal">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.122145122371571"/>
      <inertia ixx="2.309e-05" ixy="0" ixz="0" iyy="2.309e-05" iyz="0" izz="4.947e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
    </collision>
  </link>
  <joint name="f3_j3" type="revolute">
    <parent link="f3_proximal"/>
    <child link="f3_distal"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="2" velocity="2"/>
  </joint>
  <link name="f4_knuckle">
  </link>
  <joint name="f4_j1" type="revolute">
    <parent link="palm"/>
    <child link="f4_knuckle"/>
    <origin xyz="0 -0.04 0" rpy="0 0 1.5707963267949"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.35619449019234" effort="2" velocity="2"/>
  </joint>
  <link name="f4_proximal">
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.139957952717425"/>
      <inertia ixx="3.812e-05" ixy="0" ixz="0" iyy="3.812e-05" iyz="0" izz="5.668e-06"/>
    </inertial>
    <visual name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="proximal">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.055"/></geometry>
    </collision>
  </link>
  <joint name="f4_j2" type="revolute">
    <parent link="f4_knuckle"/>
    <child link="f4_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163397448" upper="0.785398163397448" effort="2" velocity="2"/>
  </joint>
  <link name="f4_distal">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.122145122371571"/>
      <inertia ixx="2.309e-05" ixy="0" ixz="0" iyy="2.309e-05" iyz="0" izz="4.947e-06"/>
    </inertial>
    <visual name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="distal">
      <origin xyz="0 0 0.018" rpy="0 0 0"/>
      <geometry><cylinder radius="0.00855" length="0.036"/></geometry>
    </collision>
    <collision name="tip">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
    </collision>
  </link>
  <joint name="f4_j3" type="revolute">
    <parent link="f4_proximal"/>
    <child link="f4_distal"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="2" velocity="2"/>
  </joint>
</robot>
