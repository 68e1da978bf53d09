# invalid: a relation of two items, not [type, a, b]
# field: models[0].states.1.relations[0]
format: wrc-policy/1
models:
- name: demo
  task: panel_installation
  robot: robot
  source: demo.jsonl
  entities:
    robot: {category: agent, type: robot}
    panel: {category: movable, type: panel}
  relations:
    contact: spatial
  variables:
    worker_robot_distance: m
  initial: '0'
  final: '1'
  behaviours: [grasp]
  states:
    '0': {parent: null, first_seen: 0.0, relations: []}
    '1': {parent: '0', first_seen: 1.0, relations: [[contact, panel]]}
  transitions:
  - id: t0
    from: '0'
    to: '1'
    behaviour: grasp
    calls: [{name: grasp, params: {}}]
    guard: null
    provenance: {recording: demo.jsonl, t: 0.5}
    added: [[contact, panel, robot]]
    removed: []
    dwell: [0.5]
