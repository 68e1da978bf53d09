"""The PyBullet simulation: robot, panel-installation scene, simulated workers, perception and recorder."""
