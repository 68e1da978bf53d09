"""Task skills of the panel installation, composed of primitives: grasp, position, release, reposition."""
from __future__ import annotations

from typing import Any

import numpy as np

from executive.catalogue import GoalKey, SkillStatus
from executive.debounce import Debounce
from skills.interface import RobotInterface
from skills.primitives import ArmToConfiguration, Attach, ChassisToLocation, Detach, MotionSkill
from skills.skill import Skill, SkillError


class SequenceSkill(Skill):
    """Runs child skills one after another; fails with the first failing child's message."""

    def _children(self, goal: dict[str, Any]) -> list[tuple[Skill, dict[str, Any]]]:
        """The (skill, goal) steps for this goal."""
        raise NotImplementedError

    def setup(self, robot: RobotInterface) -> None:
        super().setup(robot)
        self._robot_for_children = robot

    def _on_start(self, goal: dict[str, Any]) -> None:
        self._steps = self._children(goal)
        for child, _ in self._steps:
            child.setup(self._robot_for_children)
        self._i = 0
        self._start_current()

    def _start_current(self) -> None:
        child, goal = self._steps[self._i]
        child.start(goal)
        self.feedback_message = f"{child.name}: {child.feedback_message}"

    def _on_step(self) -> SkillStatus:
        child, _ = self._steps[self._i]
        status = child.step()
        self.feedback_message = f"{child.name}: {child.feedback_message}"
        if status is SkillStatus.SUCCESS and self._i + 1 < len(self._steps):
            self._i += 1
            self._start_current()
            return SkillStatus.RUNNING
        return status

    def _on_stop(self) -> None:
        self._steps[self._i][0].stop()

    def _on_brake(self) -> bool:
        child = self._steps[self._i][0]
        status = child.step()
        return status is not SkillStatus.RUNNING and child.at_rest


class _SharedSetpoint:
    """The one set-point vector of a robot that concurrent motions each write their own joints of."""

    def __init__(self, robot: RobotInterface) -> None:
        self.robot = robot
        self.q = np.asarray(robot.joint_positions(), float).copy()
        self.qd = np.zeros_like(self.q)


class _JointGroupView:
    """A robot as one child of a :class:`ParallelSkill` sees it: its set-points change only the joints it owns
    (``owned``, robot order), the others keep what their own motion last commanded. Everything else is the robot's."""

    def __init__(self, shared: _SharedSetpoint, owned: np.ndarray) -> None:
        self._shared = shared
        self._owned = owned

    def set_joint_targets(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        s = self._shared
        s.q[self._owned] = np.asarray(positions, float)[self._owned]
        s.qd[self._owned] = 0.0 if velocities is None else np.asarray(velocities, float)[self._owned]
        s.robot.set_joint_targets(s.q.copy(), s.qd.copy())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._shared.robot, name)


class ParallelSkill(Skill):
    """Runs motion children of disjoint joint groups at once (the arm while the chassis drives); SUCCESS when
    every child has succeeded; the first child that fails brakes the others and ends it in FAILURE with that child's
    message. A protective stop brakes every child."""

    def _children(self, goal: dict[str, Any]) -> list[tuple[MotionSkill, dict[str, Any]]]:
        """The (skill, goal) motions for this goal, of disjoint joint groups."""
        raise NotImplementedError

    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        self._steps = self._children(goal)
        groups = [child.group for child, _ in self._steps]
        if len(set(groups)) != len(groups):
            raise SkillError(f"skill {self.name!r}: concurrent motions must move different joint groups, got {groups}")
        shared = _SharedSetpoint(self.robot)
        names = list(self.robot.joint_names)
        for child, _ in self._steps:
            child.setup(self.robot)  # says which joints the robot lacks, if any
            owned = np.asarray([names.index(child.model.joint_names[i]) for i in child._group_indices()])
            child.setup(_JointGroupView(shared, owned))  # type: ignore[arg-type]
        for child, child_goal in self._steps:
            child.start(child_goal)
        self._update_feedback()

    def _update_feedback(self) -> None:
        self.feedback_message = "; ".join(f"{child.name}: {child.feedback_message}" for child, _ in self._steps)

    def _on_step(self) -> SkillStatus:
        statuses = [child.step() for child, _ in self._steps]
        self._update_feedback()
        for (child, _), status in zip(self._steps, statuses):
            if status is SkillStatus.FAILURE:
                return self._abort(f"{child.name}: {child.feedback_message}")
        if all(status is SkillStatus.SUCCESS for status in statuses):
            return SkillStatus.SUCCESS
        return SkillStatus.RUNNING

    def _on_stop(self) -> None:
        for child, _ in self._steps:
            child.stop()

    def _on_brake(self) -> bool:
        for child, _ in self._steps:
            child.step()
        return all(child.status is not SkillStatus.RUNNING and child.at_rest for child, _ in self._steps)


