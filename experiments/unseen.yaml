# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A DEVELOPMENT SET: its episodes were used to find and fix failures (subjects 136, 142, 470, 471, ... were
# re-run and debugged), so its figures are not those of unseen subjects. experiments/holdout.yaml is the set
# that is not to be debugged on.
# The policy merged from the paper's 20 demonstrations, run with worker strategies no demonstration used and the
# project did not tune for (experiments/strategies/: other hands, orders, pauses and nail splits): every strategy with
# 10 new subjects on one panel and 2 on two panels (84 episodes).
#   wrc experiment experiments/unseen.yaml -o out/unseen
name: unseen
description: the merged policy with seven strategies written outside the demonstrations, 1 and 2 panels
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
  - name: one_panel
    policies: [all20]
    subjects: 400..409
    seed_start: 8000
    strategy: [strategies/left_hand.yaml, strategies/gun_while_moving.yaml, strategies/hesitant_handover.yaml,
               strategies/both_then_three.yaml, strategies/gun_first.yaml, strategies/three_then_one.yaml,
               strategies/slow_and_pausing.yaml]
  - name: two_panels
    policies: [all20]
    subjects: 470..471
    seed_start: 8500
    panels: 2
    strategy: [strategies/left_hand.yaml, strategies/gun_while_moving.yaml, strategies/hesitant_handover.yaml,
               strategies/both_then_three.yaml, strategies/gun_first.yaml, strategies/three_then_one.yaml,
               strategies/slow_and_pausing.yaml]
