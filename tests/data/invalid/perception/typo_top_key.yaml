# invalid: a typo'd top-level key (perceptable)
# field: perceptable
perceptable:
  - relation: contact
  - relation: attached
    between: [robot, panel]
