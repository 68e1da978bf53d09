"""Robot descriptions (URDF + YAML) shipped as package data."""

from robot_models.model import RobotModel, RobotModelError, load

__all__ = ["RobotModel", "RobotModelError", "load"]
