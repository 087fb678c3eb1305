<?xml version="1.0" encoding="utf-8"?>
<!-- Test fixture in the style of vendor-exported URDFs (SolidWorks/xacro output):
     package:// mesh paths, mm meshes with scale, materials, transmissions, gazebo tags,
     a mimic finger and a fixed tool frame. -->
<robot name="vendor_gripper" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="black">
    <color rgba="0.1 0.1 0.1 1.0"/>
  </material>
  <link name="world_adapter"/>
  <joint name="adapter_joint" type="fixed">
    <parent link="world_adapter"/>
    <child link="gripper_base_link"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base_link">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.1e-4" ixy="0" ixz="0" iyy="6.3e-5" iyz="0" izz="1.3e-4"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://vendor_gripper/meshes/base_link.stl" scale="0.001 0.001 0.001"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://vendor_gripper/meshes/base_link.stl" scale="0.001 0.001 0.001"/>
      </geometry>
    </collision>
  </link>
  <link name="finger_left_link">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="3.5e-6" ixy="0" ixz="0" iyy="3.5e-6" iyz="0" izz="2.7e-7"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://vendor_gripper/meshes/finger.obj" scale="0.001 0.001 0.001"/>
      </geometry>
      <material name="">
        <color rgba="0.7 0.7 0.7 1"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <mesh filename="../meshes/finger.obj" scale="0.001 0.001 0.001"/>
      </geometry>
    </collision>
  </link>
  <link name="finger_right_link">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="3.5e-6" ixy="0" ixz="0" iyy="3.5e-6" iyz="0" izz="2.7e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 3.14159265"/>
      <geometry>
        <mesh filename="package://vendor_gripper/meshes/finger.obj" scale="0.001 0.001 0.001"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 3.14159265"/>
      <geometry>
        <mesh filename="package://vendor_gripper/meshes/finger.obj" scale="0.001 0.001 0.001"/>
      </geometry>
    </collision>
  </link>
  <link name="tool_frame"/>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base_link"/>
    <child link="finger_left_link"/>
    <origin xyz="0 0.005 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.02" effort="20" velocity="0.05"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base_link"/>
    <child link="finger_right_link"/>
    <origin xyz="0 -0.005 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.02" effort="20" velocity="0.05"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="gripper_base_link"/>
    <child link="tool_frame"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <transmission name="finger_left_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="finger_left_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="finger_left_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <gazebo reference="finger_left_link">
    <mu1>1.0</mu1>
    <mu2>1.0</mu2>
    <material>Gazebo/Grey</material>
  </gazebo>
  <gazebo>
    <plugin name="mimic_right" filename="libroboticsgroup_gazebo_mimic_joint_plugin.so">
      <joint>finger_left_joint</joint>
      <mimicJoint>finger_right_joint</mimicJoint>
    </plugin>
  </gazebo>
</robot>
