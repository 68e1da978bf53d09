"""Skills of an arm with a suction cup that picks an object it locates and installs it at a target it locates.

Each skill plans, when it starts, a few tool poses (Cartesian waypoints), solves each with Pinocchio IK on the
robot's URDF (seeded with the previous solution, so the arm moves the least), and moves between them along Ruckig
joint trajectories, verifying the MEASURED joints at each waypoint. Things are found through the robot's
:class:`~skills.interface.Locator` (pose and half extents of a named thing), so the skills work for any box-shaped
object and any target pose:

    pick     above the object's top face, down onto it, suction on (waits for the vacuum), lift
    install  the held object to ``standoff`` m in front of the target, then in along the target's +z axis until it
             is at the target pose; SUCCESS when the located object is within tolerance of the target
    retract  back off ``distance`` m along the cup's axis, then to a named configuration (default ``home``)

The cup face is the model's ``tool_offset`` in its ``tool_frame``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

import numpy as np

from executive.catalogue import GoalKey, SkillStatus
from skills.interface import Locator
from skills.kinematics import Kinematics, UnreachablePoseError, quat_to_matrix
from skills.skill import Skill, SkillError
from skills.trajectory import JointTrajectory, TrajectoryError


@dataclass(frozen=True)
class Move:
    """Move the arm to joint positions ``q`` (the model's arm joints)."""

    q: np.ndarray
    label: str


@dataclass(frozen=True)
class Suction:
    """Switch the vacuum on (wait until the cup holds, at most ``timeout`` s) or off."""

    on: bool
    timeout: float = 0.5


Step = Move | Suction

LOST_OBJECT = "lost the object"
"""How the arm's skills begin the message of a failure because the cup lost what it held."""
REST_WINDOW = 8
"""Control cycles over which the rest check at a waypoint measures the arm's motion (an even number: a servo's
chatter every other cycle cancels)."""

_FLIPS = (np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0]))
"""A box's rotational symmetries (identity and half turns about its three axes)."""


def _pose(position: Any, rotation: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = np.asarray(position, float)
    return t


def _inverse(t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def _fraction(rotation: np.ndarray, s: float) -> np.ndarray:
    """The rotation ``s`` (0..1) of the way along ``rotation`` (about its axis, Rodrigues' formula)."""
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(rotation)) - 1.0) / 2.0)))
    if angle < 1e-6:  # no turn worth interpolating (and no axis to speak of)
        return np.eye(3)
    if math.pi - angle < 1e-6:  # a half turn: the axis from the symmetric part
        axis = np.sqrt(np.maximum(np.diag(rotation) + 1.0, 0.0) / 2.0)
        k = int(np.argmax(axis))
        axis = (rotation[:, k] + np.eye(3)[:, k]) / (2.0 * axis[k])
    else:
        axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                         rotation[1, 0] - rotation[0, 1]]) / (2.0 * math.sin(angle))
    axis = axis / np.linalg.norm(axis)
    k_matrix = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    a = s * angle
    return np.eye(3) + math.sin(a) * k_matrix + (1.0 - math.cos(a)) * (k_matrix @ k_matrix)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """The rotation angle between two rotation matrices (rad)."""
    return float(math.acos(max(-1.0, min(1.0, (np.trace(a.T @ b) - 1.0) / 2.0))))


