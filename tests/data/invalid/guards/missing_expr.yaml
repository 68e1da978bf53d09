# invalid: a guard without its expr
# field: guards.clear.expr
version: 1
parameters:
  reaction_time: 0.1 s
guards:
  clear:
    description: the worker is far enough
    check: always
attach:
  behaviours:
    position: [clear]
  motion: [clear]
