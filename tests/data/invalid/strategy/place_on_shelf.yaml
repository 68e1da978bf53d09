# invalid: place on a shelf (only on: table)
# field: on_drop.again[2].place.on
name: tiny
description: hand-over, four nails, the robot releases
release_after_nails: 4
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
    - place: {hand: right, on: shelf}
finally:
  - walk: idle