class ArmPlanSkill(Skill):
    """Runs the steps a subclass plans (:meth:`_plan`) on a fixed-base arm: IK'd moves and suction switching.

    Parameters (shared): ``position_tolerance`` (rad, per joint at a waypoint), ``tracking_tolerance`` (rad, the
    measured joints off their set-point: FAILURE), ``settle_time`` (s), ``rest_velocity`` (rad/s)."""

    parameters: ClassVar[Mapping[str, Any]] = {"position_tolerance": 0.01, "tracking_tolerance": 0.08,
                                               "settle_time": 1.0, "rest_velocity": 0.02}
    moves: ClassVar[frozenset[str]] = frozenset({"arm"})
    line_step: ClassVar[float] = 0.01
    """m: the step along a straight cup path at which :meth:`_trace` checks the arm stays on its branch."""
    line_joint_step: ClassVar[float] = 0.25
    """rad: the most a joint may move over one ``line_step`` of a straight cup path."""
    keep_holding: ClassVar[bool] = False
    """Whether the cup must hold throughout (a grip lost on the way aborts the skill)."""

    def setup(self, robot: Any) -> None:
        super().setup(robot)
        m = self.model
        if not len(m.arm_joints):
            raise SkillError(f"skill {self.name!r}: robot {m.name!r} has no arm joints")
        self._arm = m.arm_indices
        self.kinematics = Kinematics(m.urdf_path, m.joint_names, m.position_lower, m.position_upper)

    # -- planning helpers ------------------------------------------------------------------------------------------
    def _locator(self) -> Locator:
        if not isinstance(self.robot, Locator):
            raise SkillError(f"skill {self.name!r}: the robot cannot locate things (no locate(name))")
        return self.robot

    def _locate(self, name: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if not isinstance(name, str) or not name:
            raise SkillError(f"skill {self.name!r}: goal needs the name of a thing to locate, got {name!r}")
        try:
            pos, quat, half = self._locator().locate(name)
        except KeyError as err:
            raise SkillError(f"skill {self.name!r}: {err.args[0]}") from err
        return np.asarray(pos, float), quat_to_matrix(quat), np.asarray(half, float)

    def _tool(self) -> np.ndarray:
        """The cup face's pose now (4x4), from the measured joints."""
        frame = self.kinematics.fk(self._q(), self.model.tool_frame)
        return _pose(frame.translation + frame.rotation @ np.asarray(self.model.tool_offset), frame.rotation)

    def _ik(self, tool: np.ndarray, seed: np.ndarray, label: str) -> np.ndarray:
        """Joint positions (all joints) putting the cup face at ``tool`` (4x4)."""
        rotation = tool[:3, :3]
        flange = tool[:3, 3] - rotation @ np.asarray(self.model.tool_offset)
        try:  # from the seed first, long enough to converge there (the nearest solution: the arm moves least)
            return self.kinematics.ik(flange, rotation, seed, joints=self._arm, frame=self.model.tool_frame,
                                      seeds=1, max_iterations=400).q
        except UnreachablePoseError:
            pass
        try:
            return self.kinematics.ik(flange, rotation, seed, joints=self._arm, frame=self.model.tool_frame,
                                      seeds=8).q
        except UnreachablePoseError as err:
            raise SkillError(f"skill {self.name!r}: {label} unreachable: {err}") from err

    def _solutions(self, tool: np.ndarray, seed: np.ndarray, label: str, attempts: int = 8) -> list[np.ndarray]:
        """Distinct IK solutions (all joints) for the cup at ``tool``: the one nearest ``seed`` first, then those
        found from deterministic random configurations (the arm's other branches). SkillError if there is none."""
        rotation = tool[:3, :3]
        flange = tool[:3, 3] - rotation @ np.asarray(self.model.tool_offset)
        rng = np.random.default_rng(0)
        lo, hi = self.kinematics.lower[self._arm], self.kinematics.upper[self._arm]
        found: list[np.ndarray] = []
        last: UnreachablePoseError | None = None
        for attempt in range(attempts + 1):
            start = np.asarray(seed, float).copy()
            if attempt:
                start[self._arm] = rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))
            try:
                q = self.kinematics.ik(flange, rotation, start, joints=self._arm, frame=self.model.tool_frame,
                                       seeds=1, max_iterations=400 if not attempt else 150).q
            except UnreachablePoseError as err:
                last = err
                continue
            if all(float(np.max(np.abs(q[self._arm] - other[self._arm]))) > 0.1 for other in found):
                found.append(q)
        if not found:
            raise SkillError(f"skill {self.name!r}: {label} unreachable: {last}")
        return found

    def _trace(self, q: np.ndarray, start: np.ndarray, end: np.ndarray, label: str) -> np.ndarray:
        """Joint positions (all joints) for the cup at ``end``, from ``q`` (the cup at ``start``) along the straight
        line between them in steps of at most ``line_step`` m, each solved from the one before: the solution stays
        on ``q``'s branch, so a joint move between the two stays near the line. SkillError if a step is unreachable
        or would jump to another branch (a joint moving more than ``line_joint_step`` rad in one step)."""
        length = float(np.linalg.norm(end[:3, 3] - start[:3, 3]))
        n = max(1, math.ceil(length / self.line_step))
        relative = start[:3, :3].T @ end[:3, :3]
        for i in range(1, n + 1):
            s = i / n
            pose = _pose(start[:3, 3] + s * (end[:3, 3] - start[:3, 3]), start[:3, :3] @ _fraction(relative, s))
            flange = pose[:3, 3] - pose[:3, :3] @ np.asarray(self.model.tool_offset)
            try:
                nxt = self.kinematics.ik(flange, pose[:3, :3], q, joints=self._arm, frame=self.model.tool_frame,
                                         seeds=1, max_iterations=100).q
            except UnreachablePoseError as err:
                raise SkillError(f"skill {self.name!r}: the line to {label} is unreachable {s * length:.3f} m "
                                 f"along: {err}") from err
            jump = float(np.max(np.abs(nxt[self._arm] - q[self._arm])))
            if jump > self.line_joint_step:
                raise SkillError(f"skill {self.name!r}: the line to {label} leaves the arm's branch "
                                 f"{s * length:.3f} m along (a joint moves {jump:.2f} rad in one step)")
            q = nxt
        return q

    def _path(self, tools: list[tuple[np.ndarray, str]]) -> list[Step]:
        """Moves through cup poses, each IK seeded with the previous solution."""
        q = self._q()
        steps: list[Step] = []
        for tool, label in tools:
            q = self._ik(tool, q, label)
            steps.append(Move(q[self._arm], label))
        return steps

    def _plan(self, goal: dict[str, Any]) -> list[Step]:
        raise NotImplementedError

    # -- running ---------------------------------------------------------------------------------------------------
    def _on_start(self, goal: dict[str, Any]) -> None:
        assert self.robot is not None
        self._steps = self._plan(goal)
        self._i = -1
        self._traj: JointTrajectory | None = None
        self._hold = self._q()
        self._setpoint = self._hold[self._arm].copy()
        self._next()

    def _next(self) -> None:
        assert self.robot is not None
        self._i += 1
        self._finished_at: float | None = None
        self._history: list[np.ndarray] = []  # the measured joints while settling at this step's waypoint
        if self._i >= len(self._steps):
            return
        step = self._steps[self._i]
        if isinstance(step, Suction):
            self._t0 = self.robot.time()
            (self.robot.suction_on if step.on else self.robot.suction_off)()
            self.feedback_message = "suction on, waiting for vacuum" if step.on else "suction off"
            return
        m, idx = self.model, self._arm
        self._traj = JointTrajectory(m.velocity[idx], m.acceleration[idx], m.jerk[idx], self.robot.control_period,
                                     m.position_lower[idx], m.position_upper[idx],
                                     stop_acceleration=m.stop_acceleration[idx], stop_jerk=m.stop_jerk[idx])
        try:
            self._traj.start(self._setpoint, step.q)
        except TrajectoryError as err:
            raise SkillError(f"skill {self.name!r}: cannot plan to {step.label}: {err}") from err
        self.feedback_message = f"moving to {step.label}"

    def _send(self, position: np.ndarray, velocity: np.ndarray) -> None:
        q = self._hold.copy()
        q[self._arm] = position
        qd = np.zeros_like(q)
        qd[self._arm] = velocity
        self._setpoint = np.asarray(position, float).copy()
        self._command(q, qd)

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        if self.keep_holding and not self.robot.suction_holding():
            return self._abort(f"{LOST_OBJECT}: the cup no longer holds it")
        measured = self._q()[self._arm]
        lag = measured - self._setpoint
        if float(np.max(np.abs(lag))) > self.params["tracking_tolerance"]:
            return self._abort(f"the arm does not track its set-point: {float(np.max(np.abs(lag))):.3f} rad off")
        if self._i >= len(self._steps):
            return self._finish()
        step = self._steps[self._i]
        if isinstance(step, Suction):
            if self.robot.suction_holding() is step.on:
                self._next()
            elif self.robot.time() - self._t0 > step.timeout:
                if step.on:
                    self.robot.suction_off()
                return self._fail(f"nothing at the cup: no vacuum after {step.timeout:.2f} s" if step.on
                                  else f"still holding {step.timeout:.2f} s after suction off")
            return SkillStatus.RUNNING
        assert self._traj is not None
        if not self._traj.finished:
            point = self._traj.step()
            self._send(point.position, point.velocity)
            return SkillStatus.RUNNING
        self._send(step.q, np.zeros(len(self._arm)))
        now = self.robot.time()
        self._finished_at = now if self._finished_at is None else self._finished_at
        error = float(np.max(np.abs(measured - step.q)))
        speed = self._motion(measured)
        if error <= self.params["position_tolerance"] and speed <= self.params["rest_velocity"]:
            self._next()
            return SkillStatus.RUNNING
        if now - self._finished_at > self.params["settle_time"]:
            return self._fail(f"did not reach {step.label}: {error:.4f} rad off")
        self.feedback_message = f"settling at {step.label}"
        return SkillStatus.RUNNING

    def _motion(self, measured: np.ndarray) -> float:
        """How fast the arm moves (rad/s, the fastest joint), for the rest check at a waypoint: the measured joints'
        displacement over the last ``REST_WINDOW`` control cycles, unless the reported joint velocity is well above
        the rest velocity. A simulator's position servo can chatter about a set-point it holds (PyBullet's does, a
        few 1e-4 rad every other cycle, reporting a few hundredths of a rad/s), which must not keep the arm from
        ever counting as at rest."""
        assert self.robot is not None
        history = self._history
        history.append(measured.copy())
        del history[:-(REST_WINDOW + 1)]
        if len(history) <= REST_WINDOW:
            return float("inf")
        moved = float(np.max(np.abs(history[-1] - history[0]))) / (REST_WINDOW * self.robot.control_period)
        reported = float(np.max(np.abs(self._qd()[self._arm])))
        return moved if reported <= 5 * self.params["rest_velocity"] else max(moved, reported)

    def _fail(self, message: str) -> SkillStatus:
        self.feedback_message = message
        return SkillStatus.FAILURE

    def _finish(self) -> SkillStatus:
        """The post-condition, once every step is done (default: done)."""
        self.feedback_message = "done"
        return SkillStatus.SUCCESS

    def _on_stop(self) -> None:
        if self._traj is not None and not self._traj.finished:
            self._traj.brake()
        else:
            self._traj = None

    def _on_brake(self) -> bool:
        if self._traj is not None:
            point = self._traj.step()
            self._send(point.position, point.velocity)
            if not point.finished:
                return False
        return float(np.max(np.abs(self._qd()[self._arm]))) <= self.params["rest_velocity"]


