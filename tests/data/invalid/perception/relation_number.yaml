# invalid: a relation that is a number
# field: perceptible[0].relation
perceptible:
  - relation: 3
  - relation: attached
    between: [robot, panel]
