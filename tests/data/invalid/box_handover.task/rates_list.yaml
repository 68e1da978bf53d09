# invalid: rates as a list
# field: rates
# A worker walks in with a box, presents it in the arm's workspace and waits; the fixed KUKA iiwa takes it on its
# suction cup and sets it on the shelf; the worker leaves once the box is out of their hands. Loaded by
# box_handover.task (`scene` names the plugin). Lengths in m, angles in degrees, times in s.
name: box_handover
scene: box_handover
robot: kuka_iiwa
rates: [240, 15, 10, 10]
timeout: 40
contact_tolerance: 0.005
arm:
  base: [0.0, 0.0, 0.0]
  configuration: home
box:
  # length, width, height. The skills plan no collisions of the held box with the arm itself: with the wrist
  # bent as far as these poses need (joint 6 about -1.9 rad), a 0.30 x 0.20 x 0.16 box overlapped the arm's
  # links 4-5 on the way to the shelf (~1.5 cm) and shoved joint 7 off its set-point (install: tracking error);
  # this size clears them by >= 1 cm in every planned pose of the development subjects.
  size: [0.20, 0.15, 0.12]
  mass: 1.0
shelf:
  centre: [0.55, 0.25]         # x, y of its top's centre
  size: [0.40, 0.40]
  height: 0.30                 # its top
  place: [0.55, 0.25]          # where the box's centre is set on it
  tolerance: 0.03              # the box counts as shelved within this (x, y) of its place
handover:                      # the nominal presented box centre
  centre: [0.0, -0.55, 0.48]
workspace:                     # where the arm takes and sets boxes: a cylinder round its base (the relation `within`)
  radius: 1.20
  z: [0.36, 2.00]              # a box carried low passes below it; the worker raises it into it to present it
worker:                        # ranges drawn per subject (uniform), jitter per episode
  start_y: -3.5                # walks in along +y from here, and back out
  start_x: [-0.6, 0.6]
  reach: 0.65                  # the box's centre this far in front of the worker's axis when presented
  walk_speed: [0.7, 1.3]
  present_time: [0.6, 1.4]     # raising the box from the carry pose to the presented one
  pause_before: [0.2, 2.0]     # standing at the hand-over spot before presenting
  pause_after: [0.3, 1.5]      # standing after the box left their hands, before leaving
  jitter: [0.04, 0.04, 0.02]   # the presented box centre, per episode (x, y, z)
  yaw_jitter: 10.0
