"""The skill contract: configure without a robot, `setup(robot)`, `start(goal)`, non-blocking `step()`, `stop()`.

Shaped for a py_trees action leaf: `__init__` ↔ constructor, `setup` ↔ setup, `start` ↔ initialise,
`step` ↔ update, `stop` ↔ terminate. `stop()` is a protective stop, within the robot's stop limits. After `stop()`
the caller keeps calling `step()`: it returns RUNNING while the robot decelerates and FAILURE ("stopped ...") once it
is at rest (`at_rest` is then True).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, ClassVar, Mapping

import numpy as np

from executive.catalogue import GoalKey, SkillStatus
from robot_models.model import RobotModel, load
from skills.interface import RobotInterface


class SkillError(RuntimeError):
    """A skill was used against its life cycle (e.g. `step()` before `start()`) or given a bad goal."""


class Skill(ABC):
    """Base class of every skill.

    Args:
        model: A `RobotModel`, a registered robot name or a YAML path.
        **params: Skill parameters (see each subclass); unknown names raise TypeError.
    """

    name: ClassVar[str] = "skill"
    description: ClassVar[str] = "a skill"
    parameters: ClassVar[Mapping[str, Any]] = {}
    goal: ClassVar[Mapping[str, GoalKey]] = {}
    """The keys `start(goal)` reads, each with its types and whether a call must give it: a compiled tree's calls
    are checked against them (`executive.catalogue.SkillInfo.goal_problems`)."""
    moves: ClassVar[frozenset[str]] = frozenset()
    """What the skill moves, among `executive.catalogue.PARTS`: the guard file's ``attach.motion`` guards every skill
    that moves the chassis or the arm, whatever it is called."""

    def __init__(self, model: RobotModel | str | Path = "mobile_manipulator", **params: Any) -> None:
        self.model: RobotModel = model if isinstance(model, RobotModel) else load(model)
        unknown = set(params) - set(self.parameters)
        if unknown:
            raise TypeError(f"skill {self.name!r}: unknown parameter(s) {sorted(unknown)}; "
                            f"known: {sorted(self.parameters)}")
        self.params: dict[str, Any] = {**self.parameters, **params}
        self.robot: RobotInterface | None = None
        self.status: SkillStatus | None = None
        self.feedback_message: str = ""
        self.goal: dict[str, Any] = {}
        self._stopping = False
        self._abort_message = ""
        self.at_rest = True

    def setup(self, robot: RobotInterface) -> None:
        """Connect to the robot (checks it has the model's joints)."""
        missing = [j for j in self.model.joint_names if j not in list(robot.joint_names)]
        if missing:
            raise SkillError(f"skill {self.name!r}: robot lacks joints {missing} of model {self.model.name!r}")
        self.robot = robot
        self._robot_index = np.asarray([list(robot.joint_names).index(j) for j in self.model.joint_names])

    def start(self, goal: Mapping[str, Any] | None = None) -> None:
        """Begin working towards `goal`; raises SkillError on a bad goal."""
        if self.robot is None:
            raise SkillError(f"skill {self.name!r}: start() before setup(robot)")
        self.goal = dict(goal or {})
        self._stopping = False
        self._abort_message = ""
        self.at_rest = False
        self.status = SkillStatus.RUNNING
        self.feedback_message = "started"
        self._on_start(self.goal)

    def step(self) -> SkillStatus:
        """One control cycle; never blocks. Terminal statuses repeat on later calls."""
        if self.status is None:
            raise SkillError(f"skill {self.name!r}: step() before start()")
        if self.status is not SkillStatus.RUNNING:
            return self.status
        if self._stopping:
            if self._on_brake():
                self.at_rest = True
                self.feedback_message = self._abort_message or "stopped: at rest, goal not reached"
                self.status = SkillStatus.FAILURE
            return self.status
        status = self._on_step()
        if status is not SkillStatus.RUNNING:
            self.at_rest = True
        self.status = status
        return status

    def stop(self) -> None:
        """Protective stop: decelerate within the robot's STOP limits (`RobotModel.stop_acceleration`,
        `stop_jerk`; what `RobotInterface.stopping()` predicts) and hold; keep calling `step()` until it stops
        RUNNING."""
        if self.status is SkillStatus.RUNNING and not self._stopping:
            self._stopping = True
            self.feedback_message = "stopping"
            self._on_stop()

    # -- for subclasses ------------------------------------------------------------------------------------------
    def _abort(self, message: str) -> SkillStatus:
        """A post-condition no longer holds: brake within the stop limits, then end in FAILURE saying ``message``
        (returned by `_on_step` as RUNNING while braking)."""
        self._abort_message = message
        self._stopping = True
        self.feedback_message = f"stopping: {message}"
        self._on_stop()
        return SkillStatus.RUNNING

    def _q(self) -> np.ndarray:
        """Measured positions in the model's joint order."""
        assert self.robot is not None
        return np.asarray(self.robot.joint_positions(), float)[self._robot_index]

    def _qd(self) -> np.ndarray:
        """Measured velocities in the model's joint order."""
        assert self.robot is not None
        return np.asarray(self.robot.joint_velocities(), float)[self._robot_index]

    def _command(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Send set-points given in the model's joint order."""
        assert self.robot is not None
        n = len(self.robot.joint_names)
        full_q = np.asarray(self.robot.joint_positions(), float).copy() if n != len(q) else np.empty(n)
        full_q[self._robot_index] = q
        full_qd = None
        if qd is not None:
            full_qd = np.zeros(n)
            full_qd[self._robot_index] = qd
        self.robot.set_joint_targets(full_q, full_qd)

    @abstractmethod
    def _on_start(self, goal: dict[str, Any]) -> None:
        """Plan for the goal (called by `start`)."""

    @abstractmethod
    def _on_step(self) -> SkillStatus:
        """One cycle of work; set `feedback_message`."""

    def _on_stop(self) -> None:
        """Begin braking within the model's stop limits (default: nothing to brake)."""

    def _on_brake(self) -> bool:
        """One braking cycle; True once at rest (default: at rest at once)."""
        return True
