"""The referee: the world's own judge of speed and separation monitoring (ISO/TS 15066:2016 clause 5.5.4).

It does not ask the robot. Its terms come from the task file's ``referee:`` section (:class:`RefereeTerms`), never
smaller than the shipped guard's; its stopping time and distance come from its own worst-case bound of a stop within
the robot's stop limits (:class:`StopBound`), from the measured joint state; the separation and the robot's speed are
measured on the robot *and what it holds* (the load is the robot: ``sim.panel_installation.semantics``). At the monitor
rate it records (:class:`Referee`):

* **violations**: checks where the robot moved under its own command (faster than ``moving_speed``) while the
  measured separation was below the referee's protective separation distance S_p; how many, the seconds they cover,
  the worst margin (separation - S_p) while moving;
* **contacts** of the robot or its load with a person, moving or at rest (a contact with a robot at rest is not a
  collision under SSM, but it is counted);
* **protective stops**: for each (a guard turning false, the safety layer holding a skill), the referee's margin at
  that moment (how far inside its own S_p the robot already was: negative), and whether the robot came to rest before
  the person came within the intrusion distance C of it.

A violation ends the episode in ``safety_stop``. The same bound gives the monitored variables ``stopping_time`` and
``stopping_distance`` that guards read, and their ``*_ahead`` forms (a stop that begins ``lookahead`` s later, the
moving joints speeding up within the robot's speed override until then) with which a guard sees in time;
:func:`laxity` names where a guard file is laxer than the referee. docs/safety.md says what each figure means.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from executive.recent import Recent
from robot_models.model import RobotModel
from skills.kinematics import Kinematics, Load
from skills.trajectory import StopPlanner

MOVING_JOINT = 1e-3
"""rad/s or m/s: a joint faster than this is moving (its speed may grow within the look-ahead)."""

REMEMBERED = 32
"""How many of its latest answers a `StopBound` keeps (`executive.recent.Recent`): a robot at rest often reports the
same joint state step after step, and a bound is a function of its arguments alone."""

@dataclass(frozen=True)
class RefereeTerms:
    """The referee's SSM terms (the task file's ``referee:`` section; units m, s, m/s).

    S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r, with v_h = max(the person's measured speed, their
    measured approach speed, ``human_speed``)."""

    reaction_time: float
    """T_r: sensing, decision and controller latency until a stop begins."""
    intrusion: float
    """C: how far a body part may reach past the measured body (ISO 13855 intrusion distance)."""
    position_uncertainty: float
    """Z_d + Z_r: position uncertainty of the person (sensing) and of the robot (measurement)."""
    human_speed: float
    """The least v_h assumed (ISO 13855: 1.6 m/s walking speed), whatever the measured speed."""
    moving_speed: float
    """The robot counts as moving above this Cartesian speed of its fastest point."""
    lookahead: float
    """Not a term of S_p: how far ahead (s) the variables ``*_ahead`` look, with which a guard sees in time."""

    def human(self, worker_speed: float, approach_speed: float) -> float:
        """v_h: the largest of the person's speed, their approach speed and the floor ``human_speed``."""
        return max(worker_speed, approach_speed, self.human_speed)

    def protective_distance(self, worker_speed: float, approach_speed: float, robot_speed: float,
                            stopping_time: float, stopping_distance: float) -> float:
        """S_p (m) for these measured speeds and this stop (T_s, S_s)."""
        v_h = self.human(worker_speed, approach_speed)
        return (v_h * (self.reaction_time + stopping_time) + robot_speed * self.reaction_time + stopping_distance
                + self.intrusion + self.position_uncertainty)


@dataclass(frozen=True)
class StopEstimate:
    """The referee's bound of one protective stop."""

    time: float
    """T_s (s): until every joint is at rest."""
    distance: float
    """S_s (m): how far any point of the robot or its load can travel meanwhile."""


