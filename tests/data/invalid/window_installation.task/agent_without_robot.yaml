# invalid: an agent given a model key, not robot
# field: agents.arm.robot
# The two-robot window installation of the DRL paper (Deep Reinforcement Learning-based Construction Robots
# Collaboration for Sequential Tasks): a UGV carries a window panel from a random start to a goal beside a fixed
# KUKA LBR iiwa, which picks it off the UGV and installs it in an opening. Loaded by sim.window_installation.task (the key
# `scene` says which world builds it). Lengths in m, angles in degrees, times in s.
name: window_installation
scene: window_installation  
agents:                        # each robot runs its own policy; to each, the other is another agent
  ugv: {robot: ugv}
  arm: {model: kuka_iiwa}
rates: {physics_hz: 240, solver_iterations: 15, record_hz: 10, tick_hz: 10}
timeout: 60
contact_tolerance: 0.005
arm:
  base: [0.0, 0.0, 0.0]        # the iiwa's base on the floor
  configuration: home          # its initial posture (robot_models/kuka_iiwa: joints 4 and 6 at 1.57, -1.57 rad)
ugv:
  place: goal                  # the UGV's place at the goal (a location of robot_models/ugv), deck centre there
  start_x: [-5.0, -3.0]        # the start area, uniform (away from the goal)
  start_y: [-2.0, 2.0]
  start_yaw: [-180.0, 180.0]
goal:                          # the goal area: the window's centre must come within `radius` of `centre` (x, y)
  centre: [0.0, -0.62]
  radius: 0.10
window:
  size: [0.50, 0.40, 0.03]     # length, width, thickness
  mass: 2.0
  offset_x: [-0.05, 0.05]      # its place on the UGV's deck, uniform (as the paper randomises it for the arm)
  offset_y: [-0.05, 0.05]
  yaw: [-10.0, 10.0]
wall:
  front_x: 0.60                # the face towards the arm
  thickness: 0.06
  y: [-0.25, 0.85]
  height: 1.30
opening:                       # the target: the window's centre when installed (upright, its length along y)
  centre_y: 0.25
  centre_z: 0.75
  clearance: 0.015             # each side between the window and the opening
  lip: 0.02                    # the stop at the far face, overlapping the window's edges
tolerance:
  install: 0.01                # the window's centre to the target (the paper's install criterion)
  angle: 2.0
  latch: 0.004                 # the opening's latches catch a window this near its seat (and 1.5 degrees)
  arrive_speed: 0.01           # m/s: the UGV has arrived once at rest in the goal area
