# yaml-language-server: $schema=../../executive/policy.schema.json
# wrc-executive policy: ESEC models learned from demonstrations (see docs/policy-format.md).
# Guards are not learned: attach them in a guards file (wrc guards check).
format: wrc-policy/1
models:
- name: demonstration
  task: panel_installation
  robot: robot
  source: policies/panel_installation/demonstration.jsonl
  entities:
    worker:
      category: agent
      type: worker
    robot:
      category: agent
      type: robot
    panel_0:
      category: movable
      type: panel
    nail_gun:
      category: movable
      type: nail_gun
    nail_0:
      category: movable
      type: nail
    nail_1:
      category: movable
      type: nail
    nail_2:
      category: movable
      type: nail
    nail_3:
      category: movable
      type: nail
    table:
      category: static
      type: table
    wall:
      category: static
      type: wall
    floor:
      category: static
      type: floor
  relations:
    contact: spatial
    holding: kinematic
    attached: kinematic
    fixed: kinematic
  variables:
    worker_robot_distance: m
    robot_speed: m/s
    worker_speed: m/s
    approach_speed: m/s
    stopping_time: s
    stopping_distance: m
    robot_speed_ahead: m/s
    stopping_time_ahead: s
    stopping_distance_ahead: m
    protective_distance: m
    nails_on_held_panel: count
    panel_pose_error: m
    slot: index
  initial: s0
  final: s19
  behaviours:
  - grasp
  - position
  - release
  - reposition
  states:
    s0:
      parent: null
      first_seen: 0.0
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, table]
      after: ['']
    s1:
      parent: s0
      first_seen: 5.15
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, table]
      - [contact, panel_0, worker]
      - [holding, worker, panel_0]
      after: ['']
    s2:
      parent: s1
      first_seen: 5.4
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, worker]
      - [holding, worker, panel_0]
      after: ['']
    s3:
      parent: s2
      first_seen: 11.9
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, robot]
      - [contact, panel_0, worker]
      - [holding, worker, panel_0]
      after: ['']
    s4:
      parent: s3
      first_seen: 12.8
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, robot]
      - [contact, panel_0, worker]
      - [holding, worker, panel_0]
      after: [grasp]
    s5:
      parent: s4
      first_seen: 13.1
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, robot]
      - [contact, panel_0, worker]
      visits:
      - [0, 13.1]
      - [0, 14.7]
      after: [grasp]
    s6:
      parent: s5
      first_seen: 13.3
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, robot]
      visits:
      - [0, 13.3]
      - [0, 14.95]
      after: [grasp]
    s7:
      parent: s6
      first_seen: 22.5
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      after: [position]
    s8:
      parent: s7
      first_seen: 24.7
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      after: [position]
    s9:
      parent: s8
      first_seen: 24.85
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, table]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s10:
      parent: s9
      first_seen: 25.1
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s11:
      parent: s10
      first_seen: 29.6
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s12:
      parent: s11
      first_seen: 30.85
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s13:
      parent: s12
      first_seen: 32.5
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s14:
      parent: s13
      first_seen: 33.75
      relations:
      - [attached, robot, panel_0]
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      - [holding, worker, nail_gun]
      after: [position]
    s15:
      parent: s14
      first_seen: 34.65
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, robot]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      - [holding, worker, nail_gun]
      after: [release]
    s16:
      parent: s15
      first_seen: 38.2
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, worker]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      - [holding, worker, nail_gun]
      after: [reposition]
    s17:
      parent: s16
      first_seen: 41.3
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, table]
      - [contact, nail_gun, worker]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      - [holding, worker, nail_gun]
      after: [reposition]
    s18:
      parent: s17
      first_seen: 41.35
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, table]
      - [contact, nail_gun, worker]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      after: [reposition]
    s19:
      parent: s18
      first_seen: 41.75
      relations:
      - [contact, floor, table]
      - [contact, floor, wall]
      - [contact, floor, worker]
      - [contact, nail_0, panel_0]
      - [contact, nail_0, wall]
      - [contact, nail_1, panel_0]
      - [contact, nail_1, wall]
      - [contact, nail_2, panel_0]
      - [contact, nail_2, wall]
      - [contact, nail_3, panel_0]
      - [contact, nail_3, wall]
      - [contact, nail_gun, table]
      - [contact, panel_0, wall]
      - [fixed, nail_0, panel_0]
      - [fixed, nail_0, wall]
      - [fixed, nail_1, panel_0]
      - [fixed, nail_1, wall]
      - [fixed, nail_2, panel_0]
      - [fixed, nail_2, wall]
      - [fixed, nail_3, panel_0]
      - [fixed, nail_3, wall]
      after: [reposition]
  transitions:
  - id: t0
    from: s0
    to: s1
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 5.15
    added:
    - [contact, panel_0, worker]
    - [holding, worker, panel_0]
    removed: []
    dwell: [5.15]
  - id: t1
    from: s1
    to: s2
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 5.4
    added: []
    removed:
    - [contact, panel_0, table]
    dwell: [0.25]
  - id: t2
    from: s2
    to: s3
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 11.9
    added:
    - [contact, panel_0, robot]
    removed: []
    dwell: [6.5]
  - id: t3
    from: s3
    to: s4
    behaviour: grasp
    calls:
    - name: grasp
      params: {}
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 12.75
    added:
    - [attached, robot, panel_0]
    removed: []
    dwell: [0.85]
  - id: t4
    from: s4
    to: s5
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 13.1
    added: []
    removed:
    - [holding, worker, panel_0]
    dwell: [0.3]
  - id: t5
    from: s5
    to: s6
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 13.3
    added: []
    removed:
    - [contact, panel_0, worker]
    dwell: [0.2, 0.25]
    seen:
    - [0, 13.3]
    - [0, 14.95]
  - id: t6
    from: s6
    to: s5
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 14.7
    added:
    - [contact, panel_0, worker]
    removed: []
    dwell: [1.4]
  - id: t7
    from: s6
    to: s7
    behaviour: position
    calls:
    - name: position
      params:
        slot: 0
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 16.15
    added:
    - [contact, panel_0, wall]
    removed: []
    dwell: [1.2]
  - id: t8
    from: s7
    to: s8
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 24.7
    added:
    - [contact, nail_gun, worker]
    removed: []
    dwell: [2.2]
  - id: t9
    from: s8
    to: s9
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 24.85
    added:
    - [holding, worker, nail_gun]
    removed: []
    dwell: [0.15]
  - id: t10
    from: s9
    to: s10
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 25.1
    added: []
    removed:
    - [contact, nail_gun, table]
    dwell: [0.25]
  - id: t11
    from: s10
    to: s11
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 29.6
    added:
    - [contact, nail_0, panel_0]
    - [contact, nail_0, wall]
    - [fixed, nail_0, panel_0]
    - [fixed, nail_0, wall]
    removed: []
    dwell: [4.5]
  - id: t12
    from: s11
    to: s12
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 30.85
    added:
    - [contact, nail_1, panel_0]
    - [contact, nail_1, wall]
    - [fixed, nail_1, panel_0]
    - [fixed, nail_1, wall]
    removed: []
    dwell: [1.25]
  - id: t13
    from: s12
    to: s13
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 32.5
    added:
    - [contact, nail_2, panel_0]
    - [contact, nail_2, wall]
    - [fixed, nail_2, panel_0]
    - [fixed, nail_2, wall]
    removed: []
    dwell: [1.65]
  - id: t14
    from: s13
    to: s14
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 33.75
    added:
    - [contact, nail_3, panel_0]
    - [contact, nail_3, wall]
    - [fixed, nail_3, panel_0]
    - [fixed, nail_3, wall]
    removed: []
    dwell: [1.25]
  - id: t15
    from: s14
    to: s15
    behaviour: release
    calls:
    - name: release
      params: {}
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 34.6
    added: []
    removed:
    - [attached, robot, panel_0]
    dwell: [0.85]
  - id: t16
    from: s15
    to: s16
    behaviour: reposition
    calls:
    - name: reposition
      params: {}
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 37.85
    added: []
    removed:
    - [contact, panel_0, robot]
    dwell: [3.2]
  - id: t17
    from: s16
    to: s17
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 41.3
    added:
    - [contact, nail_gun, table]
    removed: []
    dwell: [3.1]
  - id: t18
    from: s17
    to: s18
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 41.35
    added: []
    removed:
    - [holding, worker, nail_gun]
    dwell: [0.05]
  - id: t19
    from: s18
    to: s19
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: policies/panel_installation/demonstration.jsonl
      t: 41.75
    added: []
    removed:
    - [contact, nail_gun, worker]
    dwell: [0.4]
