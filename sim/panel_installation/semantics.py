"""Ground-truth semantics from the simulation: the semantic graph and the monitored variables of each frame.

* ``contact`` (spatial) between two entities when any of their bodies are within the task's contact tolerance
  (``getClosestPoints``, which also sees static–static pairs that ``getContactPoints`` misses
  (docs/sim-stack-notes.md, pitfall 11), and ignores collision filters, so objects a worker carries still touch).
  Static–static pairs are computed once; other pairs are queried only when their bounding boxes (grown by the
  tolerance) overlap. A fired nail is a body like any other: it is driven through the panel into the wall (its shank
  overlaps both), so it is in ``contact`` with its panel and with the wall (and with anything else that touches it).
  Nails not yet fired are parked out of the world and take part in nothing.
* ``holding`` worker → object for every hand constraint of the worker.
* ``attached`` robot → panel while the suction cup holds it.
* ``fixed`` nail → panel and nail → wall for every fired nail.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from typing import Protocol

import numpy as np

from executive.world import Relation
from sim.panel_installation.scene import Scene
from sim.physics import pybullet as p
from sim.referee import StopBound, StopEstimate
from skills.kinematics import Load

VARIABLES: dict[str, str] = {
    "worker_robot_distance": "m",
    "robot_speed": "m/s",
    "worker_speed": "m/s",
    "approach_speed": "m/s",
    "stopping_time": "s",
    "stopping_distance": "m",
    "robot_speed_ahead": "m/s",
    "stopping_time_ahead": "s",
    "stopping_distance_ahead": "m",
    "protective_distance": "m",
    "nails_on_held_panel": "count",
    "panel_pose_error": "m",
    "slot": "index",
}
"""Monitored variables and their units (declared in every recording header). The robot is the robot and its load
(what the cup holds that nothing else fixes): ``worker_robot_distance`` is the person's distance to either,
``robot_speed`` a bound on the speed of their fastest point; ``stopping_time`` and ``stopping_distance`` the
referee's worst-case bound of a stop begun now (``sim.referee.StopBound``), their ``*_ahead`` forms those of a stop
begun the task's ``referee.lookahead`` s later, the moving joints speeding up within the speed override until then,
and ``robot_speed_ahead`` the fastest point's speed by then; ``protective_distance`` is the referee's S_p now."""

_FAR = 3.0

NEAR = 0.25
"""m: `Semantics.worker_robot_distance` looks this far beyond its last answer first (people and robots move less
than that between two measurements)."""


class Holder(Protocol):
    """What semantics needs from the worker: which bodies it is made of and what its hands hold."""

    bodies: tuple[int, ...]

    def held(self) -> Iterable[int]:
        """Bodies currently held in a hand."""
        ...

    @property
    def speed(self) -> float:
        """Current speed (m/s) of the worker's fastest part."""
        ...


class Robot(Protocol):
    """What semantics needs from the robot: its body, what its cup holds, its tool link, its measured joints and its
    speed override."""

    body_id: int
    held_body: int | None
    tool_link: int
    speed_override: float

    def joint_positions(self) -> np.ndarray:
        ...

    def joint_velocities(self) -> np.ndarray:
        ...


def _spatial(a: str, b: str) -> Relation:
    return ("contact", a, b) if a <= b else ("contact", b, a)