class Grasp(Attach):
    """Attach the panel at the cup. Precondition: something at the cup (else FAILURE saying so)."""

    name = "grasp"
    description = "grasp the panel presented at the cup with the suction (fails if nothing is there)"


class Release(Detach):
    """Release the held panel; SUCCESS once the cup no longer holds it."""

    name = "release"
    description = "release the held panel (success when no longer holding)"


LOST_PANEL = "lost the panel: the cup no longer holds it"


class Position(ParallelSkill):
    """Arm to `installation` while the chassis drives to `installation_{slot}` (goal: slot).

    Post-condition: what the cup held at the start it still holds. A grip lost on the way (the vacuum fails, the
    panel is torn off) for longer than ``grip_grace`` s switches the cup off, brakes the robot and ends in FAILURE
    saying so (a cup that
    lets go and grips again at once, as when the worker nails the panel while the robot settles, has not lost it);
    SUCCESS only with the panel at the cup."""

    name = "position"
    description = ("carry the panel to a wall slot: arm to installation while the chassis drives to "
                   "installation_<slot> (goal: slot)")
    parameters = {"slot": None, "grip_grace": 0.1}
    goal = {"slot": GoalKey((int,))}
    moves = frozenset({"arm", "chassis"})

    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        self._carrying = self.robot.suction_holding()
        self._lost = Debounce()
        super()._on_start(goal)

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        lost = self._carrying and not self.robot.suction_holding()
        if self._lost.update(lost, self.robot.time() if lost else 0.0, seconds=self.params["grip_grace"]):
            return self._lose()
        status = super()._on_step()
        if status is SkillStatus.SUCCESS and self._carrying and not self.robot.suction_holding():
            return self._lose()
        return status

    def _lose(self) -> SkillStatus:
        """The load is gone: the cup is switched off (a cup left on grips whatever touches it next: a panel
        presented again while the robot still drives, a hand), then the robot brakes and the skill fails."""
        assert self.robot is not None
        self.robot.suction_off()
        return self._abort(LOST_PANEL)

    def _children(self, goal: dict[str, Any]) -> list[tuple[MotionSkill, dict[str, Any]]]:
        slot = goal.get("slot", self.params["slot"])
        location = f"installation_{slot}"
        if slot is None or location not in self.model.locations:
            known = sorted(k.split("_", 1)[1] for k in self.model.locations if k.startswith("installation_"))
            raise SkillError(f"skill {self.name!r}: bad or missing goal 'slot' {slot!r}; known slots: {', '.join(known)}")
        return [(ArmToConfiguration(self.model), {"configuration": "installation"}),
                (ChassisToLocation(self.model), {"location": location})]


class Reposition(SequenceSkill):
    """Chassis back to `receiving`, then arm to `receiving`."""

    name = "reposition"
    description = "return to receive the next panel: chassis to receiving, then arm to receiving"
    moves = frozenset({"arm", "chassis"})

    def _children(self, goal: dict[str, Any]) -> list[tuple[Skill, dict[str, Any]]]:
        return [(ChassisToLocation(self.model), {"location": "receiving"}),
                (ArmToConfiguration(self.model), {"configuration": "receiving"})]


