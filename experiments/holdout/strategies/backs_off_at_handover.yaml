# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: unsure whether the robot is ready, the
# worker sidesteps towards the cup, stops, backs off to the turning place with the panel, waits, then comes in again
# and presents it; they keep hold of it for a moment after the cup has it. Two nails, the robot releases and leaves,
# the last two.
name: backs_off_at_handover
description: approaches the cup, backs off, comes in again, holds on after the attach; 2 nails, release, 2 nails
release_after_nails: 2
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, turn]
  - sidestep: pre_present
  - pause: 1.0
  - sidestep: turn
  - pause: 2.0
  - sidestep: [pre_present, present]
  - present: {hand: right}
  - wait: robot_attached
  - pause: 1.5
  - let_go: {hand: right}
  - walk: watch
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 2
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 2
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
