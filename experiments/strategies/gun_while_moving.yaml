# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: the worker fetches the gun while the robot positions the panel, then
# waits at the watching place with the gun in hand; two nails, the release, then the last two.
name: gun_while_moving
description: hand-over, gun fetched while the robot moves, wait with the gun, 2 nails, release, 2 nails
release_after_nails: 2
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: watch
  - wait: panel_at_slot
  - walk: nail
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: nail
  - nail: 2
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
