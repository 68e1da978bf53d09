# invalid: between given as text
# field: perceptible[1].between
perceptible:
  - relation: contact
  - relation: attached
    between: robot
