# yaml-language-server: $schema=../../../../executive/perception.schema.json
# What the box hand-over robot perceives: a site camera sees contacts, the box in the hand-over zone and the box in
# the worker's hands; the cup's vacuum sensor tells its attachment. Nothing is undetectable.
perceptible:
  - relation: contact
  - relation: within
  - relation: holding
  - relation: attached
