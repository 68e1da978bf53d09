# Operating description of the mobile manipulator (the URDF beside it holds the geometry).
# Units: m, rad, s, N. Joint order below is the robot's joint order.
name: mobile_manipulator
urdf: robot.urdf
tool_frame: tool0
suction:
  holding_force: 400.0        # N the cup holds before the panel tears off (an 8 kg panel weighs ~78 N)
joints:                        # position [lower, upper], velocity, acceleration, jerk, effort (motor force/torque)
  # stop_acceleration / stop_jerk: what the drives do in a protective stop (a skill's stop(), i.e. the separation
  # guard's halt); higher than the motion limits, as real controllers brake harder than they plan. Deceleration 4x:
  # chassis 2 m/s^2 (0.2 g) is about half of both wheel-floor friction on a dusty construction floor (mu ~0.5:
  # ~5 m/s^2) and the forward tipping limit with the arm out holding a panel (COM ~0.5 m up, ~0.2 m behind the front
  # edge: ~4 m/s^2), and puts 16 N of inertia on a held 8 kg panel (the cup holds 400 N); arm 8-12 rad/s^2 needs
  # ~400 N m at the shoulder with a panel held out (gravity included), well within its effort, ~10 m/s^2 and ~80 N on
  # the panel at the cup. Jerk 8-10x: full braking within 0.1 s (stop_acceleration / stop_jerk), how fast servo drives
  # build braking torque (milliseconds) with margin for the structure's compliance; the motion limits' jerk is for a
  # smooth ride, not what the drives can do. Optional (default: the motion limits, below which they may not be).
  base_x:        {position: [-5.0, 5.0],   velocity: 0.5, acceleration: 0.5, jerk: 2.0,  effort: 5000.0,
                  stop_acceleration: 2.0, stop_jerk: 20.0}
  base_y:        {position: [-5.0, 5.0],   velocity: 0.5, acceleration: 0.5, jerk: 2.0,  effort: 5000.0,
                  stop_acceleration: 2.0, stop_jerk: 20.0}
  base_yaw:      {position: [-6.2831, 6.2831], velocity: 0.8, acceleration: 1.0, jerk: 4.0, effort: 3000.0,
                  stop_acceleration: 4.0, stop_jerk: 40.0}
  shoulder_pan:  {position: [-6.2831, 6.2831], velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 1500.0,
                  stop_acceleration: 8.0, stop_jerk: 80.0}
  shoulder_lift: {position: [-3.1415, 3.1415], velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 1500.0,
                  stop_acceleration: 8.0, stop_jerk: 80.0}
  elbow:         {position: [-2.9, 2.9],   velocity: 1.0, acceleration: 2.0, jerk: 10.0, effort: 800.0,
                  stop_acceleration: 8.0, stop_jerk: 80.0}
  wrist_1:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 12.0, stop_jerk: 120.0}
  wrist_2:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 12.0, stop_jerk: 120.0}
  wrist_3:       {position: [-6.2831, 6.2831], velocity: 1.5, acceleration: 3.0, jerk: 15.0, effort: 300.0,
                  stop_acceleration: 12.0, stop_jerk: 120.0}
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
