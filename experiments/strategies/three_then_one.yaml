# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: three nails, the robot releases and leaves, then the last nail.
name: three_then_one
description: hand-over, gun, three nails, the robot releases and leaves, then the last nail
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
  - nail: 3
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 1
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
