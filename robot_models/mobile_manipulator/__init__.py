"""The mobile manipulator: a planar base (x, y, yaw), a UR10-like 6-DOF arm on a column and a suction cup."""
