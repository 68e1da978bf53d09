# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# The DRL paper's Table I (Deep Reinforcement Learning-based Construction Robots Collaboration for Sequential Tasks,
# section IV): the UGV carries the window from a random start in the start area to the goal, the KUKA iiwa picks it
# off and installs it; 10 groups of 100 trials, each trial a new draw of the UGV's start and the window's place on
# the deck (its seed). Both robots run their shipped executives (policies/window_installation). results.md shows
# Table I beside the paper's, with the rates, the conditional rates of the paper's text and 95% Wilson intervals.
#   wrc experiment experiments/drl_table1.yaml -o out/drl_table1
name: drl_table1
description: two executives (UGV and arm) on the paper's window installation, 10 x 100 randomised UGV starts
task: window_installation
guards: shipped
limits:
  wall_seconds: 300
  keep_runlogs: failures
policies:
  files:
    executives: shipped      # each robot's shipped policy (ugv: ugv.yaml, arm: arm.yaml)
evaluations:
  - {name: group01, policies: all, trials: 100, seed_start: 0}
  - {name: group02, policies: all, trials: 100, seed_start: 100}
  - {name: group03, policies: all, trials: 100, seed_start: 200}
  - {name: group04, policies: all, trials: 100, seed_start: 300}
  - {name: group05, policies: all, trials: 100, seed_start: 400}
  - {name: group06, policies: all, trials: 100, seed_start: 500}
  - {name: group07, policies: all, trials: 100, seed_start: 600}
  - {name: group08, policies: all, trials: 100, seed_start: 700}
  - {name: group09, policies: all, trials: 100, seed_start: 800}
  - {name: group10, policies: all, trials: 100, seed_start: 900}
