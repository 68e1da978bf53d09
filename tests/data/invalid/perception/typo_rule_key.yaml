# invalid: a typo'd rule key (betwen)
# field: perceptible[1].betwen
perceptible:
  - relation: contact
  - relation: attached
    betwen: [robot, panel]
