# Carry the panel and the nail gun together, so the gun need not be fetched again.
name: panel_and_gun
description: panel and gun carried together, hand-over, four nails, then the robot releases
release_after_nails: 4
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
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: left}
finally:
  - walk: [aisle, idle]
