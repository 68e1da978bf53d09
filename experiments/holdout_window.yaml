# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# THE HOLD-OUT of the window task; experiments/holdout.yaml is its panel-task half (one config names one task).
# It is run ONCE, after every other change: its table is reported as printed; a failure found here is explained and
# NOT fixed. Do not run or debug single trials of it; do not reuse its seeds elsewhere
# (tests/sim/test_experiment_config.py fails if another experiments/*.yaml config uses them).
#
# Both robots on their shipped executives (policies/window_installation: ugv.yaml, arm.yaml) and the shipped guards,
# as in experiments/drl_table1.yaml; 2 groups of 100 trials, each trial a new draw of the UGV's start and the
# window's place on the deck from its seed (the window task has no worker: a trial is named by its seed alone).
#
# Why the seeds are untouched (by a search of experiments/*.yaml, tests/, bench/, examples/,
# docs/ and README.md, for `trials`, `seed_start`, `seeds:`, `--seed`, `seed=`): the window task's other trials use
# seeds 0..999 (drl_table1 and docs/experiments.md; the tests 0..11 and 100..101, e.g. tests/sim/drl_table1_small.yaml;
# the README's seeds 0..49, --seed 1 and 3; bench_window 0..2; bench_oracle range(--window)); no config uses a seed
# above 20999. This file uses 9_500_000..9_500_099 and 9_600_000..9_600_099.
#   wrc experiment experiments/holdout_window.yaml --check          # what it would run (allowed at any time)
#   wrc experiment experiments/holdout_window.yaml -o out/holdout_window   # once
name: holdout_window
description: THE HOLD-OUT of the window task (run once, end of issue 18) - shipped executives, 2 x 100 new seeds
task: window_installation
guards: shipped
limits:
  wall_seconds: 300
  keep_runlogs: failures
policies:
  files:
    executives: shipped      # each robot's shipped policy (ugv: ugv.yaml, arm: arm.yaml)
evaluations:
  - {name: holdout_a, policies: all, trials: 100, seed_start: 9500000}
  - {name: holdout_b, policies: all, trials: 100, seed_start: 9600000}
