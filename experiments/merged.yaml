# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A DEVELOPMENT SET: its episodes were used to find and fix failures (subjects 136, 142, 470, 471, ... were
# re-run and debugged), so its figures are not those of unseen subjects. experiments/holdout.yaml is the set
# that is not to be debugged on.
# One policy merged from the paper's 20 demonstrations, run with 200 subjects none of the
# demonstrations saw, on one to four panels, with their own strategies (all three shipped ones), and with 30 more
# subjects using strategies written for the experiments and never demonstrated (experiments/strategies/).
#   wrc experiment experiments/merged.yaml -o out/merged
name: merged
description: one policy from 20 demonstrations; 200 unseen subjects on 1-4 panels; 30 more with unseen strategies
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
  - {name: one_panel, policies: [all20], subjects: 100..199, seed_start: 3000}
  - {name: two_panels, policies: [all20], subjects: 200..239, seed_start: 4000, panels: 2}
  - {name: three_panels, policies: [all20], subjects: 240..269, seed_start: 5000, panels: 3}
  - {name: four_panels, policies: [all20], subjects: 270..299, seed_start: 6000, panels: 4}
  - name: unseen_strategies
    policies: [all20]
    subjects: 300..329
    seed_start: 7000
    strategy: [strategies/gun_first.yaml, strategies/three_then_one.yaml, strategies/slow_and_pausing.yaml]
