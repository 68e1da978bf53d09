# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: once the panel is at its slot the worker
# walks up to it empty-handed and looks along its edges (flush with the wall? level?) before fetching the gun, which
# they hold in the left hand; four nails, the release.
name: inspects_first
description: hand-over, panel at slot, walks up empty-handed to check it, then the gun (left hand), 4 nails, release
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
  - walk: nail
  - pause: 2.5
  - walk: gun
  - pick: {object: gun, hand: left}
  - walk: nail
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: left}
finally:
  - walk: [aisle, idle]
