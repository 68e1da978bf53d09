# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: no pauses of its own, gun fetched while the robot moves (left hand),
# three nails in a row, the release, the robot leaves, the last nail after a look from the watching place.
name: quick_three_then_one
description: hand-over, gun (left) while the robot moves, 3 nails, release, robot leaves, last nail
release_after_nails: 3
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: gun
  - pick: {object: gun, hand: left}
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
