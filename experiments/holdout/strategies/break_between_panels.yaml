# yaml-language-server: $schema=../../../sim/panel_installation/strategy.schema.json
# Written for the hold-out (experiments/holdout.yaml) and used nowhere else: four nails, the release; the worker
# waits at the watching place until the robot has gone, puts the gun away and takes a break out of the robot's view
# (4 s at the idle place) before every next panel.
name: break_between_panels
description: hand-over, gun, 4 nails, release, waits until the robot has gone, gun away, a break at idle each panel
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
  - nail: 4
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: gun
  - place: {hand: right}
  - walk: [aisle, idle]
  - pause: 4.0
finally:
  - walk: idle
