<?xml version="1.0"?>
<!-- dexplan zoo: the thesis gripper (Fan 2019, ch. 2: customised parallel gripper with curved
     fingertips, jaw width 1-3 cm, d0 = 2 cm) written the way an electric-gripper vendor ships a
     description: a body mesh-free base, one carriage link per jaw on a prismatic joint (the right
     jaw mimics the left), the curved fingertip as a separate link with an OBJ collision mesh.
     Body in the SMC LEHF20 class (SMC catalogue "Electric Gripper 2-Finger Type LEHF": series
     LEHF20, stroke 20 mm both sides (long stroke), body 36 x 78 mm). The fingertip is the inner
     half of a cylinder of radius 6 mm whose innermost line lies at +-q, so the jaw width is 2 q,
     q in [5, 15] mm. No sidecar: fingers, pads and opening are inferred. -->
<robot name="thesis-curved">
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 -0.025" rpy="0 0 0"/><mass value="0.35"/><inertia ixx="2.5e-4" ixy="0" ixz="0" iyy="1.1e-4" iyz="0" izz="2.2e-4"/></inertial>
    <visual><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><box size="0.036 0.078 0.05"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><box size="0.036 0.078 0.05"/></geometry></collision>
  </link>
  <link name="left_carriage">
    <inertial><origin xyz="0 0.009 0.017" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="5e-7"/></inertial>
    <visual><origin xyz="0 0.009 0.017" rpy="0 0 0"/><geometry><box size="0.012 0.006 0.034"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0.009 0.017" rpy="0 0 0"/><geometry><box size="0.012 0.006 0.034"/></geometry></collision>
  </link>
  <joint name="left_jaw" type="prismatic">
    <parent link="base_link"/><child link="left_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.005" upper="0.015" effort="40" velocity="0.05"/>
  </joint>
  <link name="left_fingertip">
    <inertial><origin xyz="0 0.003 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <visual><origin xyz="0 0.006 0" rpy="0 0 0"/><geometry><mesh filename="package://zoo/meshes/thesis-curved-fingertip.obj"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0.006 0" rpy="0 0 0"/><geometry><mesh filename="package://zoo/meshes/thesis-curved-fingertip.obj"/></geometry></collision>
  </link>
  <joint name="left_fingertip_joint" type="fixed">
    <parent link="left_carriage"/><child link="left_fingertip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <link name="right_carriage">
    <inertial><origin xyz="0 -0.009 0.017" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="5e-7"/></inertial>
    <visual><origin xyz="0 -0.009 0.017" rpy="0 0 0"/><geometry><box size="0.012 0.006 0.034"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0.009 0.017" rpy="0 0 0"/><geometry><box size="0.012 0.006 0.034"/></geometry></collision>
  </link>
  <joint name="right_jaw" type="prismatic">
    <parent link="base_link"/><child link="right_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.005" upper="0.015" effort="40" velocity="0.05"/>
    <mimic joint="left_jaw" multiplier="1" offset="0"/>
  </joint>
  <link name="right_fingertip">
    <inertial><origin xyz="0 -0.003 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <visual><origin xyz="0 -0.006 0" rpy="0 0 3.14159265358979"/><geometry><mesh filename="package://zoo/meshes/thesis-curved-fingertip.obj"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0.006 0" rpy="0 0 3.14159265358979"/><geometry><mesh filename="package://zoo/meshes/thesis-curved-fingertip.obj"/></geometry></collision>
  </link>
  <joint name="right_fingertip_joint" type="fixed">
    <parent link="right_carriage"/><child link="right_fingertip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <transmission name="left_jaw_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_jaw"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_jaw_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
