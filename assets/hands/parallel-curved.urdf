<?xml version="1.0"?>
<!-- Parallel-jaw gripper with curved fingertips (thesis ch. 2, SMC LEHF20-class body). Joint value q = half the jaw width (each jaw's distance from the centre plane), so the width d = 2 q is in [1, 3] cm; right_jaw mimics left_jaw (1 actuated DOF). Each curved fingertip is a cylinder of radius 6 mm, axis along palm x, whose innermost line lies at y = +-q; the desired contact surface is its inner half (see parallel-curved.toml). -->
<robot name="parallel-curved">
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="pad"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="2.504e-04" ixy="0" ixz="0" iyy="1.107e-04" iyz="0" izz="2.152e-04"/>
    </inertial>
    <visual name="body">
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.036 0.078 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.036 0.078 0.05"/></geometry>
    </collision>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0.008 0.022" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="3.767e-06" ixy="0" ixz="0" iyy="3.767e-06" iyz="0" izz="4.800e-07"/>
    </inertial>
    <visual name="finger">
      <origin xyz="0 0.009 0.017" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.034"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="curved_pad">
      <origin xyz="0 0.006 0.04" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.006" length="0.012"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="finger">
      <origin xyz="0 0.009 0.017" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.034"/></geometry>
    </collision>
    <collision name="curved_pad">
      <origin xyz="0 0.006 0.04" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.006" length="0.012"/></geometry>
    </collision>
  </link>
  <joint name="left_jaw" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.005" upper="0.015" effort="40" velocity="0.05"/>
  </joint>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 -0.008 0.022" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="3.767e-06" ixy="0" ixz="0" iyy="3.767e-06" iyz="0" izz="4.800e-07"/>
    </inertial>
    <visual name="finger">
      <origin xyz="0 -0.009 0.017" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.034"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="curved_pad">
      <origin xyz="0 -0.006 0.04" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.006" length="0.012"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="finger">
      <origin xyz="0 -0.009 0.017" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.034"/></geometry>
    </collision>
    <collision name="curved_pad">
      <origin xyz="0 -0.006 0.04" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.006" length="0.012"/></geometry>
    </collision>
  </link>
  <joint name="right_jaw" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.005" upper="0.015" effort="40" velocity="0.05"/>
    <mimic joint="left_jaw" multiplier="1" offset="0"/>
  </joint>
</robot>
