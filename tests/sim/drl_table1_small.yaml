# yaml-language-server: $schema=../../sim/experiment/experiment.schema.json
# A few trials of the window task's Table I for the tests (experiments/drl_table1.yaml is the real one).
name: drl_table1_small
description: two groups of two window-installation trials, both robots on their shipped executives
task: window_installation
limits:
  wall_seconds: 300
policies:
  files:
    executives: shipped
evaluations:
  - {name: group01, policies: all, trials: 2, seed_start: 0}
  - {name: group02, policies: all, trials: 1, seed_start: 100}
