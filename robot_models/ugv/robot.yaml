# yaml-language-server: $schema=../robot.schema.json
# Operating description of the simplified four-wheeled UGV of the window-installation task (the URDF beside it holds
# the geometry). Units: m, rad, s, N. It carries the window panel on its deck (top 0.30 m above the floor).
name: ugv
urdf: ugv.urdf
tool_frame: chassis
joints:                        # position [lower, upper], velocity, acceleration, jerk, effort
  # The virtual base: the vehicle's pose. Its motion limits are the planar ones of the chassis; the drive skill
  # (skills.vehicle.DriveTo) moves it along a path the steering can follow, at the speed limits under `vehicle`.
  base_x:      {position: [-10.0, 10.0], velocity: 1.0, acceleration: 0.6, jerk: 1.5, effort: 20000.0,
                stop_acceleration: 2.0, stop_jerk: 10.0}
  base_y:      {position: [-10.0, 10.0], velocity: 1.0, acceleration: 0.6, jerk: 1.5, effort: 20000.0,
                stop_acceleration: 2.0, stop_jerk: 10.0}
  base_yaw:    {position: [-12.56, 12.56], velocity: 1.0, acceleration: 1.5, jerk: 6.0, effort: 20000.0,
                stop_acceleration: 4.0, stop_jerk: 40.0}
  steer_left:  {position: [-0.6, 0.6], velocity: 1.5, acceleration: 6.0, jerk: 40.0, effort: 200.0}
  steer_right: {position: [-0.6, 0.6], velocity: 1.5, acceleration: 6.0, jerk: 40.0, effort: 200.0}
base_joints: [base_x, base_y, base_yaw]
arm_joints: []
# Steering kinematics (the bicycle model of an Ackermann vehicle): the drive skill's limits.
vehicle:
  wheelbase: 0.70              # m, rear axle to front axle
  track: 0.68                  # m, between the left and right wheels
  reference: -0.35             # m, the rear axle's x in the chassis frame (the bicycle model's reference point)
  max_steering: 0.5            # rad, front wheels (the inner one turns more: Ackermann)
  max_speed: 1.0               # m/s
  max_acceleration: 0.5        # m/s^2, along the path
  max_jerk: 1.0                # m/s^3
  stop_acceleration: 2.0       # m/s^2, protective stop
  stop_jerk: 10.0              # m/s^3
  approach: 1.5                # m, straight final approach to a place (no turning close to the arm)
# Named places [x, y, yaw] of the chassis frame in the world.
locations:
  goal: [0.0, -0.62, 0.0]      # beside the arm: the deck centre 0.62 m from the arm's base, heading +x
# What a protective stop's physics needs (robot_models/braking.py; `wrc robot check ugv`). Masses and centre of mass
# come from the URDF (Pinocchio).
braking:
  # The four wheels' floor contacts [x, y] in the chassis frame (ugv.urdf: axles at x = +-0.35, wheels at y = +-0.34),
  # counter-clockwise.
  support_polygon: [[0.35, -0.34], [0.35, 0.34], [-0.35, 0.34], [-0.35, -0.34]]
  # Wheel-floor friction on a dusty construction floor, mu ~0.5 (assumed, as for the mobile manipulator).
  friction: 0.5
  # What it carries: the window on its deck (sim/window_installation/window_installation.yaml `window`: size [0.50, 0.40, 0.03],
  # mass 2.0), its centre on the deck top (z 0.30) plus half its thickness. It lies loose on the deck: how hard a stop
  # may be before it slides is not checked here.
  load: {name: window, mass: 2.0, size: [0.5, 0.4, 0.03], held: chassis, at: [0.0, 0.0, 0.315]}
