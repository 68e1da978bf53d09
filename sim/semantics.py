"""Ground-truth semantics from the simulation: the semantic graph and the monitored variables of each frame.

* ``contact`` (spatial) between two entities when any of their bodies are within the task's contact tolerance
  (``getClosestPoints``, which also sees static–static pairs that ``getContactPoints`` misses, pitfall 11, and
  ignores collision filters, so objects a worker carries still touch). Static–static pairs are computed once.
  Nails take part only through their ``fixed`` relations.
* ``holding`` worker → object for every hand constraint of the worker.
* ``attached`` robot → panel while the suction cup holds it.
* ``fixed`` nail → panel and nail → wall for every fired nail.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from typing import Protocol

import numpy as np
import pybullet as p

from executive.world import Relation
from sim.scene import Scene

VARIABLES: dict[str, str] = {
    "worker_robot_distance": "m",
    "robot_speed": "m/s",
    "worker_speed": "m/s",
    "approach_speed": "m/s",
    "protective_distance": "m",
    "nails_on_held_panel": "count",
    "panel_pose_error": "m",
    "slot": "index",
}
"""Monitored variables and their units (declared in every recording header)."""

_FAR = 3.0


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
    body_id: int
    held_body: int | None


def _spatial(a: str, b: str) -> Relation:
    return ("contact", a, b) if a <= b else ("contact", b, a)


class Semantics:
    """Turns the state of one world into relations and variables.

    Args:
        scene: The scene (its ``entity_of`` table must already hold the robot's and the worker's bodies).
        robot: The robot (``body_id``, ``held_body``).
        worker: The worker (``bodies``, ``held()``, ``speed``).
    """

    def __init__(self, scene: Scene, robot: Robot, worker: Holder) -> None:
        self.scene = scene
        self.robot = robot
        self.worker = worker
        self._c = scene.physics.client
        self.tolerance = scene.task.contact_tolerance
        nails = set(scene.nail_ids)
        by_entity: dict[str, list[int]] = {}
        for body, entity in sorted(scene.entity_of.items()):
            if body not in nails:
                by_entity.setdefault(entity, []).append(body)
        self._bodies = by_entity
        self._statics = {scene.floor_id, scene.wall_id, scene.table_id}
        self._pairs: list[tuple[str, str, list[tuple[int, int]]]] = []
        self._static_contacts: set[Relation] = set()
        for ea, eb in itertools.combinations(sorted(by_entity), 2):
            pairs = [(x, y) for x in by_entity[ea] for y in by_entity[eb]]
            if all(x in self._statics and y in self._statics for x, y in pairs):
                if any(self._touch(x, y) for x, y in pairs):
                    self._static_contacts.add(_spatial(ea, eb))
            else:
                self._pairs.append((ea, eb, pairs))
        self._link_count = p.getNumJoints(robot.body_id, physicsClientId=self._c)

    def _touch(self, a: int, b: int) -> bool:
        return bool(p.getClosestPoints(a, b, self.tolerance, physicsClientId=self._c))

    def contacts(self) -> set[Relation]:
        """Spatial relations now."""
        out = set(self._static_contacts)
        for ea, eb, pairs in self._pairs:
            if any(self._touch(x, y) for x, y in pairs):
                out.add(_spatial(ea, eb))
        return out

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

    # -- monitored variables ------------------------------------------------------------------------------------------
    def worker_robot_distance(self) -> float:
        """Smallest distance (m) between any part of the worker and the robot (capped at 3 m)."""
        best = _FAR
        for body in self.worker.bodies:
            for pt in p.getClosestPoints(body, self.robot.body_id, _FAR, physicsClientId=self._c):
                best = min(best, pt[8])
        return max(0.0, float(best))

    def robot_speed(self) -> float:
        """Largest Cartesian speed (m/s) of any robot link."""
        states = p.getLinkStates(self.robot.body_id, list(range(self._link_count)), computeLinkVelocity=1,
                                 physicsClientId=self._c)
        return float(max(np.linalg.norm(s[6]) for s in states)) if states else 0.0

    def variables(self, slot: int, panel: int | None, approach_speed: float = 0.0) -> dict[str, float | int]:
        """The monitored variables now. ``slot`` is the next free slot, ``panel`` the panel held by the robot or
        the last one placed (None before any), ``approach_speed`` how fast the worker closes in on the robot
        (the human speed of the SSM formula)."""
        scene = self.scene
        robot_speed = self.robot_speed()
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
            "protective_distance": round(scene.task.safety.protective_distance(approach_speed, robot_speed), 4),
            "nails_on_held_panel": scene.nails_in(held_panel) if held_panel is not None else 0,
            "panel_pose_error": round(error, 4),
            "slot": slot,
        }
