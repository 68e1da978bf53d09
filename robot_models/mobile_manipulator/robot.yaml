# yaml-language-server: $schema=../robot.schema.json
# Operating description of the mobile manipulator (the URDF beside it holds the geometry).
# Units: m, rad, s, N. Joint order below is the robot's joint order.
name: mobile_manipulator
urdf: robot.urdf
tool_frame: tool0
suction:
  holding_force: 400.0        # N the cup holds before the panel tears off (an 8 kg panel weighs ~78 N)
joints:                        # position [lower, upper], velocity, acceleration, jerk, effort (motor force/torque)
  # stop_acceleration / stop_jerk: what the drives do in a protective stop (a skill's stop(), i.e. the separation
  # guard's halt). The decelerations are bounded by physics (robot_models/braking.py, `wrc robot check`): with the
  # 8 kg panel on the cup, the arm in its worst reachable posture and every joint braking at once, the zero-moment
  # point leaves the support polygon beyond ~1.25x the motion limits (tipping; the cup allows ~1.77x, skidding ~3.3x).
  # They were 4x the motion decelerations (a comment's estimate, before they were checked); now the chassis 1.2x and
  # the arm 1.15x (the bound with a margin of ~9%: at chassis 1.2x the arm may brake at 1.27x). Jerk 8-10x: full
  # braking within a few hundredths of a second (stop_acceleration / stop_jerk), how fast servo drives build braking
  # torque; the motion limits' jerk is for a smooth ride. Optional (default: the motion limits, below which they may
  # not be).
  base_x:        {position: [-5.0, 5.0],   velocity: 0.5, acceleration: 0.5, jerk: 2.0,  effort: 5000.0,
                  stop_acceleration: 0.6, stop_jerk: 20.0}
  base_y:        {position: [-5.0, 5.0],   velocity: 0.5, acceleration: 0.5, jerk: 2.0,  effort: 5000.0,
                  stop_acceleration: 0.6, stop_jerk: 20.0}
  base_yaw:      {position: [-6.2831, 6.2831], velocity: 0.8, acceleration: 1.0, jerk: 4.0, effort: 3000.0,
                  stop_acceleration: 1.2, stop_jerk: 40.0}
  shoulder_pan:  {position: [-6.2831, 6.2831], velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 1500.0,
                  stop_acceleration: 2.3, stop_jerk: 80.0}
  shoulder_lift: {position: [-3.1415, 3.1415], velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 1500.0,
                  stop_acceleration: 2.3, stop_jerk: 80.0}
  elbow:         {position: [-2.9, 2.9],   velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 800.0,
                  stop_acceleration: 2.3, stop_jerk: 80.0}
  wrist_1:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 3.45, stop_jerk: 120.0}
  wrist_2:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 3.45, stop_jerk: 120.0}
  wrist_3:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 3.45, stop_jerk: 120.0}
base_joints: [base_x, base_y, base_yaw]
arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
# Named arm configurations (arm joints, rad). With wrist_1 = -(shoulder_lift + elbow) and wrist_2 = -pi/2 the cup
# faces the chassis' +x horizontally and the tool's x axis points to the chassis' -y: a held panel's long edge
# (along tool x) is horizontal.
configurations:
  home:         [0.0, 0.2, 2.4, -2.6, -1.5707963, 0.0]
  receiving:    [0.0, 0.906683, 1.839327, -2.74601, -1.5707963, 0.0]      # tool0 at (1.14, 0, 1.10) in the chassis frame
  installation: [0.0, 0.779328, 1.530521, -2.309849, -1.5707963, 0.0]     # tool0 at (1.29, 0, 1.30) in the chassis frame
# Named base locations [x, y, yaw] in the world. installation_i puts tool0 (installation configuration) at
# (2.98, -1.5 + i, 1.30) facing +x: the room-side face centre of wall slot i.
locations:
  receiving:      [1.2, -1.0, 0.0]
  installation_0: [1.690000, -1.5, 0.0]
  installation_1: [1.690000, -0.5, 0.0]
  installation_2: [1.690000, 0.5, 0.0]
  installation_3: [1.690000, 1.5, 0.0]
# What a protective stop's physics needs (robot_models/braking.py; `wrc robot check mobile_manipulator` prints the
# bounds; the loader rejects a stop_acceleration above one). Masses and centre of mass come from the URDF (Pinocchio).
braking:
  # Wheel-floor contact points [x, y] in the chassis frame, counter-clockwise. The URDF's chassis floats (no wheel
  # links): assumed, wheels 5 cm inside the corners of the 0.8 x 0.6 m footprint.
  support_polygon: [[0.35, -0.25], [0.35, 0.25], [-0.35, 0.25], [-0.35, -0.25]]
  # Wheel-floor friction: rubber or polyurethane wheels on a dusty construction floor (concrete with dust and
  # debris), mu ~0.5 (assumed: clean dry concrete gives 0.6-0.8, dust lowers it); the skidding bound is mu * g.
  friction: 0.5
  # The heaviest load of the task: the wall panel on the cup (sim/panel_installation/panel_installation.yaml `panel`: size [0.02, 0.9, 0.6],
  # mass 8.0), its 0.9 m edge along the tool's x, 0.6 m along y, 0.02 m thick along z (the tool's z is out of the cup).
  load: {name: panel, mass: 8.0, size: [0.9, 0.6, 0.02], held: cup}
  cup_safety_factor: 2.0        # suction.holding_force / 2 for inertia + gravity of the load
  # Postures besides the named configurations: the arm stretched out horizontally forward, sideways and backwards
  # (the longest lever arms over the support polygon's edges), the cup facing out.
  postures:
    reach_forward: [0.0, 1.5707963, 0.0, 0.0, -1.5707963, 0.0]
    reach_left:    [1.5707963, 1.5707963, 0.0, 0.0, -1.5707963, 0.0]
    reach_right:   [-1.5707963, 1.5707963, 0.0, 0.0, -1.5707963, 0.0]
    reach_back:    [3.1415926, 1.5707963, 0.0, 0.0, -1.5707963, 0.0]
  sample: {random: 24, seed: 0}  # and 24 postures drawn uniformly within the joint limits (each joint within +-pi)
