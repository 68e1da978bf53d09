# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# Throughput: the shipped policy with 1,000 subjects on one panel (each with their own strategy and variety).
#   wrc experiment experiments/scale.yaml -o out/scale
name: scale
description: 1,000 one-panel episodes of the shipped policy with new subjects
task: panel_installation
policies:
  files:
    shipped: shipped                # policies/panel_installation/policy.yaml
limits:
  wall_seconds: 300
  idle_stop: 20.0
  keep_runlogs: failures
evaluations:
  - name: thousand
    policies: [shipped]
    subjects: 1000..1999
    seed_start: 20000
