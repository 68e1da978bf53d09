# Written for the experiments, not shipped: the worker fetches the nail gun first (left hand), then the panel.
name: gun_first
description: gun in the left hand first, then the panel to the cup, four nails, the robot releases
release_after_nails: 4
steps:
  - walk: gun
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
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: left}
finally:
  - walk: [aisle, idle]
