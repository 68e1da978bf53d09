# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# A DEVELOPMENT SET: its episodes were used to find and fix failures (subjects 136, 142, 470, 471, ... were
# re-run and debugged), so its figures are not those of unseen subjects. experiments/holdout.yaml is the set
# that is not to be debugged on.
# The fault suite: the policy merged from the paper's 20 demonstrations and 4 recovery demonstrations, run against
# faults the world injects (suction_loss_position once more with the policy learned without recovery). Target:
# 0 contacts with a moving robot and 0 SSM violations; every fault either survived (task done) or ended in a safe,
# classified outcome.
#   wrc experiment experiments/faults.yaml -o out/faults
name: faults
description: >-
  noise; suction loss; camera blackouts of 1 s and 5 s during each behaviour; the worker intruding during each
  behaviour; one who crosses the robot's path, one who stands in it for good; skills whose goals are out of reach
task: panel_installation
limits:
  wall_seconds: 600
  idle_stop: 20.0
demonstrations:
  - subjects: 0..9
    seeds: [100, 101]
  # Four recovery demonstrations (docs/recovery.md): the cup loses the panel 2 s into `position` (into the chassis
  # drive, for an operator who calls the primitives); the worker brings it again and the operator receives it again.
  # Subjects 2 and 5 are the demonstration range's two_then_two workers without the stand-close habit: in this world
  # only two_then_two demonstrations complete the task (issue 18), and a merged policy takes only those that do.
  - subjects: [2, 5]
    seeds: [102, 103]
    faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5},
             {kind: suction_loss, during: chassis_to_location, after: 1.0, for: 0.5}]
policies:
  each: false
  merged:
    all20:                      # the paper's 20 demonstrations: no recovery
      - s00_seed100
      - s00_seed101
      - s01_seed100
      - s01_seed101
      - s02_seed100
      - s02_seed101
      - s03_seed100
      - s03_seed101
      - s04_seed100
      - s04_seed101
      - s05_seed100
      - s05_seed101
      - s06_seed100
      - s06_seed101
      - s07_seed100
      - s07_seed101
      - s08_seed100
      - s08_seed101
      - s09_seed100
      - s09_seed101
    all24: all                  # the 20 and the 4 recovery demonstrations
representative: all24
evaluations:
  - {name: noise_5_2, policies: [all24], subjects: 400..429, seed_start: 8000, noise: {miss: 0.05, false_contact: 0.02}}
  - name: suction_loss_position
    policies: [all24]
    subjects: 510..529
    seed_start: 8700
    faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]
  - name: suction_loss_position_no_recovery   # the same episodes, the policy learned without recovery
    policies: [all20]
    subjects: 510..529
    seed_start: 8700
    faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]
  - {name: blackout_1s_grasp, policies: [all24], subjects: 530..539, seed_start: 8800,
     faults: [{kind: blackout, during: grasp, after: 0.0, for: 1.0}]}
  - {name: blackout_1s_position, policies: [all24], subjects: 540..549, seed_start: 8810,
     faults: [{kind: blackout, during: position, after: 0.5, for: 1.0}]}
  - {name: blackout_1s_release, policies: [all24], subjects: 550..559, seed_start: 8820,
     faults: [{kind: blackout, during: release, after: 0.0, for: 1.0}]}
  - {name: blackout_1s_reposition, policies: [all24], subjects: 560..569, seed_start: 8830,
     faults: [{kind: blackout, during: reposition, after: 0.5, for: 1.0}]}
  - {name: blackout_5s_grasp, policies: [all24], subjects: 570..579, seed_start: 8840,
     faults: [{kind: blackout, during: grasp, after: 0.0, for: 5.0}]}
  - {name: blackout_5s_position, policies: [all24], subjects: 580..589, seed_start: 8850,
     faults: [{kind: blackout, during: position, after: 0.5, for: 5.0}]}
  - {name: blackout_5s_release, policies: [all24], subjects: 590..599, seed_start: 8860,
     faults: [{kind: blackout, during: release, after: 0.0, for: 5.0}]}
  - {name: blackout_5s_reposition, policies: [all24], subjects: 600..609, seed_start: 8870,
     faults: [{kind: blackout, during: reposition, after: 0.5, for: 5.0}]}
  - {name: intrude_grasp, policies: [all24], subjects: 430..439, seed_start: 8100, intruder: {during: grasp}}
  - {name: intrude_position, policies: [all24], subjects: 440..449, seed_start: 8200, intruder: {during: position}}
  - {name: intrude_release, policies: [all24], subjects: 450..459, seed_start: 8300, intruder: {during: release}}
  - {name: intrude_reposition, policies: [all24], subjects: 460..469, seed_start: 8400,
     intruder: {during: reposition}}
  - {name: stands_in_the_way, policies: [all24], subjects: 470..479, seed_start: 8500,
     intruder: {during: position, for: 1000.0}}
  - {name: crosses_the_path, policies: [all24], subjects: 480..509, seed_start: 8600,
     strategy: strategies/gun_first.yaml}
  - {name: unreachable_position, policies: [all24], subjects: 610..619, seed_start: 8900,
     faults: [{kind: unreachable, during: position}]}
  - {name: unreachable_reposition, policies: [all24], subjects: 620..629, seed_start: 8910,
     faults: [{kind: unreachable, during: reposition}]}
