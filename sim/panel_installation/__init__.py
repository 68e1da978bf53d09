"""The wall-panel installation task: its task file, world, simulated worker, scripted operator and episodes (a
``wrc.tasks`` plugin, :mod:`sim.panel_installation.plugin`)."""
