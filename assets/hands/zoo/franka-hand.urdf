<?xml version="1.0" ?>
<!-- dexplan zoo: a long-finger parallel hand of the Franka Hand class, laid out as
     franka_description ships hand.urdf: a flange link, the hand rotated -45 deg about the flange
     z axis, two prismatic fingers 58.4 mm above the flange (finger_joint2 mimics finger_joint1),
     a fixed TCP frame 103.4 mm above the flange. Data sheet (Franka Emika, "Franka Hand" product
     sheet / Panda datasheet): stroke 80 mm (40 mm per finger, opening 0-80 mm), continuous grasp
     force 70 N, maximum 140 N, mass 0.73 kg. Fingers are 53.5 mm long with an 18 mm pad at the
     tip (overlapping the finger body by 1 mm); the pads touch at q = 0 (closed). No sidecar: fingers, pads and opening are inferred. -->
<robot name="franka-hand">
  <link name="flange"/>
  <joint name="hand_joint" type="fixed">
    <parent link="flange"/><child link="hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.785398163397"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.73"/><inertia ixx="3e-3" ixy="0" ixz="0" iyy="2.5e-4" iyz="0" izz="3e-3"/></inertial>
    <visual><origin xyz="0 0 0.029" rpy="0 0 0"/><geometry><box size="0.062 0.204 0.058"/></geometry></visual>
    <collision><origin xyz="0 0 0.029" rpy="0 0 0"/><geometry><box size="0.062 0.204 0.058"/></geometry></collision>
  </link>
  <link name="leftfinger">
    <inertial><origin xyz="0 0.012 0.027" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-6" ixy="0" ixz="0" iyy="2.4e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0.0135 0.02675" rpy="0 0 0"/><geometry><box size="0.021 0.012 0.0535"/></geometry></visual>
    <collision><origin xyz="0 0.0135 0.02675" rpy="0 0 0"/><geometry><box size="0.021 0.012 0.0535"/></geometry></collision>
    <collision><origin xyz="0 0.00425 0.0445" rpy="0 0 0"/><geometry><box size="0.018 0.0085 0.018"/></geometry></collision>
  </link>
  <link name="rightfinger">
    <inertial><origin xyz="0 -0.012 0.027" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-6" ixy="0" ixz="0" iyy="2.4e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 -0.0135 0.02675" rpy="0 0 0"/><geometry><box size="0.021 0.012 0.0535"/></geometry></visual>
    <collision><origin xyz="0 -0.0135 0.02675" rpy="0 0 0"/><geometry><box size="0.021 0.012 0.0535"/></geometry></collision>
    <collision><origin xyz="0 -0.00425 0.0445" rpy="0 0 0"/><geometry><box size="0.018 0.0085 0.018"/></geometry></collision>
  </link>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand"/><child link="leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.3"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand"/><child link="rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0.3"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
    <mimic joint="finger_joint1"/>
  </joint>
  <link name="hand_tcp"/>
  <joint name="hand_tcp_joint" type="fixed">
    <parent link="hand"/><child link="hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
</robot>
