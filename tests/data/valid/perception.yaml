# yaml-language-server: $schema=../../../executive/perception.schema.json
# A small valid perception file: the base of the invalid ones in tests/data/invalid/perception.
perceptible:
  - relation: contact
  - relation: attached
    between: [robot, panel]
