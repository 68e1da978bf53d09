# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: two nails, a step back to the watching place to look at the panel, back
# to the wall for the last two; the robot releases at four.
name: nail_walk_nail
description: hand-over, gun, 2 nails, back to watch and look, 2 more nails, release
release_after_nails: 4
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
  - pause: 1.5
  - walk: nail
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
