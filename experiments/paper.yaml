# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A DEVELOPMENT SET: its episodes were used to find and fix failures (subjects 136, 142, 470, 471, ... were
# re-run and debugged), so its figures are not those of unseen subjects. experiments/holdout.yaml is the set
# that is not to be debugged on.
# The protocol of Lin, Guo & Guo, section 4, in the simulated world (docs/experiments.md):
# 10 subjects demonstrate twice each (20 demonstrations, 20 single-demonstration policies); each policy runs with
# its own demonstrator (up to three attempts: a policy is feasible when one succeeds; the first attempt is what the
# paper's 16/18 counts); the first feasible policy (the representative) runs once with 20 new subjects, and with
# four more subjects on four panels.
#   wrc experiment experiments/paper.yaml -o out/paper
name: paper
description: the paper's protocol - 20 demonstrations by 10 subjects, own-demonstrator trials, 20 new subjects, four panels
task: panel_installation
guards: shipped
perception: shipped
representative: first_feasible      # the first policy, in demonstration order, that succeeded with its demonstrator
limits:
  wall_seconds: 300                 # a job running longer than this is killed and counted as `hung`
  idle_stop: 20.0                   # robot and worker both idle, nothing changing, for 20 s: stop as a deadlock
  keep_runlogs: failures
demonstrations:
  - subjects: 0..9
    seeds: [100, 101]               # each subject demonstrates at both seeds (their own variety, drawn per seed)
policies:
  each: true                        # one policy per demonstration
evaluations:
  - name: demonstrator
    policies: each
    subjects: demonstrator
    seed_offset: 400                # demonstration at seed 100 -> trial at 500, 101 -> 501
    attempts: 3                     # tried again (seed + 1000) until one attempt succeeds
  - name: new_subjects
    policies: representative
    subjects: 10..29
    seed_start: 900                 # subject at position i runs at seed 900 + i
  - name: four_panels
    policies: representative
    subjects: 30..33
    seed_start: 950
    panels: 4
