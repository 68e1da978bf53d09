# invalid: between names one type, not two
# field: perceptible[1].between
perceptible:
  - relation: contact
  - relation: attached
    between: [robot]
