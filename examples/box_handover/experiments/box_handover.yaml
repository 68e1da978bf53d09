# yaml-language-server: $schema=../../../sim/experiment/experiment.schema.json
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
    # Subjects 100..149 (seeds 1000..) were looked at while fixing the install's tracking error (the held box
    # hit the arm's own links): they are a development set now, like 0..99. 200..249 with seeds 2000.. are fresh.
    subjects: 200..249
    seed_start: 2000
