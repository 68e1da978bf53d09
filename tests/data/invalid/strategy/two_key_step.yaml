# invalid: a step with two keys
# field: steps[0]
name: tiny
description: hand-over, four nails, the robot releases
release_after_nails: 4
steps:
  - walk: [aisle, table]
    pause: 1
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
