# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A DEVELOPMENT SET: its episodes were used to find and fix failures (subjects 136, 142, 470, 471, ... were
# re-run and debugged), so its figures are not those of unseen subjects. experiments/holdout.yaml is the set
# that is not to be debugged on.
# The policy merged from the paper's 20 demonstrations, with six more worker strategies written after the
# matcher's last change and run here for the first time (experiments/strategies/: gun in the right hand and panel in
# the left, a walk back between nails, a worker out of view after the hand-over, a panel put back and picked again,
# three nails then one, the gun put away before the release): 15 new subjects each on one panel, 2 on two panels
# and 1 on four (108 episodes).
#   wrc experiment experiments/fresh.yaml -o out/fresh
name: fresh
description: the merged policy with six strategies no test or tuning had seen, 1, 2 and 4 panels
task: panel_installation
limits:
  wall_seconds: 900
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
    subjects: 500..514
    seed_start: 9000
    strategy: [strategies/gun_right_panel_left.yaml, strategies/nail_walk_nail.yaml, strategies/leaves_view.yaml,
               strategies/second_thoughts.yaml, strategies/quick_three_then_one.yaml,
               strategies/gun_down_then_release.yaml]
  - name: two_panels
    policies: [all20]
    subjects: 570..571
    seed_start: 9500
    panels: 2
    strategy: [strategies/gun_right_panel_left.yaml, strategies/nail_walk_nail.yaml, strategies/leaves_view.yaml,
               strategies/second_thoughts.yaml, strategies/quick_three_then_one.yaml,
               strategies/gun_down_then_release.yaml]
  - name: four_panels
    policies: [all20]
    subjects: 580..580
    seed_start: 9800
    panels: 4
    strategy: [strategies/gun_right_panel_left.yaml, strategies/nail_walk_nail.yaml, strategies/leaves_view.yaml,
               strategies/second_thoughts.yaml, strategies/quick_three_then_one.yaml,
               strategies/gun_down_then_release.yaml]
