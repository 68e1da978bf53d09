"""A steered vehicle's skill: drive to a named place with its own kinematics.

The vehicle is an Ackermann-steered four-wheeler, modelled as a bicycle about its rear axle: the rear axle's mid
point moves along the heading, and the path's curvature is ``tan(steering) / wheelbase``. So every path the vehicle
drives has curvature at most ``tan(max_steering) / wheelbase``: :func:`dubins` gives the shortest such path between
two poses (Dubins' six words), and :class:`DriveTo` drives it to a place's pre-approach pose, then straight to the
place (no turning close to what stands there). The speed along the path is a Ruckig profile within the vehicle's
speed, acceleration and jerk limits (a jerk-limited start and stop); a protective stop brakes along the path within
its stop limits. The steering switches at the ends of the path's arcs, as on a Dubins path.

The robot's joints are its planar pose (``base_x``, ``base_y``, ``base_yaw``: the chassis frame) and the front
wheels' steering angles; the skill commands them all, every control cycle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Result, Ruckig

from executive.catalogue import GoalKey, SkillStatus
from skills.skill import Skill, SkillError

VEHICLE_KEYS = ("wheelbase", "track", "reference", "max_steering", "max_speed", "max_acceleration", "max_jerk",
                "stop_acceleration", "stop_jerk", "approach")


@dataclass(frozen=True)
class Vehicle:
    """A vehicle's steering kinematics and limits (the ``vehicle`` section of its robot YAML)."""

    wheelbase: float
    track: float
    reference: float
    """The rear axle's x in the chassis frame (m): the bicycle model's reference point."""
    max_steering: float
    max_speed: float
    max_acceleration: float
    max_jerk: float
    stop_acceleration: float
    stop_jerk: float
    approach: float
    """Length (m) of the straight final approach to a place."""

    @property
    def min_radius(self) -> float:
        """The tightest turn of the rear axle's mid point (m)."""
        return self.wheelbase / math.tan(self.max_steering)

    @classmethod
    def of(cls, section: Any, where: str) -> Vehicle:
        """The vehicle of a robot YAML's ``vehicle`` section; raises SkillError naming the file and the key."""
        if not isinstance(section, Mapping):
            raise SkillError(f"{where}: missing key 'vehicle' (a mapping of {', '.join(VEHICLE_KEYS)})")
        values: dict[str, float] = {}
        for key in VEHICLE_KEYS:
            value = section.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise SkillError(f"{where}: key 'vehicle.{key}' must be a number, got {value!r}")
            if key != "reference" and value <= 0:
                raise SkillError(f"{where}: key 'vehicle.{key}' must be > 0, got {value!r}")
            values[key] = float(value)
        if values["max_steering"] >= math.pi / 2:
            raise SkillError(f"{where}: key 'vehicle.max_steering' must be < pi/2 rad, got {values['max_steering']}")
        return cls(**values)

    def steering(self, curvature: float) -> tuple[float, float]:
        """The (left, right) front wheel angles of a turn of this curvature (Ackermann: the inner wheel turns more)."""
        if abs(curvature) < 1e-12:
            return 0.0, 0.0
        radius = 1.0 / curvature
        left = math.atan(self.wheelbase / (radius - self.track / 2))
        right = math.atan(self.wheelbase / (radius + self.track / 2))
        return left, right


# ------------------------------------------------------------------------------------------------ paths


@dataclass(frozen=True)
class Segment:
    """A piece of a path: ``curvature`` (1/m; 0 straight, > 0 left) over ``length`` (m)."""

    curvature: float
    length: float


@dataclass(frozen=True)
class Path:
    """A planar path of constant-curvature pieces from ``start`` (x, y, heading)."""

    start: tuple[float, float, float]
    segments: tuple[Segment, ...]

    @property
    def length(self) -> float:
        return sum(s.length for s in self.segments)

    def at(self, s: float) -> tuple[float, float, float, float]:
        """(x, y, heading, curvature) at arc length ``s`` (clamped to the path)."""
        x, y, th = self.start
        kappa = 0.0
        remaining = min(max(s, 0.0), self.length)
        for seg in self.segments:
            d = min(remaining, seg.length)
            kappa = seg.curvature
            x, y, th = _advance(x, y, th, kappa, d)
            remaining -= d
            if remaining <= 0.0:
                break
        return x, y, th, kappa


def _advance(x: float, y: float, th: float, kappa: float, d: float) -> tuple[float, float, float]:
    if abs(kappa) < 1e-12:
        return x + d * math.cos(th), y + d * math.sin(th), th
    th2 = th + kappa * d
    return x + (math.sin(th2) - math.sin(th)) / kappa, y - (math.cos(th2) - math.cos(th)) / kappa, th2


def _mod(a: float) -> float:
    return a - 2 * math.pi * math.floor(a / (2 * math.pi))


