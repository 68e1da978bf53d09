<?xml version="1.0"?>
<!--
  Mobile manipulator for wall-panel installation: primitives only.
  Joint order: base_x, base_y, base_yaw (planar virtual base, finite yaw limits),
  shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3, then the suction cup (fixed) and tool0 (fixed).
  The chassis link frame lies on the floor (z=0) under the chassis centre; the chassis box floats 5 cm above it.
  tool0 sits on the cup face; its +z axis points out of the cup.
  Limits here are wide safety limits; the YAML beside this file holds the operating limits.
-->
<robot name="mobile_manipulator">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>

  <link name="world">
    <inertial><mass value="0.001"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <link name="base_x_link">
    <inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <link name="base_y_link">
    <inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <link name="chassis">
    <inertial>
      <origin xyz="0.03 0 0.3" rpy="0 0 0"/>
      <mass value="150"/>
      <inertia ixx="6.5" ixy="0" ixz="0" iyy="10.0" iyz="0" izz="12.5"/>
    </inertial>
    <visual><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><box size="0.8 0.6 0.4"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><box size="0.8 0.6 0.4"/></geometry></collision>
    <visual><origin xyz="0.25 0 0.675" rpy="0 0 0"/><geometry><box size="0.2 0.2 0.45"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0.25 0 0.675" rpy="0 0 0"/><geometry><box size="0.2 0.2 0.45"/></geometry></collision>
  </link>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0.065"/><mass value="7"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial>
    <visual><origin xyz="0 0 0.065"/><geometry><cylinder radius="0.075" length="0.13"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.065"/><geometry><cylinder radius="0.075" length="0.13"/></geometry></collision>
  </link>
  <link name="upper_arm_link">
    <inertial><origin xyz="0 0 0.305"/><mass value="12"/><inertia ixx="0.38" ixy="0" ixz="0" iyy="0.38" iyz="0" izz="0.022"/></inertial>
    <visual><origin xyz="0 0 0.305"/><geometry><cylinder radius="0.06" length="0.61"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.305"/><geometry><cylinder radius="0.06" length="0.61"/></geometry></collision>
  </link>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0.285"/><mass value="6"/><inertia ixx="0.166" ixy="0" ixz="0" iyy="0.166" iyz="0" izz="0.0075"/></inertial>
    <visual><origin xyz="0 0 0.285"/><geometry><cylinder radius="0.05" length="0.57"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.285"/><geometry><cylinder radius="0.05" length="0.57"/></geometry></collision>
  </link>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0 0.06"/><mass value="2"/><inertia ixx="0.0034" ixy="0" ixz="0" iyy="0.0034" iyz="0" izz="0.002"/></inertial>
    <visual><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.045" length="0.12"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
  </link>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="2"/><inertia ixx="0.0027" ixy="0" ixz="0" iyy="0.0027" iyz="0" izz="0.002"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.045" length="0.10"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.045" length="0.10"/></geometry></collision>
  </link>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0.045 0" rpy="-1.5707963267948966 0 0"/><mass value="1"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0.045 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.09"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0.045 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.09"/></geometry></collision>
  </link>
  <link name="suction_cup">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/><inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0009"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.06" length="0.1"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
  </link>
  <link name="tool0">
    <inertial><mass value="0.001"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>

  <joint name="base_x" type="prismatic">
    <parent link="world"/><child link="base_x_link"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="10000" velocity="1.0"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="10000" velocity="1.0"/>
  </joint>
  <joint name="base_yaw" type="revolute">
    <parent link="base_y_link"/><child link="chassis"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10000" velocity="1.5"/>
  </joint>
  <joint name="shoulder_pan" type="revolute">
    <parent link="chassis"/><child link="shoulder_link"/><origin xyz="0.25 0 0.9"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1500" velocity="2.0"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/><origin xyz="0 0 0.13"/><axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1500" velocity="2.0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/><origin xyz="0 0 0.61"/><axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="800" velocity="2.0"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/><origin xyz="0 0 0.57"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="300" velocity="3.0"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/><origin xyz="0 0 0.12"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="300" velocity="3.0"/>
  </joint>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/><origin xyz="0 0 0.10"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="300" velocity="3.0"/>
  </joint>
  <joint name="suction_cup_mount" type="fixed">
    <parent link="wrist_3_link"/><child link="suction_cup"/><origin xyz="0 0.09 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="suction_cup"/><child link="tool0"/><origin xyz="0 0 0.1"/>
  </joint>
</robot>