class StopBound:
    """Worst-case T_s and S_s of a protective stop within the robot's stop limits, from the measured joint state.

    Each joint is taken as speeding up at its motion limit when the stop begins (the trajectories never accelerate
    harder; the stop must first take that out), and brakes time-optimally within its stop limits
    (``skills.trajectory.StopPlanner``). The joint path is mapped to Cartesian travel by forward kinematics of every
    collision geometry and of the load (``skills.kinematics.Kinematics.stopping_distance``, an upper bound).

    Args:
        model: The robot description (motion and stop limits, URDF).
        kinematics: Its kinematics (default: built from the model's URDF).
    """

    def __init__(self, model: RobotModel, kinematics: Kinematics | None = None) -> None:
        self.model = model
        self.kinematics = kinematics or Kinematics(model.urdf_path, model.joint_names)
        self._planner = StopPlanner(model.stop_acceleration, model.stop_jerk, samples=4)
        self._acceleration = np.asarray(model.acceleration, float)
        self._velocity = np.asarray(model.velocity, float)
        self._answers: Recent[tuple[Any, ...], Any] = Recent(REMEMBERED)
        """The latest answers, each under (method, its arguments)."""

    def now(self, q: np.ndarray, qd: np.ndarray, load: Load | None = None) -> StopEstimate:
        """A stop begun now at joint positions ``q`` and velocities ``qd``."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        return self._answers.get(("now", q.tobytes(), qd.tobytes(), load), lambda: self._now(q, qd, load))

    def _now(self, q: np.ndarray, qd: np.ndarray, load: Load | None) -> StopEstimate:
        moving = np.abs(qd) > MOVING_JOINT  # a joint at rest (measurement noise) is not speeding up
        stop = self._planner.plan(qd, np.where(moving, np.sign(qd) * self._acceleration, 0.0))
        if not stop.duration:
            return StopEstimate(0.0, 0.0)
        return StopEstimate(stop.duration, self.kinematics.stopping_distance(q, stop.path, load))

    def ahead(self, q: np.ndarray, qd: np.ndarray, horizon: float, cap: float = 1.0,
              load: Load | None = None) -> tuple[StopEstimate, np.ndarray]:
        """A stop begun ``horizon`` s from now, every moving joint speeding up until then at ``cap`` times its motion
        acceleration, up to ``cap`` times its velocity limit (the speed override scales both; a joint already faster
        keeps its speed: the override slows it within the motion limits); with the joints' velocities by then (robot
        order). A robot at rest is taken as starting: every joint may start (a motion starts only where the speed it
        will reach keeps S_p)."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        estimate, later = self._answers.get(("ahead", q.tobytes(), qd.tobytes(), horizon, cap, load),
                                           lambda: self._ahead(q, qd, horizon, cap, load))
        return estimate, later.copy()

    def _ahead(self, q: np.ndarray, qd: np.ndarray, horizon: float, cap: float,
               load: Load | None) -> tuple[StopEstimate, np.ndarray]:
        moving = np.abs(qd) > MOVING_JOINT
        if not moving.any():
            moving = np.ones_like(moving)
            qd = np.where(qd == 0.0, MOVING_JOINT, qd)
        if horizon <= 0:
            return self.now(q, qd, load), qd
        sign = np.sign(qd)
        speed = np.abs(qd)
        limit = np.maximum(speed, self._velocity * cap)
        acceleration = self._acceleration * cap
        later = np.where(moving, np.minimum(speed + acceleration * horizon, limit), speed)
        travel = sign * (speed + later) / 2.0 * horizon  # the speed grows monotonically meanwhile
        stop = self._planner.plan(sign * later, sign * acceleration)
        path = np.empty((len(stop.path) + 2, len(qd)))  # now, when the stop begins, then the stop's own rows
        path[0] = 0.0
        path[1] = travel
        path[2:] = travel + stop.path
        distance = self.kinematics.stopping_distance(q, path, load)
        return StopEstimate(horizon + stop.duration, distance), sign * later

    def speed(self, q: np.ndarray, qd: np.ndarray, load: Load | None = None) -> float:
        """The fastest point's speed (m/s) of the robot and its load at joint velocities ``qd`` (frame Jacobians at
        ``q``: ``Kinematics.fastest_point_speed``)."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        return self._answers.get(("speed", q.tobytes(), qd.tobytes(), load),
                                lambda: self.kinematics.fastest_point_speed(q, qd, load))


@dataclass
class ProtectiveStop:
    """One protective stop as the referee saw it."""

    t: float
    source: str
    margin: float
    """Separation - the referee's S_p when the stop was asked for (m; negative: the robot was already inside S_p)."""
    rest_before_intrusion: bool | None = None
    """The robot came to rest before the person came within C of it (None: neither happened before the end)."""

    def to_json(self) -> dict[str, Any]:
        return {"t": round(self.t, 4), "source": self.source, "margin": round(self.margin, 4),
                "rest_before_intrusion": self.rest_before_intrusion}


