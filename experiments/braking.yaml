# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# Sensitivity to braking: the merged policy of merged.yaml (all 20 demonstrations) on the same 40
# one-panel subjects at three levels of the protective stop, each level its own evaluation set (its own row): every
# joint's stop_acceleration and stop_jerk at K times its motion limits (`robot: {stop_limits_scale: K}`,
# docs/experiments.md).
#   wrc experiment experiments/braking.yaml -o out/braking
# Subjects 100..139 at seeds 3000..3039: the first 40 of merged.yaml's one_panel set, the same (subject, seed) pairs,
# so the same people; 6 of them stand close to the slot while the robot places the panel (Subject.stand_close:
# 101, 103, 107, 120, 130, 136).
# The levels: the physics allows at most 1.25x for the mobile manipulator with the
# panel held (`wrc robot check mobile_manipulator`: tipping, the arm in its worst reachable posture), so 2x and 4x
# would be refused at config check; the levels are 1x, 1.1x and 1.2x (the highest allowed, with a margin).
name: braking
description: the merged policy on 40 one-panel subjects with the stop limits at 1x, 1.1x and 1.2x the motion limits
task: panel_installation
limits:
  wall_seconds: 600
  idle_stop: 20.0
demonstrations:
  - subjects: 0..9
    seeds: [100, 101]
policies:
  each: false
  merged:
    all20: all
representative: all20
evaluations:
  - {name: stop_x1, policies: [all20], subjects: 100..139, seed_start: 3000, robot: {stop_limits_scale: 1.0}}
  - {name: stop_x1_1, policies: [all20], subjects: 100..139, seed_start: 3000, robot: {stop_limits_scale: 1.1}}
  - {name: stop_x1_2, policies: [all20], subjects: 100..139, seed_start: 3000, robot: {stop_limits_scale: 1.2}}
