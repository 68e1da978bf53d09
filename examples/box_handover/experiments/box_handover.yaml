# The box hand-over's experiment: three demonstrations by three subjects, one policy merged from them, and an
# evaluation set of 50 new subjects (none of them a demonstrator), one episode each:
#   wrc experiment examples/box_handover/experiments/box_handover.yaml -o out/box_handover
name: box_handover
description: three demonstrations merged into one policy, evaluated with 50 new subjects
task: box_handover
limits:
  wall_seconds: 300
demonstrations:
  - subjects: [0, 1, 2]
    seeds: [1]
policies:
  each: false
  merged: {merged: all}
evaluations:
  - name: new_subjects
    policies: [merged]
    subjects: 100..149
    seed_start: 1000
