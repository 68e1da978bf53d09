"""Task skills of the panel installation, composed of primitives: grasp, position, release, reposition."""
from __future__ import annotations

from typing import Any

from skills.interface import RobotInterface
from skills.primitives import ArmToConfiguration, Attach, ChassisToLocation, Detach
from skills.skill import Skill, SkillError, SkillStatus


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


class Grasp(Attach):
    """Attach the panel at the cup. Precondition: something at the cup (else FAILURE saying so)."""

    name = "grasp"
    description = "grasp the panel presented at the cup with the suction (fails if nothing is there)"


class Release(Detach):
    """Release the held panel; SUCCESS once the cup no longer holds it."""

    name = "release"
    description = "release the held panel (success when no longer holding)"


LOST_PANEL = "lost the panel: the cup no longer holds it"


class Position(SequenceSkill):
    """Arm to `installation`, then chassis to `installation_{slot}` (goal: slot).

    Post-condition: what the cup held at the start it still holds. A grip lost on the way (the vacuum fails, the
    panel is torn off) for longer than ``grip_grace`` s brakes the robot and ends in FAILURE saying so (a cup that
    lets go and grips again at once, as when the worker nails the panel while the robot settles, has not lost it);
    SUCCESS only with the panel at the cup."""

    name = "position"
    description = "carry the panel to a wall slot: arm to installation, chassis to installation_<slot> (goal: slot)"
    parameters = {"slot": None, "grip_grace": 0.1}
    moves = frozenset({"arm", "chassis"})

    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        self._carrying = self.robot.suction_holding()
        self._lost_since: float | None = None
        super()._on_start(goal)

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        if self._carrying and not self.robot.suction_holding():
            now = self.robot.time()
            self._lost_since = now if self._lost_since is None else self._lost_since
            if now - self._lost_since >= self.params["grip_grace"]:
                return self._abort(LOST_PANEL)
        else:
            self._lost_since = None
        status = super()._on_step()
        if status is SkillStatus.SUCCESS and self._carrying and not self.robot.suction_holding():
            return self._abort(LOST_PANEL)
        return status

    def _children(self, goal: dict[str, Any]) -> list[tuple[Skill, dict[str, Any]]]:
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


