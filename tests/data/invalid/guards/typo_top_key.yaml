# invalid: a typo'd top-level key (gaurds for guards)
# field: gaurds
version: 1
parameters:
  reaction_time: 0.1 s
gaurds:
  clear:
    expr: worker_robot_distance > 1.2 m
    description: the worker is far enough
    check: always
attach:
  behaviours:
    position: [clear]
  motion: [clear]
