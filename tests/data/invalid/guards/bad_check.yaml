# invalid: check: sometimes (always or start)
# field: guards.clear.check
version: 1
parameters:
  reaction_time: 0.1 s
guards:
  clear:
    expr: worker_robot_distance > 1.2 m
    description: the worker is far enough
    check: sometimes
attach:
  behaviours:
    position: [clear]
  motion: [clear]
