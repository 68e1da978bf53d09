# invalid: a parameter whose name is not an identifier
# field: parameters.1st
version: 1
parameters:
  1st: 0.1 s
guards:
  clear:
    expr: worker_robot_distance > 1.2 m
    description: the worker is far enough
    check: always
attach:
  behaviours:
    position: [clear]
  motion: [clear]
