"""The window task's two robots in PyBullet, each a `skills.interface.RobotInterface`: the KUKA iiwa with a suction
cup (`SimArm`, the simulator's arm: `sim.arm`) and the steered UGV (`SimVehicle`, on the same joint control).
"""

from __future__ import annotations

import math

import numpy as np

from robot_models.model import RobotModel
from sim.arm import Joints, SimArm
from sim.physics import pybullet as p
from sim.physics import Physics

__all__ = ["SimArm", "SimVehicle"]


class SimVehicle(Joints):
    """A steered vehicle on a planar virtual base (``base_x``, ``base_y``, ``base_yaw``) plus steering joints; it
    has no cup (``suction_on`` does nothing, it never holds)."""

    def __init__(self, physics: Physics, model: RobotModel) -> None:
        body = p.loadURDF(str(model.urdf_path), useFixedBase=True, physicsClientId=physics.client)
        super().__init__(physics, model, body, position_gain=0.3, velocity_gain=1.0)
        self._base = model.base_indices
        vehicle = model.extra.get("vehicle") or {}
        self._stop_acc = float(vehicle.get("stop_acceleration", 2.0))

    @property
    def suction_active(self) -> bool:
        return False

    def suction_on(self) -> None:
        """No cup."""

    def suction_off(self) -> None:
        """No cup."""

    def suction_holding(self) -> bool:
        return False

    def pose(self) -> np.ndarray:
        """(x, y, yaw) of the chassis frame."""
        return self.joint_positions()[self._base]

    def speed(self) -> float:
        v = self.joint_velocities()[self._base]
        return float(math.hypot(v[0], v[1]))

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The chassis frame's pose."""
        x, y, yaw = self.pose()
        return np.array([x, y, 0.0]), np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])

    def stopping(self) -> tuple[float, float]:
        v = self.speed()
        return (v / self._stop_acc, v * v / (2 * self._stop_acc)) if v > 1e-6 else (0.0, 0.0)
