"""An example task plugin for wrc-executive: a fixed KUKA iiwa takes a box from a simulated worker and sets it on a
shelf. Written only against the plugin API (``sim.taskplugin``) and the simulator's core; see docs/tasks.md, "Write
your own task"."""