@dataclass
class Referee:
    """Records SSM over one episode at the monitor rate (``period`` s between checks)."""

    terms: RefereeTerms
    period: float
    violations: int = 0
    first_violation: float | None = None
    violation_seconds: float = 0.0
    worst_margin: float = float("inf")
    """Smallest (separation - S_p) seen while the robot moved (m)."""
    contacts_moving: int = 0
    contacts_at_rest: int = 0
    peak_contact_force: float = 0.0
    """The largest normal force (N) PyBullet reported between a person and the robot or its load."""
    stops: list[ProtectiveStop] = field(default_factory=list)
    _touching: bool = field(default=False, init=False)
    _last_stop: float = field(default=float("-inf"), init=False)

    def check(self, t: float, *, separation: float, worker_speed: float, approach_speed: float, robot_speed: float,
              stop: StopEstimate, moving: bool) -> bool:
        """One monitor check; ``moving``: the robot moves under its own command. True when it is a violation."""
        margin = self.margin(separation=separation, worker_speed=worker_speed, approach_speed=approach_speed,
                             robot_speed=robot_speed, stop=stop)
        moving = moving and robot_speed > self.terms.moving_speed
        for open_stop in self.stops:
            if open_stop.rest_before_intrusion is None:
                if not moving:
                    open_stop.rest_before_intrusion = True
                elif separation < self.terms.intrusion:
                    open_stop.rest_before_intrusion = False
        if not moving:
            return False
        self.worst_margin = min(self.worst_margin, margin)
        if margin >= 0:
            return False
        self.violations += 1
        self.violation_seconds += self.period
        if self.first_violation is None:
            self.first_violation = t
        return True

    def contact(self, touching: bool, moving: bool, force: float = 0.0) -> None:
        """Whether a person touches the robot or its load at this check (a contact is counted once, when it
        begins), the robot moving under its own command or not."""
        if touching:
            self.peak_contact_force = max(self.peak_contact_force, force)
            if not self._touching:
                if moving:
                    self.contacts_moving += 1
                else:
                    self.contacts_at_rest += 1
        self._touching = touching

    def margin(self, *, separation: float, worker_speed: float, approach_speed: float, robot_speed: float,
               stop: StopEstimate) -> float:
        """Separation - the referee's S_p (m)."""
        return separation - self.terms.protective_distance(worker_speed, approach_speed, robot_speed, stop.time,
                                                           stop.distance)

    def protective_stop(self, t: float, source: str, margin: float, moving: bool) -> None:
        """A stop was asked for now (a guard turned false, the safety layer held a skill) with the referee's
        ``margin`` now, the robot ``moving`` or not (a stop of a robot at rest is none). Reports of one stop from
        several sources within one monitor period count once."""
        if not moving or t - self._last_stop < self.period:
            return
        self._last_stop = t
        self.stops.append(ProtectiveStop(t, source, margin))

    def report(self) -> dict[str, Any]:
        """The figures of the episode (JSON-ready)."""
        inside = [s.margin for s in self.stops if s.margin < 0]
        return {
            "violations": self.violations, "violation_seconds": round(self.violation_seconds, 4),
            "worst_margin": None if self.worst_margin == float("inf") else round(self.worst_margin, 4),
            "first_violation": None if self.first_violation is None else round(self.first_violation, 4),
            "contacts_moving": self.contacts_moving, "contacts_at_rest": self.contacts_at_rest,
            "peak_contact_force": round(self.peak_contact_force, 3),
            "stops": len(self.stops), "stops_inside": len(inside),
            "worst_stop_margin": round(min(inside), 4) if inside else None,
            "stops_rest_before_intrusion": sum(1 for s in self.stops if s.rest_before_intrusion is True),
            "stops_intruded": sum(1 for s in self.stops if s.rest_before_intrusion is False),
        }


