# yaml-language-server: $schema=../../executive/perception.schema.json
# What the panel robot can perceive (paper section 4.2). Everything not listed is undetectable (R_u).
perceptible:
  - relation: contact          # the tool camera sees contacts among the entities in its view
  - relation: attached         # the suction cup's force sensor tells that it holds a panel
    between: [robot, panel]