class Semantics:
    """Turns the state of one world into relations and variables.

    Args:
        scene: The scene (its ``entity_of`` table must already hold the robot's and the worker's bodies).
        robot: The robot (``body_id``, ``held_body``, ``tool_link``, measured joint state, ``speed_override``).
        worker: The worker (``bodies``, ``held()``, ``speed``).
        bound: The referee's stop bound for this robot (``sim.referee.StopBound``).
    """

    def __init__(self, scene: Scene, robot: Robot, worker: Holder, bound: StopBound) -> None:
        self.scene = scene
        self.robot = robot
        self.worker = worker
        self.bound = bound
        self._c = scene.physics.client
        self.tolerance = scene.task.contact_tolerance
        self._nail_bodies = {body: f"nail_{i}" for i, body in enumerate(scene.nail_ids)}
        by_entity: dict[str, list[int]] = {}
        for body, entity in sorted(scene.entity_of.items()):
            if body not in self._nail_bodies:
                by_entity.setdefault(entity, []).append(body)
        self._bodies = by_entity
        self._statics = {scene.floor_id, scene.wall_id, scene.table_id}
        self._static_contacts: set[Relation] = set()
        for ea, eb in itertools.combinations(sorted(by_entity), 2):
            pairs = [(x, y) for x, y in itertools.product(by_entity[ea], by_entity[eb])]
            if all(x in self._statics and y in self._statics for x, y in pairs):
                if any(self._touch(x, y) for x, y in pairs):
                    self._static_contacts.add(_spatial(ea, eb))
        self._link_count = p.getNumJoints(robot.body_id, physicsClientId=self._c)
        self._links = {body: (list(range(-1, p.getNumJoints(body, physicsClientId=self._c)))
                              if p.getNumJoints(body, physicsClientId=self._c) else [-1])
                       for body in scene.entity_of}
        self._joints_of = {body: list(range(len(links) - 1)) for body, links in self._links.items()}
        self._static_boxes = [(body, entity, self._aabb(body, self.tolerance / 2)) for body, entity in
                              sorted(scene.entity_of.items()) if body in self._statics]
        self._moving = [(body, entity) for body, entity in sorted(scene.entity_of.items())
                        if body not in self._statics and body not in self._nail_bodies]
        self._distance_cache: tuple[int, float] = (-1, 0.0)
        self._speed_cache: tuple[int, float] = (-1, 0.0)
        self._reach = {body: self._link_reach(body, -1) for body in scene.entity_of
                       if body not in self._nail_bodies and p.getNumJoints(body, physicsClientId=self._c) == 0}
        self._robot_links = list(range(self._link_count))
        self._robot_reach = [self._link_reach(robot.body_id, link) for link in self._robot_links]
        self._stop_cache: dict[tuple[int, float, float], dict[str, float]] = {}
        self._joint_cache: tuple[int, tuple[np.ndarray, np.ndarray]] = (-1, (np.zeros(0), np.zeros(0)))
        self._load_cache: tuple[int, Load | None] = (-1, None)
        self._now_cache: tuple[int, StopEstimate] = (-1, StopEstimate(0.0, 0.0))
        self._reset_fixed()

    def invalidate(self) -> None:
        """Forget the per-step caches (after a restore, when step numbers repeat)."""
        self._distance_cache = (-1, 0.0)
        self._speed_cache = (-1, 0.0)
        self._stop_cache: dict[tuple[int, float, float], dict[str, float]] = {}
        self._joint_cache: tuple[int, tuple[np.ndarray, np.ndarray]] = (-1, (np.zeros(0), np.zeros(0)))
        self._load_cache: tuple[int, Load | None] = (-1, None)
        self._now_cache: tuple[int, StopEstimate] = (-1, StopEstimate(0.0, 0.0))
        self._reset_fixed()

    def _touch(self, a: int, b: int) -> bool:
        return bool(p.getClosestPoints(a, b, self.tolerance, physicsClientId=self._c))

    def _aabb(self, body: int, grow: float) -> tuple[float, float, float, float, float, float]:
        """The body's bounding box (all links), grown by ``grow`` on every side."""
        c = self._c
        lo = [math.inf] * 3
        hi = [-math.inf] * 3
        for link in self._links[body]:
            a, b = p.getAABB(body, link, physicsClientId=c)
            for k in range(3):
                lo[k] = min(lo[k], a[k])
                hi[k] = max(hi[k], b[k])
        return (lo[0] - grow, lo[1] - grow, lo[2] - grow, hi[0] + grow, hi[1] + grow, hi[2] + grow)

    def contacts(self) -> set[Relation]:
        """Spatial relations now: closest-point queries between the bodies of different entities whose grown
        bounding boxes overlap. Bodies that never move (wall, table, floor, fired nails: massless and left where
        they were driven) keep their boxes, and their contacts among themselves are computed once. A body where it
        was at the last call (the same base pose and joint positions) keeps its box, and a pair of such bodies its
        answer: both are functions of where the bodies are."""
        self._update_fixed()
        out = set(self._static_contacts) | self._fixed_contacts
        half = self.tolerance / 2
        boxes = self._boxes
        moving: list[tuple[int, str, tuple[float, ...], object]] = []
        for body, entity in self._moving:
            where = self._where(body)
            known = boxes.get(body)
            if known is None or known[0] != where:
                known = boxes[body] = (where, self._aabb(body, half))
            moving.append((body, entity, known[1], where))
        fixed = [(body, entity, box, None) for body, entity, box in self._fixed_boxes]
        for i, (body_a, ea, a, where_a) in enumerate(moving):
            for body_b, eb, b, where_b in itertools.chain(moving[i + 1:], fixed):
                if ea == eb or (a[0] > b[3] or b[0] > a[3] or a[1] > b[4] or b[1] > a[4] or a[2] > b[5]
                                or b[2] > a[5]):
                    continue
                rel = _spatial(ea, eb)
                if rel not in out and self._touch_at(body_a, where_a, body_b, where_b):
                    out.add(rel)
        return out

    def _where(self, body: int) -> object:
        """Where a body is: its base pose, and its joint positions if it has joints (exactly, as PyBullet says)."""
        c = self._c
        base = p.getBasePositionAndOrientation(body, physicsClientId=c)
        joints = self._joints_of[body]
        if not joints:
            return base
        return base, tuple(state[0] for state in p.getJointStates(body, joints, physicsClientId=c))

    def _touch_at(self, a: int, where_a: object, b: int, where_b: object) -> bool:
        """`_touch` of two bodies, asked again only when one of them is somewhere else than when last asked."""
        known = self._touches.get((a, b))
        if known is not None and known[0] == where_a and known[1] == where_b:
            return known[2]
        touching = self._touch(a, b)
        self._touches[(a, b)] = (where_a, where_b, touching)
        return touching

    def _update_fixed(self) -> None:
        """Take newly fired nails into the fixed set (their box, and their contacts with other fixed bodies)."""
        fired = self.scene.nails.fired
        if len(fired) < self._fixed_nails:  # the scene was cleared
            self._reset_fixed()
        if len(fired) == self._fixed_nails:
            return
        half = self.tolerance / 2
        for body, nail in self._nail_bodies.items():
            if nail in fired and nail not in self._fixed_seen:
                box = self._aabb(body, half)
                for other, entity, b in self._fixed_boxes:
                    overlap = not (box[0] > b[3] or b[0] > box[3] or box[1] > b[4] or b[1] > box[4]
                                   or box[2] > b[5] or b[2] > box[5])
                    if entity != nail and overlap and self._touch(body, other):
                        self._fixed_contacts.add(_spatial(nail, entity))
                self._fixed_boxes.append((body, nail, box))
                self._fixed_seen.add(nail)
        self._fixed_nails = len(fired)

    def _reset_fixed(self) -> None:
        self._boxes: dict[int, tuple[object, tuple[float, ...]]] = {}
        self._touches: dict[tuple[int, int], tuple[object, object, bool]] = {}
        self._fixed_boxes: list[tuple[int, str, tuple[float, ...]]] = list(self._static_boxes)
        self._fixed_contacts: set[Relation] = set()
        self._fixed_seen: set[str] = set()
        self._fixed_nails = 0

    def kinematic(self) -> set[Relation]:
        """Kinematic relations now (from the constraints that exist)."""
        entity_of = self.scene.entity_of
        out: set[Relation] = set()
        for body in self.worker.held():
            out.add(("holding", "worker", entity_of[body]))
        if self.robot.held_body is not None and self.robot.held_body in entity_of:
            out.add(("attached", "robot", entity_of[self.robot.held_body]))
        for nail, panel in self.scene.nails.fired.items():
            out.add(("fixed", nail, f"panel_{panel}"))
            out.add(("fixed", nail, "wall"))
        return out

    def relations(self) -> frozenset[Relation]:
        """The whole ground-truth relation set now."""
        return frozenset(self.contacts() | self.kinematic())

    # -- the referee's measures: the robot and its load --------------------------------------------------------------
    def _link_reach(self, body: int, link: int) -> float:
        """How far any point of a link (or base, ``link`` -1) can be from its centre of mass (m): the distance of
        the COM from the centre of its bounding box plus the box's half diagonal, an invariant bound measured once."""
        c = self._c
        lo, hi = p.getAABB(body, link, physicsClientId=c)
        com = (p.getBasePositionAndOrientation(body, physicsClientId=c)[0] if link < 0
               else p.getLinkState(body, link, physicsClientId=c)[0])
        centre = [(a + b) / 2 for a, b in zip(lo, hi)]
        return math.dist(com, centre) + math.dist(lo, hi) / 2

    def load_body(self) -> int | None:
        """The robot's load: the body its cup holds, unless a nail fixes it (a nailed panel is the wall's)."""
        held = self.robot.held_body
        if held is None or held not in self.scene.entity_of:
            return None
        if held in self.scene.panel_ids and self.scene.nails_in(self.scene.panel_ids.index(held)):
            return None
        return held

    def load(self) -> Load | None:
        """The load as the stop bound sees it: a sphere about its centre of mass, fixed to the tool frame."""
        body = self.load_body()
        if body is None:
            return None
        c = self._c
        tool = p.getLinkState(self.robot.body_id, self.robot.tool_link, computeForwardKinematics=True,
                              physicsClientId=c)
        com = p.getBasePositionAndOrientation(body, physicsClientId=c)[0]
        inv_pos, inv_orn = p.invertTransform(tool[4], tool[5])
        centre = p.multiplyTransforms(inv_pos, inv_orn, com, [0, 0, 0, 1])[0]
        return Load("tool0", (float(centre[0]), float(centre[1]), float(centre[2])), self._reach.get(body, 0.0))

    def stop(self, lookahead: float, cap: float | None = None) -> dict[str, float]:
        """The referee's stop bounds (robot and load): ``stopping_time`` and ``stopping_distance`` of a stop begun
        now (:meth:`stop_now`); ``stopping_time_ahead``, ``stopping_distance_ahead`` of one begun ``lookahead`` s
        later, the moving joints speeding up until then within ``cap`` (default: the robot's speed override) times
        their velocity limits, and ``robot_speed_ahead``, the fastest point's speed by then (a robot at rest taken as
        starting every joint). Once per physics step, look-ahead and cap."""
        cap = self.robot.speed_override if cap is None else cap
        key = (self.scene.physics.steps, lookahead, cap)
        found = self._stop_cache.get(key)
        if found is not None:
            return found
        now = self.stop_now()
        q, qd = self._joints()
        load = self._load_now()
        ahead, later = self.bound.ahead(q, qd, lookahead, cap, load)
        values = {"stopping_time": now.time, "stopping_distance": now.distance,
                  "stopping_time_ahead": max(ahead.time, now.time),
                  "stopping_distance_ahead": max(ahead.distance, now.distance),
                  "robot_speed_ahead": max(self.robot_speed(), self.bound.speed(q, later, load))}
        self._stop_cache[key] = values
        return values

    def _joints(self) -> tuple[np.ndarray, np.ndarray]:
        """The measured joint positions and velocities, once per physics step."""
        step = self.scene.physics.steps
        if self._joint_cache[0] != step:
            self._joint_cache = (step, (self.robot.joint_positions(), self.robot.joint_velocities()))
            self._stop_cache.clear()
        return self._joint_cache[1]

    def _load_now(self) -> Load | None:
        step = self.scene.physics.steps
        if self._load_cache[0] != step:
            self._load_cache = (step, self.load())
        return self._load_cache[1]

    def stop_now(self) -> StopEstimate:
        """The referee's bound of a stop begun now (once per physics step)."""
        q, qd = self._joints()
        step = self.scene.physics.steps
        if self._now_cache[0] != step:
            self._now_cache = (step, self.bound.now(q, qd, self._load_now()))
        return self._now_cache[1]

    # -- monitored variables ------------------------------------------------------------------------------------------
    def worker_robot_distance(self) -> float:
        """Smallest distance (m) between any part of the worker and the robot or its load (capped at 3 m).

        Asked first within :data:`NEAR` of the last answer (fewer pairs of links to measure); only when nothing is
        that close, within the cap. The closest pair is among those either way, measured the same."""
        step = self.scene.physics.steps
        last_step, last = self._distance_cache
        if last_step == step:
            return last
        load = self.load_body()
        others = (self.robot.body_id,) if load is None else (self.robot.body_id, load)
        best = None
        if last_step >= 0 and last + NEAR < _FAR:
            near = last + NEAR
            best = self._closest(others, near)
            if best is not None and not best < near:
                best = None  # a pair beyond the distance asked for: a closer one may not have been measured
        if best is None:
            best = self._closest(others, _FAR)
        value = max(0.0, float(_FAR if best is None else min(_FAR, best)))
        self._distance_cache = (step, value)
        return value

    def _closest(self, others: tuple[int, ...], within: float) -> float | None:
        """The smallest distance (m) between a part of the worker and one of ``others`` if one is ``within``."""
        best = None
        for body in self.worker.bodies:
            for other in others:
                for pt in p.getClosestPoints(body, other, within, physicsClientId=self._c):
                    if best is None or pt[8] < best:
                        best = pt[8]
        return best

    def robot_speed(self) -> float:
        """An upper bound (m/s) on the speed of the fastest point of the robot and its load: per link (and the
        load), its centre of mass's speed plus its angular speed times how far its points are from that centre."""
        step = self.scene.physics.steps
        if self._speed_cache[0] == step:
            return self._speed_cache[1]
        c = self._c
        states = p.getLinkStates(self.robot.body_id, self._robot_links, computeLinkVelocity=1, physicsClientId=c)
        value = max((_norm(s[6]) + _norm(s[7]) * r for s, r in zip(states, self._robot_reach)), default=0.0)
        load = self.load_body()
        if load is not None:
            linear, angular = p.getBaseVelocity(load, physicsClientId=c)
            value = max(value, _norm(linear) + _norm(angular) * self._reach.get(load, 0.0))
        self._speed_cache = (step, float(value))
        return float(value)

    def variables(self, slot: int, panel: int | None, approach_speed: float = 0.0) -> dict[str, float | int]:
        """The monitored variables now. ``slot`` is the next free slot, ``panel`` the panel held by the robot or
        the last one placed (None before any), ``approach_speed`` how fast the worker closes in on the robot
        (the human speed of the SSM formula); the stop bounds and S_p are the referee's (:data:`VARIABLES`)."""
        scene = self.scene
        terms = scene.task.referee
        robot_speed = self.robot_speed()
        stop = self.stop(terms.lookahead)
        worker_speed = self.worker.speed
        held = self.robot.held_body
        held_panel = scene.panel_ids.index(held) if held in scene.panel_ids else None
        error = 0.0
        if panel is not None and panel < len(scene.task.slots):
            error = scene.panel_error(panel, panel)[0]
        return {
            "worker_robot_distance": round(self.worker_robot_distance(), 4),
            "robot_speed": round(robot_speed, 4),
            "worker_speed": round(worker_speed, 4),
            "approach_speed": round(approach_speed, 4),
            "stopping_time": round(stop["stopping_time"], 4),
            "stopping_distance": round(stop["stopping_distance"], 4),
            "robot_speed_ahead": round(stop["robot_speed_ahead"], 4),
            "stopping_time_ahead": round(stop["stopping_time_ahead"], 4),
            "stopping_distance_ahead": round(stop["stopping_distance_ahead"], 4),
            "protective_distance": round(terms.protective_distance(
                worker_speed, approach_speed, robot_speed, stop["stopping_time"], stop["stopping_distance"]), 4),
            "nails_on_held_panel": scene.nails_in(held_panel) if held_panel is not None else 0,
            "panel_pose_error": round(error, 4),
            "slot": slot,
        }


def _norm(v: tuple[float, float, float]) -> float:
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
