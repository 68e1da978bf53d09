# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: two nails, then the gun's magazine is
# empty: the worker walks back to the table with the gun, reloads it (3 s), comes back to the wall and drives the
# last two; the robot releases at four.
name: reloads_midway
description: hand-over, gun, 2 nails, back to the table to reload (3 s), back to the wall, 2 nails, release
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
  - walk: gun
  - pause: 3.0
  - walk: nail
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
