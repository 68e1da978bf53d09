# invalid: a rule without its relation
# field: perceptible[1].relation
perceptible:
  - relation: contact
  - between: [robot, panel]
