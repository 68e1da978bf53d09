# yaml-language-server: $schema=../../sim/panel_installation/strategy.schema.json
# Written for the experiments, not shipped: the worker fetches the nail gun first (left hand), then the panel.
name: gun_first
description: gun in the left hand first, then the panel to the cup, four nails, the robot releases
release_after_nails: 4
steps:
  - walk: gun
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
  - nail: 4
  - walk: watch
  - wait: robot_released
  - walk: gun
  - place: {hand: left}
on_drop:                        # the current panel fell, or was torn from the robot's cup while the worker holds it
  wait_then_fetch:              # step back, wait until the robot is back, fetch the panel, present it again
    - walk: watch               # out of the robot's way, so it can back off
    - wait: robot_back            # until the robot is back where it receives, at rest
    - walk: dropped
    - pick: {object: panel, hand: right}
    - walk: [aisle, turn]
    - sidestep: [pre_present, present]
    - present: {hand: right}
    - wait: robot_attached
    - let_go: {hand: right}
  via_table:                    # fetch it, lay it on the stack first, then pick it up as at the start
    - walk: watch               # out of the robot's way, so it can back off
    - wait: robot_back            # until the robot is back where it receives, at rest
    - walk: dropped
    - pick: {object: panel, hand: right}
    - walk: [aisle, table]
    - place: {hand: right, on: table}
    - pick: {object: panel, hand: right}
    - walk: [aisle, turn]
    - sidestep: [pre_present, present]
    - present: {hand: right}
    - wait: robot_attached
    - let_go: {hand: right}
finally:
  - walk: [aisle, idle]
