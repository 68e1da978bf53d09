# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: picks the panel, walks towards the robot, turns back and puts it down,
# fetches the gun, then picks the panel again (gun in the left hand); 1 + 1 nails, the release, the last two.
name: second_thoughts
description: panel picked and put back, gun, panel again, hand-over with the gun in hand, 1+1 nails, release, 2 nails
release_after_nails: 2
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - walk: aisle
  - pause: 1.0
  - walk: table
  - place: {hand: right}
  - walk: [aisle, gun]
  - pick: {object: gun, hand: left}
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
  - nail: 1
  - pause: 1.0
  - nail: 1
  - walk: watch
  - wait: robot_released
  - wait: robot_left
  - walk: nail
  - nail: 2
  - walk: gun
  - place: {hand: left}
finally:
  - walk: [aisle, idle]
