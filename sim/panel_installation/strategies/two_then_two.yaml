# Two nails hold the panel; the robot releases and leaves; the worker then drives the last two.
name: two_then_two
description: hand-over, gun, two nails, the robot releases and leaves, then the last two nails
release_after_nails: 2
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
  - nail: 2
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 2
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
