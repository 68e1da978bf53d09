# invalid: attach.behaviours.position is a name, not a list
# field: attach.behaviours.position
version: 1
parameters:
  reaction_time: 0.1 s
guards:
  clear:
    expr: worker_robot_distance > 1.2 m
    description: the worker is far enough
    check: always
attach:
  behaviours:
    position: clear
  motion: [clear]