class Pick(ArmPlanSkill):
    """Pick the located object (goal or parameter ``object``) by the centre of its top face: the cup above it
    (``approach`` m), down onto it, vacuum on, up ``lift`` m. SUCCESS holding it lifted."""

    name = "pick"
    description = "pick a located object with the suction cup by its top face and lift it (goal: object)"
    parameters = {**ArmPlanSkill.parameters, "object": None, "approach": 0.12, "lift": 0.15, "timeout": 0.5}
    goal = {"object": GoalKey((str,))}
    moves = frozenset({"arm", "tool"})

    def _plan(self, goal: dict[str, Any]) -> list[Step]:
        pos, rot, half = self._locate(goal.get("object", self.params["object"]))
        k = int(np.argmax(np.abs(rot[2, :])))
        normal = rot[:, k] * math.copysign(1.0, rot[2, k])
        face = pos + normal * half[k]
        others = [i for i in range(3) if i != k]
        long_axis = rot[:, max(others, key=lambda i: half[i])]
        z = -normal
        x = long_axis - z * float(long_axis @ z)
        x /= np.linalg.norm(x)
        current_x = self._tool()[:3, 0]
        if float(x @ current_x) < 0:  # the box is symmetric: turn the wrist the least
            x = -x
        rotation = np.column_stack([x, np.cross(z, x), z])
        up = np.array([0.0, 0.0, self.params["lift"]])
        touch = face + normal * 0.002
        steps = self._path([(_pose(face + normal * self.params["approach"], rotation), "above the object"),
                            (_pose(touch, rotation), "the object's top face")])
        lift = self._path_from(steps[-1], [(_pose(touch + up, rotation), "lifted")])
        return [*steps, Suction(True, self.params["timeout"]), *lift]

    def _path_from(self, last: Step, tools: list[tuple[np.ndarray, str]]) -> list[Step]:
        assert isinstance(last, Move)
        q = self._q()
        q[self._arm] = last.q
        steps: list[Step] = []
        for tool, label in tools:
            q = self._ik(tool, q, label)
            steps.append(Move(q[self._arm], label))
        return steps

    def _finish(self) -> SkillStatus:
        assert self.robot is not None
        if not self.robot.suction_holding():
            return self._fail(f"{LOST_OBJECT} while lifting it")
        self.feedback_message = "holding the object, lifted"
        return SkillStatus.SUCCESS


