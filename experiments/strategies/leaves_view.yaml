# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: after the hand-over the worker walks off to the idle place (out of the
# robot's camera), stays there, and comes back to watch only later; gun, four nails, release.
name: leaves_view
description: hand-over, walks away out of view for a while, back to watch, gun, 4 nails, release
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: [turn, aisle, idle]
  - pause: 3.0
  - walk: [aisle, watch]
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
