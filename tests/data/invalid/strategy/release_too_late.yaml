# invalid: release_after_nails 5 (a panel has 4 nails)
# field: release_after_nails
name: tiny
description: hand-over, four nails, the robot releases
release_after_nails: 5
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - pick: {object: gun, hand: left}
  - nail: 4
  - pause: 1.5
  - wait: robot_released
  - place: {hand: left}
on_drop:
  again:
    - walk: dropped
    - pick: {object: panel, hand: right}
    - place: {hand: right, on: table}
finally:
  - walk: idle
