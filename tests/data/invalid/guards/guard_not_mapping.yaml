# invalid: a guard given as a bare expression, not a mapping
# field: guards.clear
version: 1
parameters:
  reaction_time: 0.1 s
guards:
  clear: worker_robot_distance > 1.2 m
attach:
  behaviours:
    position: [clear]
  motion: [clear]