def dubins(start: tuple[float, float, float], goal: tuple[float, float, float], radius: float) -> Path:
    """The shortest path of curvature at most ``1 / radius`` from ``start`` to ``goal`` (x, y, heading), driving
    forwards (Dubins 1957: one of LSL, RSR, LSR, RSL, RLR, LRL)."""
    if radius <= 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    d = math.hypot(dx, dy) / radius
    phi = math.atan2(dy, dx)
    a, b = _mod(start[2] - phi), _mod(goal[2] - phi)
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    cab = math.cos(a - b)
    best: tuple[float, tuple[tuple[str, float], ...]] | None = None

    def consider(word: str, t: float, p: float, q: float) -> None:
        nonlocal best
        total = t + p + q
        if best is None or total < best[0] - 1e-12:
            best = (total, tuple(zip(word, (t, p, q))))

    tmp = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
    if tmp >= 0:  # LSL
        p = math.sqrt(tmp)
        t = _mod(-a + math.atan2(cb - ca, d + sa - sb))
        consider("LSL", t, p, _mod(b - math.atan2(cb - ca, d + sa - sb)))
    tmp = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
    if tmp >= 0:  # RSR
        p = math.sqrt(tmp)
        t = _mod(a - math.atan2(ca - cb, d - sa + sb))
        consider("RSR", t, p, _mod(-b + math.atan2(ca - cb, d - sa + sb)))
    tmp = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
    if tmp >= 0:  # LSR
        p = math.sqrt(tmp)
        t = _mod(-a + math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p))
        consider("LSR", t, p, _mod(-b + math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)))
    tmp = -2 + d * d + 2 * cab - 2 * d * (sa + sb)
    if tmp >= 0:  # RSL
        p = math.sqrt(tmp)
        t = _mod(a - math.atan2(ca + cb, d - sa - sb) + math.atan2(2.0, p))
        consider("RSL", t, p, _mod(b - math.atan2(ca + cb, d - sa - sb) + math.atan2(2.0, p)))
    tmp = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
    if abs(tmp) <= 1:  # RLR
        p = _mod(2 * math.pi - math.acos(tmp))
        t = _mod(a - math.atan2(ca - cb, d - sa + sb) + p / 2)
        consider("RLR", t, p, _mod(a - b - t + p))
    tmp = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8
    if abs(tmp) <= 1:  # LRL
        p = _mod(2 * math.pi - math.acos(tmp))
        t = _mod(-a - math.atan2(ca - cb, d + sa - sb) + p / 2)
        consider("LRL", t, p, _mod(_mod(b) - a - t + p))
    assert best is not None  # LSL or RSR always exists for two poses
    kappa = {"L": 1.0 / radius, "R": -1.0 / radius, "S": 0.0}
    segments = tuple(Segment(kappa[c], v * radius) for c, v in best[1] if v * radius > 1e-9)
    return Path(tuple(start), segments)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------ the skill


