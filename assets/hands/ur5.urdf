<?xml version="1.0"?>
<!-- UR5 6-axis arm (thesis ch. 10) from its published standard DH parameters: d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823, alpha = (90, 0, 0, 90, -90, 0) deg. Link i's frame is DH frame i-1 rotated by theta_i, so joint i+1's origin is Tz(d_i) Tx(a_i) Rx(alpha_i) and tool0 is DH frame 6. Published link masses; cylinder collision geometry. -->
<robot name="ur5">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="6.458e-03" ixy="0" ixz="0" iyy="6.458e-03" iyz="0" izz="1.125e-02"/>
    </inertial>
    <visual name="base">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="base">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.05"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="5.781e-03" ixy="0" ixz="0" iyy="5.781e-03" iyz="0" izz="6.660e-03"/>
    </inertial>
    <visual name="segment">
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.089159"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.089159"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="1.269e-02" ixy="0" ixz="0" iyy="1.327e-01" iyz="0" izz="1.327e-01"/>
    </inertial>
    <visual name="segment">
      <origin xyz="-0.2125 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.055" length="0.425"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="-0.2125 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.055" length="0.425"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.196125 0 0" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="2.303e-03" ixy="0" ixz="0" iyy="3.032e-02" iyz="0" izz="3.032e-02"/>
    </inertial>
    <visual name="segment">
      <origin xyz="-0.196125 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.045" length="0.39225"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="-0.196125 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.045" length="0.39225"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0.054575" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="1.698e-03" ixy="0" ixz="0" iyy="1.698e-03" iyz="0" izz="9.752e-04"/>
    </inertial>
    <visual name="segment">
      <origin xyz="0 0 0.054575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.10915"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="0 0 0.054575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.10915"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="1.398e-03" ixy="0" ixz="0" iyy="1.398e-03" iyz="0" izz="9.752e-04"/>
    </inertial>
    <visual name="segment">
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.09465"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.09465"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.04115" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="1.636e-04" ixy="0" ixz="0" iyy="1.636e-04" iyz="0" izz="1.151e-04"/>
    </inertial>
    <visual name="segment">
      <origin xyz="0 0 0.04115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.0823"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="segment">
      <origin xyz="0 0 0.04115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.0823"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.15"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.15"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.15"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.15"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.15"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.15"/>
  </joint>
  <link name="tool0">
  </link>
  <joint name="wrist_3_tool0_fixed" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
</robot>
