# yaml-language-server: $schema=../../../../executive/policy.schema.json
# wrc-executive policy: ESEC models learned from demonstrations (see docs/policy-format.md).
# Guards are not learned: attach them in a guards file (wrc guards check).
format: wrc-policy/1
models:
- name: demonstration
  task: box_handover
  robot: arm
  source: demonstration.jsonl
  entities:
    arm:
      category: agent
      type: arm
    worker:
      category: agent
      type: worker
    box:
      category: movable
      type: box
    shelf:
      category: static
      type: shelf
    floor:
      category: static
      type: floor
    workspace:
      category: static
      type: workspace
  relations:
    contact: spatial
    within: spatial
    holding: kinematic
    attached: kinematic
  variables:
    worker_distance: m
    approach_speed: m/s
    arm_speed: m/s
    box_speed: m/s
  initial: s0
  final: s6
  behaviours: [pick, install, release+retract]
  states:
    s0:
      parent: null
      first_seen: 0.0
      relations:
      - [contact, arm, floor]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      - [holding, worker, box]
      after: ['']
    s1:
      parent: s0
      first_seen: 7.3
      relations:
      - [contact, arm, floor]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      - [holding, worker, box]
      - [within, box, workspace]
      after: ['']
    s2:
      parent: s1
      first_seen: 10.4
      relations:
      - [contact, arm, box]
      - [contact, arm, floor]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      - [holding, worker, box]
      - [within, box, workspace]
      after: [pick]
    s3:
      parent: s2
      first_seen: 10.6
      relations:
      - [attached, arm, box]
      - [contact, arm, box]
      - [contact, arm, floor]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      - [within, box, workspace]
      after: [pick]
    s4:
      parent: s3
      first_seen: 17.1
      relations:
      - [attached, arm, box]
      - [contact, arm, box]
      - [contact, arm, floor]
      - [contact, box, shelf]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      - [within, box, workspace]
      after: [install]
    s5:
      parent: s4
      first_seen: 17.3
      relations:
      - [contact, arm, box]
      - [contact, arm, floor]
      - [contact, box, shelf]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      after: [release+retract]
    s6:
      parent: s5
      first_seen: 17.4
      relations:
      - [contact, arm, floor]
      - [contact, box, shelf]
      - [contact, floor, shelf]
      - [contact, floor, worker]
      after: [release+retract]
  transitions:
  - id: t0
    from: s0
    to: s1
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 7.3
    added:
    - [within, box, workspace]
    removed: []
    dwell: [7.3]
  - id: t1
    from: s1
    to: s2
    behaviour: pick
    calls:
    - name: pick
      params:
        object: box
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 7.9917
    added:
    - [contact, arm, box]
    removed: []
    dwell: [0.6917]
  - id: t2
    from: s2
    to: s3
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 10.6
    added:
    - [attached, arm, box]
    removed:
    - [holding, worker, box]
    dwell: [0.2]
  - id: t3
    from: s3
    to: s4
    behaviour: install
    calls:
    - name: install
      params:
        object: box
        target: shelf_place
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 11.55
    added:
    - [contact, box, shelf]
    removed: []
    dwell: [0.95]
  - id: t4
    from: s4
    to: s5
    behaviour: release+retract
    calls:
    - name: release
      params: {}
    - name: retract
      params: {}
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 17.2625
    added: []
    removed:
    - [attached, arm, box]
    - [within, box, workspace]
    dwell: [0.1625]
  - id: t5
    from: s5
    to: s6
    behaviour: null
    calls: []
    guard: null
    provenance:
      recording: demonstration.jsonl
      t: 17.4
    added: []
    removed:
    - [contact, arm, box]
    dwell: [0.1]
