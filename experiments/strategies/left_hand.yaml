# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: a left-handed worker: the panel in the left hand, the gun in the right,
# nails in two pairs with a look at the panel between them.
name: left_hand
description: panel presented with the left hand, gun in the right, 2 + 2 nails with a pause, the robot releases
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: left}
  - walk: [aisle, turn]
  - sidestep: [pre_present, present]
  - present: {hand: left}
  - wait: robot_attached
  - let_go: {hand: left}
  - walk: watch
  - wait: panel_at_slot
  - walk: gun
  - pick: {object: gun, hand: right}
  - walk: nail
  - nail: 2
  - pause: 1.5
  - nail: 2
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: right}
finally:
  - walk: [aisle, idle]
