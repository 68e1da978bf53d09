# yaml-language-server: $schema=../../executive/perception.schema.json
# What the window-installation robots perceive: the site's semantic graph (cameras on the site see contacts and the
# goal area, the arm's force sensor its attachment, the opening's latch sensors the fixing). Nothing is undetectable.
perceptible:
  - relation: contact
  - relation: within
  - relation: attached
  - relation: fixed
