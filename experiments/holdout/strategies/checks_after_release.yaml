# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: the panel carried in the left hand and
# presented with it, the gun in the right; four nails, the release; once the robot has gone the worker walks back to
# the wall, gun still in hand, to check the installed panel (2.5 s), and only then puts the gun away.
name: checks_after_release
description: left-hand hand-over, gun (right), 4 nails, release, robot leaves, back to the wall to check, gun away
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: left}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: left}
  - wait: robot_attached
  - let_go: {hand: left}
  - walk: watch
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 4
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - pause: 2.5
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
