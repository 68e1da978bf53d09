# yaml-language-server: $schema=../../executive/policy.schema.json
# wrc-executive policy: ESEC models learned from demonstrations (see docs/policy-format.md).
# Guards are not learned: attach them in a guards file (wrc guards check).
format: wrc-policy/1
models:
- name: demonstration
  task: window_installation
  robot: ugv
  source: policies/window_installation/demonstration.jsonl
  entities:
    ugv:
      category: agent
      type: ugv
    arm:
      category: agent
      type: arm
    window:
      category: movable
      type: window
    wall:
      category: static
      type: wall
    floor:
      category: static
      type: floor
    goal_area:
      category: static
      type: goal_area
  relations:
    contact: spatial
    within: spatial
    attached: kinematic
    fixed: kinematic
  variables:
    ugv_speed: m/s
    arm_speed: m/s
    window_goal_distance: m
    window_target_error: m
  initial: s0
  final: s8
  behaviours: [drive_to]
  states:
    s0:
      parent: null
      first_seen: 0.0
      relations:
      - [contact, arm, floor]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, ugv, window]
      after: ['']
    s1:
      parent: s0
      first_seen: 7.0
      relations:
      - [contact, arm, floor]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, ugv, window]
      - [within, goal_area, window]
      after: [drive_to]
    s2:
      parent: s1
      first_seen: 10.2
      relations:
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, ugv, window]
      - [within, goal_area, window]
      after: [drive_to]
    s3:
      parent: s2
      first_seen: 10.4
      relations:
      - [attached, arm, window]
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, ugv, window]
      - [within, goal_area, window]
      after: [drive_to]
    s4:
      parent: s3
      first_seen: 10.5
      relations:
      - [attached, arm, window]
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [within, goal_area, window]
      visits:
      - [0, 10.5]
      - [0, 12.2]
      after: [drive_to]
    s5:
      parent: s4
      first_seen: 11.7
      relations:
      - [attached, arm, window]
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      visits:
      - [0, 11.7]
      - [0, 13.2]
      after: [drive_to]
    s6:
      parent: s5
      first_seen: 17.7
      relations:
      - [attached, arm, window]
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, wall, window]
      - [fixed, wall, window]
      after: [drive_to]
    s7:
      parent: s6
      first_seen: 17.9
      relations:
      - [contact, arm, floor]
      - [contact, arm, window]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, wall, window]
      - [fixed, wall, window]
      after: [drive_to]
    s8:
      parent: s7
      first_seen: 18.1
      relations:
      - [contact, arm, floor]
      - [contact, floor, ugv]
      - [contact, floor, wall]
      - [contact, wall, window]
      - [fixed, wall, window]
      after: [drive_to]
  transitions:
  - id: t0
    from: s0
    to: s1
    behaviour: drive_to
    calls:
    - name: drive_to
      params:
        location: goal
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 0.0
    added:
    - [within, goal_area, window]
    removed: []
    dwell: [0.0]
  - id: t1
    from: s1
    to: s2
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 10.2
    added:
    - [contact, arm, window]
    removed: []
    dwell: [3.2]
  - id: t2
    from: s2
    to: s3
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 10.4
    added:
    - [attached, arm, window]
    removed: []
    dwell: [0.2]
  - id: t3
    from: s3
    to: s4
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 10.5
    added: []
    removed:
    - [contact, ugv, window]
    dwell: [0.1]
  - id: t4
    from: s4
    to: s5
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 11.7
    added: []
    removed:
    - [within, goal_area, window]
    dwell: [1.2, 1.0]
    seen:
    - [0, 11.7]
    - [0, 13.2]
  - id: t5
    from: s5
    to: s4
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 12.2
    added:
    - [within, goal_area, window]
    removed: []
    dwell: [0.5]
  - id: t6
    from: s5
    to: s6
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 17.7
    added:
    - [contact, wall, window]
    - [fixed, wall, window]
    removed: []
    dwell: [4.5]
  - id: t7
    from: s6
    to: s7
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 17.9
    added: []
    removed:
    - [attached, arm, window]
    dwell: [0.2]
  - id: t8
    from: s7
    to: s8
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/window_installation/demonstration.jsonl
      t: 18.1
    added: []
    removed:
    - [contact, arm, window]
    dwell: [0.2]
