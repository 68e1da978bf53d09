# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A small experiment for tests and a first look (under a minute on two cores):
#   wrc experiment experiments/smoke.yaml -o out/smoke
name: smoke
description: one clean demonstration, its demonstrator, and two new subjects who want the release at two nails
task: panel_installation
limits:
  wall_seconds: 300
  idle_stop: 10.0
demonstrations:
  - subjects: 0
    seeds: [1]
    plain: true
evaluations:
  - name: demonstrator
    policies: each
    subjects: demonstrator
    seed_offset: 0
    plain: true
  - name: new_subjects
    policies: representative
    subjects: [3, 5]
    seed_start: 7
    strategy: two_then_two
