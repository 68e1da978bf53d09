# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: one tack nail to hold the panel, a long
# look at the wall (3.5 s) to check it is level, two more nails; the robot releases at three and leaves, then the
# last nail.
name: tack_then_release
description: hand-over, gun, 1 tack nail, a long check, 2 nails, release, robot leaves, last nail
release_after_nails: 3
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: watch
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 1
  - pause: 3.5
  - nail: 2
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 1
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
