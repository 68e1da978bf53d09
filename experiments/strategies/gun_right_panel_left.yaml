# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: the gun first in the right hand, then the panel in the left, presented
# with the left hand; the gun stays in hand through the hand-over; four nails, the robot releases.
name: gun_right_panel_left
description: gun (right) then panel (left), left-hand hand-over with the gun in hand, four nails, release
release_after_nails: 4
steps:
  - walk: [aisle, gun]
  - pick: {object: gun, hand: right}
  - walk: [aisle, table]
  - pick: {object: panel, hand: left}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: left}
  - wait: robot_attached
  - let_go: {hand: left}
  - walk: watch
  - wait: panel_at_slot
  - walk: nail
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
