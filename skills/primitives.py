"""Primitive skills: suction attach/detach, arm to a configuration or tool pose, chassis to a location or pose."""
from __future__ import annotations

from typing import Any, Callable, ClassVar, Mapping

import numpy as np

from executive.catalogue import GoalKey, SkillStatus
from skills.interface import SpeedOverride
from skills.kinematics import Kinematics, UnreachablePoseError, quat_to_matrix
from skills.skill import Skill, SkillError
from skills.trajectory import JointTrajectory, TrajectoryError


class MotionSkill(Skill):
    """Moves one joint group (arm or base) along a Ruckig trajectory and verifies the MEASURED end state.

    Parameters:
        position_tolerance: Final |measured - target| allowed per joint (rad or m).
        tracking_tolerance: |measured - set-point| during the motion beyond which the skill fails at once.
        settle_time: Time after the trajectory ends for the joints to settle within tolerance (s).
        rest_velocity: Measured speed below which a joint counts as at rest.
    """

    group: ClassVar[str] = "arm"
    moves: ClassVar[frozenset[str]] = frozenset({"arm"})
    parameters: ClassVar[Mapping[str, Any]] = {
        "position_tolerance": 0.002, "tracking_tolerance": 0.05, "settle_time": 1.0, "rest_velocity": 0.01,
    }

    def _group_indices(self) -> np.ndarray:
        return self.model.arm_indices if self.group == "arm" else self.model.base_indices

    @property
    def _group_names(self) -> list[str]:
        return [self.model.joint_names[i] for i in self._group_indices()]

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        """The group's target positions and a label for messages."""
        raise NotImplementedError

    def _named(self, goal: dict[str, Any], key: str, known: Mapping[str, Any], lookup: Callable[[str], Any],
               label: str) -> tuple[np.ndarray, str]:
        """The target named by goal (or parameter) ``key``, looked up in the model; a missing or unknown name is a
        SkillError listing the known ones."""
        name = goal.get(key, self.params[key])
        if name is None:
            raise SkillError(f"skill {self.name!r}: goal needs {key!r}; known: {sorted(known)}")
        try:
            return np.asarray(lookup(str(name)), float), f"{label} {name!r}"
        except KeyError as exc:
            raise SkillError(f"skill {self.name!r}: {exc.args[0]}") from exc

    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        idx = self._group_indices()
        target, self._label = self._target(goal)
        m = self.model
        self._traj = JointTrajectory(m.velocity[idx], m.acceleration[idx], m.jerk[idx], self.robot.control_period,
                                     m.position_lower[idx], m.position_upper[idx],
                                     stop_acceleration=m.stop_acceleration[idx], stop_jerk=m.stop_jerk[idx])
        self._hold = self._q()
        self._overridden = isinstance(self.robot, SpeedOverride)  # once: a protocol check is slow
        try:
            self._traj.start(self._hold[idx], target)
        except TrajectoryError as exc:
            raise SkillError(f"skill {self.name!r}: cannot plan to {self._label}: {exc}") from exc
        self._target_q = np.asarray(target, float)
        self._setpoint = self._hold[idx].copy()
        self._finished_at: float | None = None
        self.feedback_message = f"moving to {self._label}"

    def _send(self, position: np.ndarray, velocity: np.ndarray) -> None:
        idx = self._group_indices()
        q = self._hold.copy()
        q[idx] = position
        qd = np.zeros_like(q)
        qd[idx] = velocity
        self._setpoint = np.asarray(position, float).copy()
        self._command(q, qd)

    def _worst(self, error: np.ndarray) -> tuple[str, float]:
        i = int(np.argmax(np.abs(error)))
        return self._group_names[i], float(error[i])

    def _unit(self, joint: str) -> str:
        return "m" if joint in ("base_x", "base_y") else "rad"

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        idx = self._group_indices()
        measured = self._q()[idx]
        lag = measured - self._setpoint
        if np.max(np.abs(lag)) > self.params["tracking_tolerance"]:
            joint, err = self._worst(lag)
            self._send(measured, np.zeros(len(idx)))  # hold where it is
            self.feedback_message = (f"joint {joint!r} does not track its set-point: error {err:+.4f} "
                                     f"{self._unit(joint)} (tolerance {self.params['tracking_tolerance']}) "
                                     f"moving to {self._label}")
            return SkillStatus.FAILURE
        if not self._traj.finished:
            if self._overridden:
                self._traj.limit_speed(self.robot.speed_override)  # type: ignore[attr-defined]
            point = self._traj.step()
            self._send(point.position, point.velocity)
            return SkillStatus.RUNNING
        self._send(self._target_q, np.zeros(len(idx)))
        now = self.robot.time()
        if self._finished_at is None:
            self._finished_at = now
        error = measured - self._target_q
        speed = np.abs(self._qd()[idx])
        if np.max(np.abs(error)) <= self.params["position_tolerance"] and np.max(speed) <= self.params["rest_velocity"]:
            self.feedback_message = f"reached {self._label}"
            return SkillStatus.SUCCESS
        if now - self._finished_at > self.params["settle_time"]:
            joint, err = self._worst(error)
            self.feedback_message = (f"joint {joint!r} did not reach {self._label}: error {err:+.4f} "
                                     f"{self._unit(joint)} (tolerance {self.params['position_tolerance']})")
            return SkillStatus.FAILURE
        self.feedback_message = f"settling at {self._label}"
        return SkillStatus.RUNNING

    def _on_stop(self) -> None:
        self._traj.brake()  # a protective stop: within the model's stop limits

    def _on_brake(self) -> bool:
        point = self._traj.step()
        self._send(point.position, point.velocity)
        return bool(point.finished and np.max(np.abs(self._qd()[self._group_indices()])) <= self.params["rest_velocity"])


