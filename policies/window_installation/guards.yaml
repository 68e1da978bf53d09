# yaml-language-server: $schema=../../executive/guards/guards.schema.json
# Guards of the window-installation policies (both robots; wrc-executive guard file, see docs/guards.md).
# Two robots share the workspace: neither moves while the other does. The UGV drives only while the arm is still,
# the arm moves only while the UGV is at rest (it does not reach for a window that is still rolling in).
version: 1

parameters:
  still: 0.01 m/s               # a robot this slow counts as at rest

guards:
  arm_still:
    description: The arm is at rest (its elbow and flange slower than `still`) while the UGV drives
    expr: arm_speed <= still
  ugv_still:
    description: The UGV is at rest while the arm moves
    expr: ugv_speed <= still

attach:
  motion: []
  behaviours:
    drive_to: [arm_still]
    pick: [ugv_still]
    install: [ugv_still]
    retract: [ugv_still]
  transitions: {}
