# invalid: a typo'd key in a guard (chek for check)
# field: guards.clear.chek
version: 1
parameters:
  reaction_time: 0.1 s
guards:
  clear:
    expr: worker_robot_distance > 1.2 m
    description: the worker is far enough
    chek: always
attach:
  behaviours:
    position: [clear]
  motion: [clear]
