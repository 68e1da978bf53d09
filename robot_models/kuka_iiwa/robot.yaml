# yaml-language-server: $schema=../robot.schema.json
# Operating description of the KUKA LBR iiwa of the window-installation task: the URDF shipped with pybullet_data
# (kuka_iiwa/model.urdf), loaded as it is by PyBullet and by Pinocchio. Units: m, rad, s, N. A suction cup sits on
# the flange (link 7); its face is `tool_offset` along the flange's z.
name: kuka_iiwa
urdf: package://pybullet_data/kuka_iiwa/model.urdf
tool_frame: lbr_iiwa_link_7
tool_offset: [0.0, 0.0, 0.06]
suction:
  holding_force: 200.0          # N; the window weighs ~20 N
joints:                         # position [lower, upper] (the URDF's), velocity, acceleration, jerk, effort
  lbr_iiwa_joint_1: {position: [-2.967, 2.967], velocity: 1.2, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                     stop_acceleration: 10.0, stop_jerk: 100.0}
  lbr_iiwa_joint_2: {position: [-2.094, 2.094], velocity: 1.2, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                     stop_acceleration: 10.0, stop_jerk: 100.0}
  lbr_iiwa_joint_3: {position: [-2.967, 2.967], velocity: 1.2, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                     stop_acceleration: 10.0, stop_jerk: 100.0}
  lbr_iiwa_joint_4: {position: [-2.094, 2.094], velocity: 1.2, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                     stop_acceleration: 10.0, stop_jerk: 100.0}
  lbr_iiwa_joint_5: {position: [-2.967, 2.967], velocity: 1.5, acceleration: 4.0, jerk: 20.0, effort: 300.0,
                     stop_acceleration: 12.0, stop_jerk: 120.0}
  lbr_iiwa_joint_6: {position: [-2.094, 2.094], velocity: 1.5, acceleration: 4.0, jerk: 20.0, effort: 300.0,
                     stop_acceleration: 12.0, stop_jerk: 120.0}
  lbr_iiwa_joint_7: {position: [-3.054, 3.054], velocity: 2.0, acceleration: 5.0, jerk: 25.0, effort: 300.0,
                     stop_acceleration: 15.0, stop_jerk: 150.0}
base_joints: []
arm_joints: [lbr_iiwa_joint_1, lbr_iiwa_joint_2, lbr_iiwa_joint_3, lbr_iiwa_joint_4, lbr_iiwa_joint_5,
             lbr_iiwa_joint_6, lbr_iiwa_joint_7]
configurations:
  home: [0.0, 0.0, 0.0, 1.57, 0.0, -1.57, 0.0]     # the paper's initial posture: joints 4 and 6 at 1.57 and -1.57
# What a protective stop's physics needs (robot_models/braking.py; `wrc robot check kuka_iiwa`).
braking:
  fixed_base: true              # bolted to the floor: it cannot tip or skid; only the cup bounds its braking
  # The heaviest load of the task: the window on the cup (sim/window_installation/window_installation.yaml `window`: size
  # [0.50, 0.40, 0.03], mass 2.0).
  load: {name: window, mass: 2.0, size: [0.5, 0.4, 0.03], held: cup}
  cup_safety_factor: 2.0        # suction.holding_force / 2 for inertia + gravity of the load
  # Besides `home`: the arm stretched out horizontally (joint 2 at 90 degrees), the longest lever arms.
  postures:
    reach_out:  [0.0, 1.5707963, 0.0, 0.0, 0.0, 0.0, 0.0]
    reach_bent: [0.0, 1.5707963, 0.0, -0.5, 0.0, 0.5, 0.0]
  sample: {random: 24, seed: 0}  # and 24 postures drawn uniformly within the joint limits
