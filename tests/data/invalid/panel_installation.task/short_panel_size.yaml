# invalid: panel.size of two numbers
# field: panel.size
# The wall-panel installation task: scene geometry, rates, tolerances, safety and the ranges from
# which each episode draws its randomness. Units: m, s, deg, kg, N, Hz. World z up, floor top at z = 0.
name: panel_installation
scene: panel_installation       # the task plugin that builds this world (`wrc tasks`; sim/panel_installation/plugin.py)
robot: mobile_manipulator
panels: 1                       # default number of panels to install (1..4); `wrc record --panels K` overrides
rates:
  physics_hz: 240
  record_hz: 20                 # ground-truth frames written per second of sim time
  perception_hz: 10             # robot observations per second of sim time
timeout: 150.0                  # s of sim time per panel before the episode fails with `timeout`
contact_tolerance: 0.005        # closest-point distance below which two entities are in `contact`
wall:
  front_x: 3.0                  # the wall's room-side face is the plane x = front_x
  thickness: 0.2
  width: 5.0                    # along y, centred on y = 0
  height: 2.6
panel:
  size: [0.02, 0.9]        # thickness (x when installed), width (y), height (z)
  mass: 8.0
  nail_inset: 0.05              # nails go this far in from each panel edge
slots:                          # installed panel centres; panel i goes to slot i
  - [2.99, -1.5, 1.3]
  - [2.99, -0.5, 1.3]
  - [2.99, 0.5, 1.3]
  - [2.99, 1.5, 1.3]
table:
  x: [-0.1, 1.1]
  y: [-3.0, -2.2]
  height: 0.75
stack_centre: [0.42, -2.6]      # panels lie flat on the table, stacked here (panel_0 on top)
nail_gun:
  position: [1.02, -2.6]        # on the table top, beside the stack
  yaw: 180.0                    # its muzzle (local +x) points away from the worker
  size: [0.25, 0.08, 0.12]      # length (x), width, height
  mass: 2.0
places:                         # where the worker stands: [x, y, yaw]; `nail` is relative to the current slot
  table: [0.42, -1.93, -90.0]
  gun: [1.45, -2.6, 180.0]      # east of the table, facing the gun
  aisle: [1.45, -1.93, 0.0]     # the walkway between the table and the robot's receiving location
  watch: [1.9, -3.0, 90.0]      # out of the robot's way (beyond its protective separation distance) while it positions a panel
  turn: [2.2, -2.2, 180.0]      # room to turn round with a panel before sidestepping to the cup
  pre_present: [2.74, -1.75, 180.0]
  present: [2.74, -1.0, 180.0]  # in front of the cup of the robot at its receiving location (the carried panel
                                # stays ~10 cm off the cup until the worker presents it)
  nail: [2.5, -0.62, 0.0]       # + the current slot's y (the aisle side of the slot)
  idle: [0.0, -1.5, 0.0]
  intrude: [2.7, 0.0, 180.0]    # + the current slot's y: between the robot and the slot, in the held panel's way
                                # (only subjects with `intrude_during` go there; see sim/panel_installation/worker.py)
tolerance:
  position: 0.01                # an installed panel within 1 cm ...
  angle: 1.0                    # ... and 1 degree of its slot
  receiving: 0.05               # the robot back within 5 cm of its receiving location at the end
referee:                        # the world's judge of ISO/TS 15066:2016 speed and separation monitoring (sim/referee.py):
                                #   S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r, checked at record_hz on the
                                # robot AND what its cup holds, v_h = max(the person's measured speed, their approach
                                # speed, human_speed); T_s and S_s its own worst-case bound of a stop within the robot's
                                # stop limits (robot.yaml), never the robot's estimate. A check with the robot moving
                                # inside S_p is a violation (the episode ends in safety_stop). Each term is at least the
                                # shipped guard's (tests/sim/test_referee.py).
  reaction_time: 0.1            # T_r (s): sensing + decision + controller latency (ISO/TS 15066 5.5.4)
  intrusion: 0.2                # C (m): reach past the measured body (ISO 13855 intrusion distance; the person's
                                # hands are measured here, so less than ISO 13855's 0.85 m for a reach over a field)
  position_uncertainty: 0.1     # Z_d + Z_r (m): person sensing + robot measurement
  human_speed: 1.6              # the least v_h (m/s): ISO 13855's walking speed
  moving_speed: 0.02            # the robot counts as moving above this speed of its fastest point (robot or load, m/s)
  lookahead: 0.1                # not a term of S_p: how far ahead (s) the variables robot_speed_ahead,
                                # stopping_time_ahead and stopping_distance_ahead look (a guard's horizon: its 1/30 s
                                # period and the 1/20 s monitor, with margin)
camera:
  width: 64
  height: 48
  fov: 75.0                     # vertical field of view
  near: 0.05
  far: 6.0
  offset: [0.0, -0.40, -0.50]   # camera position in the tool frame (tool y points down in the receiving posture):
                                # on a mast 40 cm above and 50 cm behind the cup, so it sees the whole face of the
                                # panel it holds (the nail heads) and, over the panel's top edge, the worker
  pitch: 35.0                   # looks this much below the tool's +z axis (down onto the held panel)
  mode: segmentation            # segmentation (rendered, occlusion included) | frustum (cheap, no occlusion)
randomness:                     # per-episode draws (uniform in [-r, r] unless given as [lo, hi])
  stack_xy: 0.02                # stack centre jitter
  stack_yaw: 3.0                # stack yaw jitter
  gun_xy: 0.03
  gun_yaw: 10.0
