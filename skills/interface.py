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

    def stopping(self) -> tuple[float, float]:
        """The robot's protective stop if it began now: (stopping time T_s in s, stopping distance S_s in m).

        T_s is the time until every joint is at rest, S_s how far the fastest point of the robot (tool, chassis, any
        link) can travel meanwhile, both from the MEASURED joint state and the robot's stop limits (what its drives
        do in a protective stop, not its motion limits); (0, 0) at rest. These are ISO/TS 15066's T_s and S_s for
        speed and separation monitoring. A real driver reports its safety controller's figures;
        `sim.panel_installation.robot.SimRobot` plans the time-optimal stop (`skills.trajectory.StopPlanner`) and bounds
        its Cartesian travel (`skills.kinematics.Kinematics.stopping_distance`)."""
        ...

    def time(self) -> float:
        """The robot's clock (s)."""
        ...


@runtime_checkable
class Locator(Protocol):
    """A robot that can locate named things (a camera with pose estimation, a motion-capture system, a map): what
    skills that act on objects at unknown places need beside `RobotInterface`."""

    def locate(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The thing's pose and extent now: centre position (3,), orientation quaternion xyzw (4,) and the half
        extents (3,) of its bounding box along its own axes (m). Raises KeyError naming what it can locate."""
        ...


@runtime_checkable
class SpeedOverride(Protocol):
    """A robot whose motions a safety-rated speed override may slow (ISO/TS 15066 speed and separation monitoring:
    a robot may go on at reduced speed where the separation allows that speed): every motion skill moves its joints at
    most ``speed_override`` times their velocity limits. A robot without it moves at its full limits."""

    speed_override: float
    """The fraction (0, 1] of the velocity limits the robot's motions may use now."""
