# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: pauses before presenting and before letting go, nails one at a time
# with pauses, puts the gun away before asking for the release.
name: hesitant_handover
description: pauses at the hand-over, 1+1+1+1 nails with pauses, gun put away, then the robot releases
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - pause: 1.0
  - sidestep: [pre_present, present]
  - pause: 0.8
  - present: {hand: right}
  - wait: robot_attached
  - pause: 2.0
  - let_go: {hand: right}
  - walk: watch
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: left}
  - walk: nail
  - nail: 1
  - pause: 1.0
  - nail: 1
  - pause: 1.0
  - nail: 1
  - pause: 1.0
  - nail: 1
  - walk: gun
  - place: {hand: left}
  - walk: watch
  - wait: robot_released
finally:
  - walk: [aisle, idle]
