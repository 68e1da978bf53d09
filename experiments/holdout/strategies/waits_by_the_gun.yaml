# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: after the hand-over the worker goes
# round by the turning place to the table, picks the gun up and waits there, gun in hand, beside the table (not at
# the watching place) while the robot positions the panel; then 2 + 2 nails with a short pause, the release.
name: waits_by_the_gun
description: hand-over, gun fetched, waits by the table (not at watch) while the robot positions, 2+2 nails, release
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - walk: [turn, gun]
  - pick: {object: gun, hand: right}
  - wait: panel_at_slot
  - walk: nail
  - nail: 2
  - pause: 1.0
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
