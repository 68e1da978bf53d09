# yaml-language-server: $schema=../../../executive/guards/guards.schema.json
# A small valid guard file: the base of the invalid ones in tests/data/invalid/guards (each breaks one thing).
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
  motion: [clear]
