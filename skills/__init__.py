"""Robot skills built on Pinocchio kinematics and Ruckig trajectories, driving any `RobotInterface`."""
