# invalid: tool_offset of two numbers
# field: tool_offset
name: tiny_arm
urdf: package://pybullet_data/kuka_iiwa/model.urdf
tool_frame: lbr_iiwa_link_7
tool_offset: [0.0, 0.05]
suction: {holding_force: 150.0}
joints:
  lbr_iiwa_joint_1: {position: [-2.96, 2.96], velocity: 1.7, acceleration: 5.0, jerk: 30.0, effort: 300.0}
  lbr_iiwa_joint_2: {position: [-2.09, 2.09], velocity: 1.7, acceleration: 5.0, jerk: 30.0, effort: 300.0,
                     stop_acceleration: 6.0}
base_joints: []
arm_joints: [lbr_iiwa_joint_1, lbr_iiwa_joint_2]
configurations:
  home: [0.0, 0.5]