class ArmToConfiguration(MotionSkill):
    """Arm to a named configuration (goal or parameter `configuration`)."""

    name = "arm_to_configuration"
    description = "move the arm to a named configuration (goal: configuration)"
    group = "arm"
    parameters = {**MotionSkill.parameters, "configuration": None}
    goal = {"configuration": GoalKey((str,))}

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        return self._named(goal, "configuration", self.model.configurations, self.model.configuration,
                           "arm configuration")


class ArmToPose(MotionSkill):
    """Arm (only) to a tool pose via IK: goal `position` (3,) and `quaternion` (x, y, z, w)."""

    name = "arm_to_pose"
    description = "move the arm so the tool reaches a pose, via IK (goal: position, quaternion xyzw)"
    group = "arm"
    goal = {"position": GoalKey((list, tuple)), "quaternion": GoalKey((list, tuple))}

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        if "position" not in goal or "quaternion" not in goal:
            raise SkillError(f"skill {self.name!r}: goal needs 'position' and 'quaternion', got {sorted(goal)}")
        m = self.model
        kin = Kinematics(m.urdf_path, m.joint_names, m.position_lower, m.position_upper)
        label = f"tool pose {np.round(np.asarray(goal['position'], float), 3).tolist()}"
        try:
            sol = kin.ik(goal["position"], quat_to_matrix(goal["quaternion"]), self._q(), joints=m.arm_indices,
                         frame=m.tool_frame)
        except UnreachablePoseError as exc:
            raise SkillError(f"skill {self.name!r}: {exc}") from exc
        return sol.q[m.arm_indices], label


class ChassisToLocation(MotionSkill):
    """Chassis to a named base location (goal or parameter `location`)."""

    name = "chassis_to_location"
    description = "drive the chassis to a named location (goal: location)"
    group = "base"
    moves = frozenset({"chassis"})
    parameters = {**MotionSkill.parameters, "location": None}
    goal = {"location": GoalKey((str,))}

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        return self._named(goal, "location", self.model.locations, self.model.location, "location")


class ChassisToPose(MotionSkill):
    """Chassis to a pose: goal `pose` = (x, y, yaw)."""

    name = "chassis_to_pose"
    description = "drive the chassis to a pose (goal: pose = x, y, yaw)"
    group = "base"
    moves = frozenset({"chassis"})
    goal = {"pose": GoalKey((list, tuple))}

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        pose = np.asarray(goal.get("pose", ()), float)
        if pose.shape != (3,):
            raise SkillError(f"skill {self.name!r}: goal 'pose' must be (x, y, yaw), got {goal.get('pose')!r}")
        return pose, f"base pose {np.round(pose, 3).tolist()}"


class _SuctionSkill(Skill):
    """Switches the vacuum on (``holding``) or off, and waits at most ``timeout`` s until the cup reports holding
    something, or nothing."""

    parameters = {"timeout": 0.5}
    moves = frozenset({"tool"})
    holding: ClassVar[bool]

    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        self._t0 = self.robot.time()
        if self.holding:
            self.robot.suction_on()
            self.feedback_message = "suction on, waiting for vacuum"
        else:
            self.robot.suction_off()
            self.feedback_message = "suction off"

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        timeout = self.params["timeout"]
        if self.robot.suction_holding() is self.holding:
            self.feedback_message = "holding" if self.holding else "released"
            return SkillStatus.SUCCESS
        if self.robot.time() - self._t0 <= timeout:
            return SkillStatus.RUNNING
        if self.holding:
            self.robot.suction_off()
            self.feedback_message = f"nothing at the cup: no vacuum after {timeout:.2f} s (suction switched off)"
        else:
            self.feedback_message = f"still holding {timeout:.2f} s after suction off"
        return SkillStatus.FAILURE


class Attach(_SuctionSkill):
    """Switch the vacuum on; SUCCESS once the cup holds something, FAILURE if nothing is at the cup."""

    name = "attach"
    description = "switch the suction on and wait until it holds (fails if nothing is at the cup)"
    holding = True


class Detach(_SuctionSkill):
    """Switch the vacuum off; SUCCESS once the cup no longer holds anything."""

    name = "detach"
    description = "switch the suction off and wait until nothing is held"
    holding = False
