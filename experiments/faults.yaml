# Faults the world can inject today, against the shipped policy (issue 11's fault suite, in part: suction loss,
# camera blackouts and unreachable poses need injection points the world does not have yet).
#   wrc experiment experiments/faults.yaml -o out/faults
name: faults
description: perception noise, intrusions during each behaviour, a worker who stands in the way, one who crosses
policies:
  files:
    shipped: shipped
limits:
  wall_seconds: 600
  idle_stop: 20.0
evaluations:
  - {name: noise_5_2, policies: [shipped], subjects: 400..429, seed_start: 8000, noise: {miss: 0.05, false_contact: 0.02}}
  - {name: intrude_grasp, policies: [shipped], subjects: 430..439, seed_start: 8100, intruder: {during: grasp}}
  - {name: intrude_position, policies: [shipped], subjects: 440..449, seed_start: 8200, intruder: {during: position}}
  - {name: intrude_release, policies: [shipped], subjects: 450..459, seed_start: 8300, intruder: {during: release}}
  - {name: intrude_reposition, policies: [shipped], subjects: 460..469, seed_start: 8400,
     intruder: {during: reposition}}
  - name: stands_in_the_way
    policies: [shipped]
    subjects: 470..479
    seed_start: 8500
    intruder: {during: position, for: 1000.0}
  - {name: crosses_the_path, policies: [shipped], subjects: 480..509, seed_start: 8600,
     strategy: strategies/gun_first.yaml}
