# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: panel and gun carried together (gun in the left hand), three nails,
# the robot releases and leaves, the last nail.
name: both_then_three
description: panel and gun together, hand-over, 3 nails, release, robot leaves, last nail
release_after_nails: 3
steps:
  - walk: [aisle, gun]
  - pick: {object: gun, hand: left}
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: watch
  - wait: panel_at_slot
  - walk: nail
  - nail: 3
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 1
  - walk: gun
  - place: {hand: left}
finally:
  - walk: [aisle, idle]
