# invalid: attach.motion names a part that is not chassis, arm or tool
# field: attach.motion.legs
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
    position: [clear]
  motion: {legs: [clear]}