class DriveTo(Skill):
    """Drive the vehicle to a named place (goal or parameter ``location``, a place of its robot model): the
    shortest path its steering allows to the place's pre-approach pose, then ``approach`` m straight in; the speed
    along it a Ruckig profile within the vehicle's limits. SUCCESS once the measured pose is within
    ``position_tolerance`` / ``angle_tolerance`` of the place and the vehicle is at rest; FAILURE when the measured
    pose lags its set-point by more than ``tracking_tolerance``."""

    name = "drive_to"
    description = "drive a steered vehicle to a named place along a path its steering can follow (goal: location)"
    parameters = {"location": None, "position_tolerance": 0.02, "angle_tolerance": 0.02, "tracking_tolerance": 0.05,
                  "settle_time": 2.0, "rest_speed": 0.005}
    goal = {"location": GoalKey((str,))}
    moves = frozenset({"chassis"})

    def setup(self, robot: Any) -> None:
        super().setup(robot)
        self.vehicle = Vehicle.of(self.model.extra.get("vehicle"), str(self.model.yaml_path))
        if len(self.model.base_joints) != 3:
            raise SkillError(f"skill {self.name!r}: robot {self.model.name!r} has no planar base (base_joints)")
        self._steer = [i for i, j in enumerate(self.model.joint_names) if j not in self.model.base_joints]

    # the chassis pose <-> the reference point's pose (the rear axle)
    def _reference(self, pose: np.ndarray) -> tuple[float, float, float]:
        x, y, yaw = (float(v) for v in pose)
        r = self.vehicle.reference
        return x + r * math.cos(yaw), y + r * math.sin(yaw), yaw

    def _chassis(self, x: float, y: float, th: float) -> np.ndarray:
        r = self.vehicle.reference
        return np.array([x - r * math.cos(th), y - r * math.sin(th), th])

    def _on_start(self, goal: dict[str, Any]) -> None:
        name = goal.get("location", self.params["location"])
        if name is None or str(name) not in self.model.locations:
            raise SkillError(f"skill {self.name!r}: bad or missing goal 'location' {name!r}; known: "
                             f"{', '.join(sorted(self.model.locations)) or '(none)'}")
        self._label = f"place {name!r}"
        base = self.model.base_indices
        q = self._q()
        current = q[base]
        target = np.asarray(self.model.location(str(name)), float)
        # the yaw joint is continuous in effect: aim for the target's heading nearest the current one
        target[2] = current[2] + math.remainder(target[2] - current[2], 2 * math.pi)
        self._target = target
        v = self.vehicle
        gx, gy, gth = self._reference(target)
        pre = (gx - v.approach * math.cos(gth), gy - v.approach * math.sin(gth), gth)
        start = self._reference(current)
        first = dubins(start, pre, v.min_radius)
        self.path = Path(start, first.segments + (Segment(0.0, v.approach),))
        self._yaw0 = current[2] - start[2]  # the path's headings are continuous from the current yaw
        self._otg = Ruckig(1, self.robot.control_period)  # type: ignore[union-attr]
        self._inp = InputParameter(1)
        self._out = OutputParameter(1)
        self._inp.current_position = [0.0]
        self._inp.target_position = [self.path.length]
        self._inp.max_velocity = [v.max_speed]
        self._inp.max_acceleration = [v.max_acceleration]
        self._inp.max_jerk = [v.max_jerk]
        self._s, self._ds = 0.0, 0.0
        self._finished_at: float | None = None
        self._done = self.path.length < 1e-6
        self._setpoint = current.copy()
        self.feedback_message = f"driving to {self._label} ({self.path.length:.2f} m)"

    def _profile_step(self) -> bool:
        """Advance the speed profile one cycle; True once it has finished."""
        if self._done:
            self._ds = 0.0
            return True
        result = self._otg.update(self._inp, self._out)
        if result not in (Result.Working, Result.Finished):
            raise SkillError(f"skill {self.name!r}: Ruckig failed ({result}) on the speed profile")
        self._s, self._ds = float(self._out.new_position[0]), float(self._out.new_velocity[0])
        self._out.pass_to_input(self._inp)
        if result == Result.Finished:
            self._done = True
        return self._done

    def _send(self) -> None:
        x, y, th, kappa = self.path.at(self._s)
        pose = self._chassis(x, y, th)
        pose[2] += self._yaw0
        r = self.vehicle.reference
        yaw_rate = kappa * self._ds
        vx = self._ds * math.cos(th) + r * math.sin(th) * yaw_rate
        vy = self._ds * math.sin(th) - r * math.cos(th) * yaw_rate
        n = len(self.model.joint_names)
        q = np.zeros(n)
        qd = np.zeros(n)
        q[self.model.base_indices] = pose
        qd[self.model.base_indices] = (vx, vy, yaw_rate)
        left, right = self.vehicle.steering(kappa if self._ds > 1e-6 or self._s > 0 else 0.0)
        for i, angle in zip(self._steer, (left, right)):
            q[i] = angle
        self._setpoint = pose
        self._command(q, qd)

    def _lag(self) -> float:
        measured = self._q()[self.model.base_indices]
        return float(np.hypot(*(measured[:2] - self._setpoint[:2])))

    def _on_step(self) -> SkillStatus:
        assert self.robot is not None
        if self._lag() > self.params["tracking_tolerance"]:
            self.feedback_message = (f"the vehicle does not track its path: {self._lag():.3f} m off (tolerance "
                                     f"{self.params['tracking_tolerance']} m) driving to {self._label}")
            return self._abort(self.feedback_message)
        if not self._profile_step():
            self._send()
            self.feedback_message = f"driving to {self._label}: {self._s:.2f} of {self.path.length:.2f} m"
            return SkillStatus.RUNNING
        self._s = self.path.length
        self._send()
        now = self.robot.time()
        self._finished_at = now if self._finished_at is None else self._finished_at
        measured = self._q()[self.model.base_indices]
        error = measured - self._target
        speed = float(np.max(np.abs(self._qd()[self.model.base_indices])))
        if (float(np.hypot(error[0], error[1])) <= self.params["position_tolerance"]
                and abs(math.remainder(error[2], 2 * math.pi)) <= self.params["angle_tolerance"]
                and speed <= self.params["rest_speed"]):
            self.feedback_message = f"reached {self._label}"
            return SkillStatus.SUCCESS
        if now - self._finished_at > self.params["settle_time"]:
            self.feedback_message = (f"did not reach {self._label}: {np.hypot(error[0], error[1]):.3f} m, "
                                     f"{math.degrees(error[2]):.1f} deg off")
            return SkillStatus.FAILURE
        self.feedback_message = f"settling at {self._label}"
        return SkillStatus.RUNNING

    def _on_stop(self) -> None:
        v = self.vehicle
        self._inp.control_interface = ControlInterface.Velocity
        self._inp.target_velocity = [0.0]
        self._inp.target_acceleration = [0.0]
        self._inp.max_acceleration = [v.stop_acceleration]
        self._inp.max_jerk = [v.stop_jerk]
        self._otg.reset()
        self._done = False

    def _on_brake(self) -> bool:
        finished = self._profile_step()
        self._s = min(self._s, self.path.length)
        self._send()
        return finished and float(np.max(np.abs(self._qd()[self.model.base_indices]))) <= self.params["rest_speed"]
