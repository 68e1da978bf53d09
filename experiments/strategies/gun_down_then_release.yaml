# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: two nails, the gun put away, a look from the watching place, then the
# release asked for with empty hands; the robot leaves and the worker fetches the gun again for the last two.
name: gun_down_then_release
description: hand-over, gun, 2 nails, gun put back, release, robot leaves, gun again, 2 nails
release_after_nails: 2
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
  - walk: gun
  - place: {hand: right}
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 2
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
