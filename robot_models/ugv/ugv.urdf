<?xml version="1.0"?>
<!--
  A simplified four-wheeled UGV (after the DRL window-installation paper): a flat deck on four wheels, the front two
  steered (Ackermann). Primitives only.
  Joint order: base_x, base_y, base_yaw (planar virtual base: the vehicle's pose on the floor, driven by its
  steering kinematics in skills.vehicle), then steer_left, steer_right (the front wheels' steering angles).
  The chassis link frame lies on the floor under the deck centre; the deck
  top is 0.30 m above the floor, the wheels clear the floor by 1 mm (the virtual base carries the vehicle).
-->
<robot name="ugv">
  <material name="yellow"><color rgba="0.95 0.75 0.1 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>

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
    <inertial><origin xyz="0 0 0.2"/><mass value="40"/><inertia ixx="1.4" ixy="0" ixz="0" iyy="3.5" iyz="0" izz="4.5"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><box size="1.0 0.6 0.2"/></geometry><material name="yellow"/></visual>
    <collision><origin xyz="0 0 0.2"/><geometry><box size="1.0 0.6 0.2"/></geometry></collision>
  </link>
  <link name="wheel_rear_left">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry><material name="dark"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision>
  </link>
  <link name="wheel_rear_right">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry><material name="dark"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision>
  </link>
  <link name="wheel_front_left">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry><material name="dark"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision>
  </link>
  <link name="wheel_front_right">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry><material name="dark"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision>
  </link>

  <joint name="base_x" type="prismatic">
    <parent link="world"/><child link="base_x_link"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="20000" velocity="5"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/><axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="20000" velocity="5"/>
  </joint>
  <joint name="base_yaw" type="revolute">
    <parent link="base_y_link"/><child link="chassis"/><axis xyz="0 0 1"/>
    <limit lower="-12.57" upper="12.57" effort="20000" velocity="5"/>
  </joint>
  <joint name="rear_left" type="fixed">
    <parent link="chassis"/><child link="wheel_rear_left"/><origin xyz="-0.35 0.34 0.101"/>
  </joint>
  <joint name="rear_right" type="fixed">
    <parent link="chassis"/><child link="wheel_rear_right"/><origin xyz="-0.35 -0.34 0.101"/>
  </joint>
  <joint name="steer_left" type="revolute">
    <parent link="chassis"/><child link="wheel_front_left"/><origin xyz="0.35 0.34 0.101"/><axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="3"/>
  </joint>
  <joint name="steer_right" type="revolute">
    <parent link="chassis"/><child link="wheel_front_right"/><origin xyz="0.35 -0.34 0.101"/><axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="3"/>
  </joint>
</robot>