class Install(ArmPlanSkill):
    """Install the held object (goal or parameter ``object``) at the located target (``target``: the pose the
    object must take; its +z axis is the way in): to ``standoff`` m in front of it, then ``approach`` m in front,
    then in. SUCCESS when the located object is within ``install_tolerance`` m and ``install_angle`` rad of the
    target; the cup still holds it (release it with ``release``)."""

    name = "install"
    description = "carry the held object to a located target and insert it along the target axis (goal: object, target)"
    parameters = {**ArmPlanSkill.parameters, "object": None, "target": None, "standoff": 0.25, "approach": 0.06,
                  "install_tolerance": 0.005, "install_angle": 0.035}
    goal = {"object": GoalKey((str,)), "target": GoalKey((str,))}
    keep_holding = True

    def _plan(self, goal: dict[str, Any]) -> list[Step]:
        assert self.robot is not None
        if not self.robot.suction_holding():
            raise SkillError(f"skill {self.name!r}: the cup holds nothing to install")
        self._object = goal.get("object", self.params["object"])
        obj_pos, obj_rot, _ = self._locate(self._object)
        self._target_name = goal.get("target", self.params["target"])
        target_pos, target_rot, _ = self._locate(self._target_name)
        tool = self._tool()
        object_in_tool = _inverse(tool) @ _pose(obj_pos, obj_rot)
        axis = target_rot[:, 2]
        best: tuple[float, list[Step]] | None = None
        problems = []
        for flip in _FLIPS:
            rot = target_rot @ flip
            candidate = _pose(target_pos, rot) @ _inverse(object_in_tool)
            if float(candidate[:3, 2] @ axis) < 0.5:
                continue  # the cup must push the object in, not pull it
            # Upright first, where it is (at the target's height, no nearer the target than the stand-off), then
            # to the stand-off, then in along the axis: the in-line poses are traced back from each solution at
            # the target, so the whole insertion lies on one branch of the arm (joint moves stay near the line).
            upright = candidate.copy()
            upright[:3, 3] += (np.append(obj_pos[:2], target_pos[2]) - target_pos)
            back = float((upright[:3, 3] - (candidate[:3, 3] - axis * self.params["standoff"])) @ axis)
            if back > 0:
                upright[:3, 3] -= axis * back
            try:
                q_upright = self._ik(upright, self._q(), "upright, at the target's height")
                ends = self._solutions(candidate, q_upright, "the target")
            except SkillError as err:
                problems.append(str(err))
                continue
            for q_end in ends:
                try:
                    line = self._line_in(candidate, axis, q_end)
                except SkillError as err:
                    problems.append(str(err))
                    continue
                steps: list[Step] = [Move(q_upright[self._arm], "upright, at the target's height"), *line]
                moves = [s.q for s in steps if isinstance(s, Move)]
                cost = float(np.sum(np.abs(moves[0] - self._q()[self._arm])) + np.sum(np.abs(moves[1] - moves[0])))
                cost += self._limit_penalty(moves[1:])
                if best is None or cost < best[0]:
                    best = (cost, steps)
        if best is None:
            raise SkillError(f"skill {self.name!r}: no way to install {self._object!r} at {self._target_name!r}: "
                             + ("; ".join(problems) or "the cup would pull it in"))
        return best[1]

    def _limit_penalty(self, moves: list[np.ndarray], margin: float = 0.1) -> float:
        """How close the moves come to the joint limits (0 when every joint stays ``margin`` rad inside them; a
        joint at its limit costs as much as 5 rad of travel): an insertion at a limit has no room to correct."""
        lo, hi = self.kinematics.lower[self._arm], self.kinematics.upper[self._arm]
        short = [np.maximum(0.0, margin - np.minimum(q - lo, hi - q)) for q in moves]
        return float(5.0 * np.sum(short) / margin)

    def _line_in(self, target: np.ndarray, axis: np.ndarray, q_end: np.ndarray) -> list[Step]:
        """The moves from the stand-off in to the cup pose ``target`` along ``axis``, traced back from the
        solution ``q_end`` at the target."""
        labelled = [(self.params["approach"] / 2, "half-way in"), (self.params["approach"], "in front of the target"),
                    (self.params["standoff"], "the stand-off before the target")]
        q, at = q_end, target
        moves: list[Step] = [Move(q_end[self._arm], "the target")]
        for distance, label in labelled:
            pose = target.copy()
            pose[:3, 3] -= axis * distance
            q = self._trace(q, at, pose, label)
            at = pose
            moves.insert(0, Move(q[self._arm], label))
        return moves

    def _finish(self) -> SkillStatus:
        pos, rot, _ = self._locate(self._object)
        target_pos, target_rot, _ = self._locate(self._target_name)
        error = float(np.linalg.norm(pos - target_pos))
        angle = min(_angle(rot, target_rot @ flip) for flip in _FLIPS)
        if error > self.params["install_tolerance"] or angle > self.params["install_angle"]:
            return self._fail(f"{self._object} is {error * 1000:.1f} mm, {math.degrees(angle):.1f} deg off "
                              f"{self._target_name}")
        self.feedback_message = f"{self._object} at {self._target_name} ({error * 1000:.1f} mm)"
        return SkillStatus.SUCCESS


class Retract(ArmPlanSkill):
    """Back the cup off ``distance`` m along its axis, then move the arm to a named ``configuration``."""

    name = "retract"
    description = "back the cup off along its axis, then move the arm to a named configuration (default home)"
    parameters = {**ArmPlanSkill.parameters, "distance": 0.10, "configuration": "home"}
    goal = {"distance": GoalKey((float, int), required=False), "configuration": GoalKey((str,), required=False)}

    def _plan(self, goal: dict[str, Any]) -> list[Step]:
        tool = self._tool()
        back = tool.copy()
        back[:3, 3] -= tool[:3, 2] * float(goal.get("distance", self.params["distance"]))
        name = str(goal.get("configuration", self.params["configuration"]))
        try:
            rest = self.model.configuration(name)
        except KeyError as err:
            raise SkillError(f"skill {self.name!r}: {err.args[0]}") from err
        q = self._trace(self._q(), tool, back, "backed off")  # straight out: the cup must not drag the object
        return [Move(q[self._arm], "backed off"), Move(rest, f"arm configuration {name!r}")]
