"""The two-robot window installation task: its task file, world, robots and episodes (a ``wrc.tasks`` plugin,
:mod:`sim.window_installation.plugin`)."""
