# invalid: steps: [] (at least one)
# field: steps
name: tiny
description: hand-over, four nails, the robot releases
release_after_nails: 4
steps: []
unused:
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
