# invalid: attempts: 0 (1..10)
# field: evaluations[1].attempts
name: tiny
task: panel_installation
limits: {wall_seconds: 60, idle_stop: 10, keep_runlogs: failures}
demonstrations:
  - subjects: 0..1
    seeds: [100]
    camera: segmentation
policies:
  each: true
  merged: {both: all}
evaluations:
  - name: again
    policies: each
    subjects: demonstrator
    seed_offset: 1
  - name: new_subjects
    policies: [both]
    subjects: [5, 6]
    seed_start: 10
    attempts: 0
    panels: 2
    noise: {miss: 0.05, false_contact: 0.02}
    intruder: {during: position}
    faults: [{kind: suction_loss, during: position, after: 1.0, for: 0.5}]
