"""`RobotInterface`: what a skill needs from a robot (a simulator or a real driver can implement it)."""
from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

import numpy as np


@runtime_checkable
class RobotInterface(Protocol):
    """A position-controlled robot with a suction cup. Joint vectors follow `joint_names`."""

    @property
    def joint_names(self) -> Sequence[str]:
        """Names of all actuated joints, in the order of every joint vector."""
        ...

    @property
    def control_period(self) -> float:
        """Seconds between two set-points (one skill step)."""
        ...

    @property
    def suction_active(self) -> bool:
        """True while the vacuum is switched on (holding or not)."""
        ...

    def joint_positions(self) -> np.ndarray:
        """Measured joint positions (rad or m)."""
        ...

    def joint_velocities(self) -> np.ndarray:
        """Measured joint velocities."""
        ...

    def set_joint_targets(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Position set-points for all joints (optionally with feed-forward velocities)."""
        ...

    def suction_on(self) -> None:
        """Switch the vacuum on."""
        ...

    def suction_off(self) -> None:
        """Switch the vacuum off (releases anything held)."""
        ...

    def suction_holding(self) -> bool:
        """Vacuum/force sensor: True when the cup holds something."""
        ...

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured tool frame pose: position (3,) and quaternion (x, y, z, w) (4,) in the world."""
        ...

    def time(self) -> float:
        """The robot's clock (s)."""
        ...