_TERMS_OF_PARAMETERS = {"reaction_time": "reaction_time", "intrusion_distance": "intrusion",
                        "uncertainty": "position_uncertainty", "min_human_speed": "human_speed"}
"""A guard file's SSM parameters (the shipped guards' names) and the referee terms they must not fall below."""


def laxity(guards: Any, terms: RefereeTerms, *, samples: int = 4000, seed: int = 0) -> list[str]:
    """Where the motion guards of a checked guard set (``executive.guards.GuardSet``) are laxer than the referee:
    each SSM parameter of the shipped guards' names below its referee term, and a state (drawn from ``samples``
    random ones, the look-ahead variables at least the current ones) that every motion guard allows but the
    referee forbids (the guards read the same measured variables as the referee). Empty: none found. Guards may be
    stricter than the referee, never laxer."""
    from executive.guards import GuardContext

    found: list[str] = []
    for parameter, term in _TERMS_OF_PARAMETERS.items():
        if parameter in guards.parameters:
            value, referee = guards.parameters[parameter][0], getattr(terms, term)
            if value < referee - 1e-12:
                found.append(f"{guards.path}: parameter '{parameter}' = {value:g} is below the referee's {term} "
                             f"= {referee:g} (the task file's referee: section)")
    names = sorted({name for names in guards.motion_guards.values() for name in names})
    if not names:
        return found + [f"{guards.path}: no motion guard: the robot may move whatever the separation"]
    rng = np.random.default_rng(seed)
    for _ in range(samples):
        d, v_w, v_a, v_r, t_s, s_s = (float(x) for x in rng.uniform(0.0, [3.0, 2.5, 2.5, 1.5, 0.8, 0.6]))
        ahead = rng.uniform(0.0, [0.5, 0.4, 0.4])
        variables = {"worker_robot_distance": d, "worker_speed": v_w, "approach_speed": v_a, "robot_speed": v_r,
                     "stopping_time": t_s, "stopping_distance": s_s, "robot_speed_ahead": v_r + float(ahead[0]),
                     "stopping_time_ahead": t_s + float(ahead[1]), "stopping_distance_ahead": s_s + float(ahead[2]),
                     "protective_distance": terms.protective_distance(v_w, v_a, v_r, t_s, s_s),
                     "nails_on_held_panel": 0, "panel_pose_error": 0.0, "slot": 0}
        ctx = GuardContext(variables)
        try:
            allowed = all(guards.evaluate(name, ctx) for name in names)
        except (KeyError, ValueError):
            continue  # a guard reading variables this probe does not draw: it cannot be judged here
        margin = d - variables["protective_distance"]
        if allowed and margin < 0:
            shown = ", ".join(f"{k} {v:.3f}" for k, v in variables.items() if k in (
                "worker_robot_distance", "worker_speed", "approach_speed", "robot_speed", "stopping_time",
                "stopping_distance"))
            found.append(f"{guards.path}: the motion guards ({', '.join(names)}) allow a state the referee forbids "
                         f"({shown}: S_p {variables['protective_distance']:.3f} m)")
            break
    return found
