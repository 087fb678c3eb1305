<?xml version="1.0"?>
<!-- dexplan zoo: a two-jaw gripper whose jaws have their own motors (two actuated prismatic
     joints, no mimic), as lab grippers built from two linear servo modules are described.
     Each jaw travels 0-30 mm (opening 0-60 mm), a stroke in the range of small electric jaw
     modules (e.g. SCHUNK EGK 25: 26 mm stroke per jaw, catalogue "EGK Electric 2-finger parallel
     gripper"). The sidecar independent-jaws.toml couples the jaws into one DOF
     ([[coupling]] joints = ["left_jaw", "right_jaw"]), which ISF needs. -->
<robot name="independent-jaws">
  <link name="base_link">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="5e-4" ixy="0" ixz="0" iyy="3e-4" iyz="0" izz="5e-4"/></inertial>
    <visual><origin xyz="0 0 -0.03" rpy="0 0 0"/><geometry><box size="0.05 0.1 0.06"/></geometry></visual>
    <collision><origin xyz="0 0 -0.03" rpy="0 0 0"/><geometry><box size="0.05 0.1 0.06"/></geometry></collision>
  </link>
  <link name="left_jaw_link">
    <inertial><origin xyz="0 0.01 0.02" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.008 0.04"/></geometry></visual>
    <collision><origin xyz="0 0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.008 0.04"/></geometry></collision>
    <collision><origin xyz="0 0.0035 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.007 0.02"/></geometry></collision>
  </link>
  <joint name="left_jaw" type="prismatic">
    <parent link="base_link"/><child link="left_jaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.03" effort="50" velocity="0.1"/>
  </joint>
  <link name="right_jaw_link">
    <inertial><origin xyz="0 -0.01 0.02" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 -0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.008 0.04"/></geometry></visual>
    <collision><origin xyz="0 -0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.008 0.04"/></geometry></collision>
    <collision><origin xyz="0 -0.0035 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.007 0.02"/></geometry></collision>
  </link>
  <joint name="right_jaw" type="prismatic">
    <parent link="base_link"/><child link="right_jaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.03" effort="50" velocity="0.1"/>
  </joint>
</robot>
