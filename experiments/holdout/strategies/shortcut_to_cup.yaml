# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: the worker takes the short way to the
# robot. No detour to the turning place: straight from the aisle to beside the cup, turning round there with the
# panel, and after the hand-over backs out the same way (a sidestep to pre_present) before walking to watch.
name: shortcut_to_cup
description: straight from the aisle to beside the cup, turns round there, backs out the same way; gun, 4 nails, release
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: [aisle, pre_present]
  - sidestep: present
  - present: {hand: right}
  - wait: robot_attached
  - let_go: {hand: right}
  - sidestep: pre_present
  - walk: watch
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
