# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: long pauses between steps (thinking, checking), panel first.
name: slow_and_pausing
description: panel first with long pauses after the hand-over and before and between the nails
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pause: 2.0
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - pause: 1.5
  - let_go: {hand: right}
  - walk: watch
  - wait: panel_at_slot
  - pause: 3.0
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 2
  - pause: 2.5
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
