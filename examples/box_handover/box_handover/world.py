"""`HandoverWorld`: one episode of the box hand-over — physics, the scene (floor, shelf, box), the fixed iiwa with its
suction cup (`sim.arm.SimArm`), a kinematic simulated worker, semantics from physics and the outcome.

Entities: ``arm`` and ``worker`` (agents), ``box`` (movable), ``shelf``, ``floor`` and ``workspace`` (static).
Relations, from the physics: ``holding`` worker→box (the box in the worker's hands), ``attached`` arm→box (the
suction weld exists), ``within`` box→workspace (the box's centre in the arm's workspace: the task's ``workspace``
cylinder round the arm's base, which a box carried low passes below and a presented one is raised into), and
``contact`` (closest points within the task's contact tolerance). Monitored variables: ``worker_distance`` (the
worker to the arm or the box it holds), ``approach_speed`` (how fast the worker closes that distance), ``arm_speed``
(the fastest of the elbow, the flange and a held box) and ``box_speed``.

The worker (:class:`Worker`) walks in with the box, stands, raises it into the workspace to present it, lets go once the cup holds it,
steps back once it is out of their hands, pauses and leaves. Its variety is drawn per subject (:meth:`Subject.draw`: walking
speed, presenting time, pauses, where it comes from) and per episode (the presented pose's jitter). The episode
succeeds once the box rests on the shelf at its place, released, and the arm is back at rest in its initial posture
with no collision; it ends 0.5 s later.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from executive.world import Category, Entity, Vocabulary
from robot_models.model import load
from sim.arm import SimArm
from sim.outcome import Outcome
from sim.physics import pybullet as p
from sim.physics import Physics
from sim.taskworld import TaskWorld

from box_handover.task import HandoverTask, load_handover_task

ENTITIES = (Entity("arm", Category.AGENT, "arm"), Entity("worker", Category.AGENT, "worker"),
            Entity("box", Category.MOVABLE, "box"), Entity("shelf", Category.STATIC, "shelf"),
            Entity("floor", Category.STATIC, "floor"), Entity("workspace", Category.STATIC, "workspace"))
RELATION_KINDS = {"contact": "spatial", "within": "spatial", "holding": "kinematic", "attached": "kinematic"}
VARIABLES = {"worker_distance": "m", "approach_speed": "m/s", "arm_speed": "m/s", "box_speed": "m/s"}
MONITOR_HZ = 30.0
"""How often the world checks collisions and the end (Hz)."""
TORSO = (0.18, 1.5)
"""The worker's torso: a cylinder (radius, height) standing on the floor."""
CARRY = (0.35, 0.28)
"""The box's centre while the worker walks: this far in front of their axis, at this height."""
STEP_BACK = (0.40, 0.8)
"""Once the box is out of their hands the worker steps back this far (m) in this long (s), then pauses and leaves."""
LIFTED = 0.08
"""m: the box is out of the worker's hands once the cup has lifted it this much above where they presented it."""
POSITION_GAIN, INTEGRAL_GAIN = 1.0, 4.0
"""The arm's servo gains: a stiffer position gain than the simulator's default and an integral term (per s), so that
with the box on the cup the joints track their set-points and do not sag off them."""
_STATIC = frozenset({("contact", "arm", "floor"), ("contact", "floor", "shelf"), ("contact", "floor", "worker")})
_DOWN = (1.0, 0.0, 0.0, 0.0)
"""A half turn about x: the shelf place's +z axis points down (the box goes in from above)."""


@dataclass(frozen=True)
class Subject:
    """One simulated worker's variety (from the subject index) and one episode's (from the seed)."""

    index: int
    seed: int
    walk_speed: float
    present_time: float
    pause_before: float
    pause_after: float
    start_x: float
    offset: tuple[float, float, float]
    yaw: float

    @classmethod
    def draw(cls, index: int, seed: int, task: HandoverTask) -> Subject:
        person = np.random.default_rng([index, 7])
        episode = np.random.default_rng([index, seed, 11])
        return cls(index, seed, float(person.uniform(*task.walk_speed)), float(person.uniform(*task.present_time)),
                   float(person.uniform(*task.pause_before)), float(person.uniform(*task.pause_after)),
                   float(person.uniform(*task.start_x)),
                   tuple(float(episode.uniform(-j, j)) for j in task.jitter),  # type: ignore[arg-type]
                   math.radians(float(episode.uniform(-task.yaw_jitter, task.yaw_jitter))))

    def fields(self) -> dict[str, Any]:
        return {"subject": self.index, "walk_speed": round(self.walk_speed, 3),
                "present_time": round(self.present_time, 3), "pause_before": round(self.pause_before, 3),
                "pause_after": round(self.pause_after, 3), "offset": [round(v, 4) for v in self.offset]}


def _ease(s: float) -> float:
    """0..1 -> 0..1, at rest at both ends (a cosine ramp)."""
    s = min(1.0, max(0.0, s))
    return 0.5 - 0.5 * math.cos(math.pi * s)


class Worker:
    """The kinematic worker: a plan of phases in time, the box following their hands while they hold it."""

    def __init__(self, task: HandoverTask, subject: Subject) -> None:
        self.task, self.subject = task, subject
        hx, hy, hz = task.handover_centre
        dx, dy, dz = subject.offset
        self.presented = np.array([hx + dx, hy + dy, hz + dz])
        self.spot = np.array([self.presented[0], self.presented[1] - task.reach])
        self.start = np.array([subject.start_x, task.start_y])
        length = float(np.linalg.norm(self.spot - self.start))
        self.walk = math.pi * length / (2 * subject.walk_speed)  # a cosine ramp peaking at the walking speed
        self.phase = "walk_in"
        self.since = 0.0
        self.holding = True
        self.position = self.start.copy()
        self.box_pose = self._carried(0.0)
        self.velocity = np.zeros(2)
        self.box_velocity = np.zeros(3)

    def _carried(self, s: float) -> np.ndarray:
        """The box's centre in the worker's hands, ``s`` (0..1) of the way from the carry pose to the presented."""
        carry = np.array([self.position[0], self.position[1] + CARRY[0], CARRY[1]])
        return carry + _ease(s) * (self.presented - carry) if s > 0 else carry

    def update(self, t: float, box_taken: bool, box_clear: bool) -> None:
        """Advance to time ``t``: the phase changes and the worker's and the box's poses now."""
        sub, elapsed = self.subject, t - self.since
        before, box_before = self.position.copy(), self.box_pose.copy()
        if self.phase == "walk_in":
            self.position = self.start + _ease(elapsed / self.walk) * (self.spot - self.start)
            if elapsed >= self.walk:
                self._enter("stand", t)
        elif self.phase == "stand" and elapsed >= sub.pause_before:
            self._enter("present", t)
        elif self.phase == "present":
            if elapsed >= sub.present_time:
                self._enter("wait", t)
        if self.holding and box_taken:
            self.holding = False
            self._enter("let_go", t)
        elif self.phase == "let_go" and box_clear:
            self._enter("step_back", t)
        elif self.phase == "step_back":
            self.position = self.spot + _ease(elapsed / STEP_BACK[1]) * np.array([0.0, -STEP_BACK[0]])
            if elapsed >= STEP_BACK[1] + sub.pause_after:
                self._enter("leave", t)
        elif self.phase == "leave":
            back = self.spot - np.array([0.0, STEP_BACK[0]])
            self.position = back + _ease(elapsed / self.walk) * (self.start - back)
        if self.holding:
            s = {"present": (t - self.since) / sub.present_time, "wait": 1.0}.get(self.phase, 0.0)
            self.box_pose = self._carried(s)
        dt = 1.0 / self.task.physics_hz
        self.velocity = (self.position - before) / dt
        self.box_velocity = (self.box_pose - box_before) / dt

    def _enter(self, phase: str, t: float) -> None:
        self.phase, self.since = phase, t


class HandoverWorld(TaskWorld):
    """The box hand-over world (see the module doc); built for one episode: ``HandoverWorld(task, subject, seed)``.

    Attributes: task, subject, physics, arm (SimArm), worker (Worker), box_id, shelf_id, worker_id, pre_step_hooks
    (``fn(world)`` before every physics step), vocabulary. Its time, end and failures are those of
    :class:`sim.taskworld.TaskWorld`.
    """

    ENTITIES = ENTITIES
    RELATION_KINDS = RELATION_KINDS
    VARIABLES = VARIABLES

    def __init__(self, task: HandoverTask | str | Path = "box_handover", *, subject: int = 0, seed: int = 0,
                 gui: bool = False) -> None:
        self.task = task if isinstance(task, HandoverTask) else load_handover_task(task)
        t = self.task
        self.subject = Subject.draw(subject, seed, t)
        self.seed = seed
        self.physics = Physics(gui=gui, timestep=1.0 / t.physics_hz)
        self._c = self.physics.client
        p.setPhysicsEngineParameter(numSolverIterations=t.solver_iterations, physicsClientId=self._c)
        self.model = load(t.robot)
        self._half = np.asarray(t.box_size) / 2
        self.shelf_id = self._body(0.0, [t.shelf_size[0] / 2, t.shelf_size[1] / 2, t.shelf_height / 2],
                                   [*t.shelf_centre, t.shelf_height / 2], [0.55, 0.4, 0.25, 1])
        self.worker_id = self._worker_body()
        self.worker = Worker(t, self.subject)
        self.box_id = self._body(t.box_mass, self._half.tolist(), self.worker.box_pose.tolist(), [0.8, 0.6, 0.3, 1])
        p.changeDynamics(self.box_id, -1, lateralFriction=0.9, physicsClientId=self._c)
        self._zone_marker()
        self.arm = SimArm(self.physics, self.model, t.arm_base, graspable={self.box_id: self._half},
                          locate=self.locate, position_gain=POSITION_GAIN, integral_gain=INTEGRAL_GAIN)
        self.arm.reset(self.model.configuration(t.arm_configuration))
        self.robot = self.arm
        self.vocabulary = Vocabulary.build(ENTITIES, RELATION_KINDS)
        self.pre_step_hooks: list[Callable[[HandoverWorld], None]] = []
        self._check_every = max(1, int(round(t.physics_hz / MONITOR_HZ)))
        self._arm_links = frozenset(range(1, p.getNumJoints(self.arm.body_id, physicsClientId=self._c)))
        self._steps = 0
        self._graph = None
        self._vars = None
        self._failure: Outcome | None = None
        self._done_at: float | None = None
        self._taken_at: float | None = None
        self._place_box()

    # -- building --------------------------------------------------------------------------------------------------
    def _body(self, mass: float, half: list[float], at: list[float], rgba: list[float]) -> int:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self._c)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=self._c)
        return int(p.createMultiBody(mass, shape, visual, basePosition=at, physicsClientId=self._c))

    def _worker_body(self) -> int:
        radius, height = TORSO
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=self._c)
        visual = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=[0.2, 0.4, 0.8, 1],
                                     physicsClientId=self._c)
        return int(p.createMultiBody(0, shape, visual, basePosition=[0, -5, height / 2], physicsClientId=self._c))

    def _zone_marker(self) -> None:
        """The workspace, drawn as a transparent cylinder (not collidable)."""
        low, high = self.task.workspace_z
        visual = p.createVisualShape(p.GEOM_CYLINDER, radius=self.task.workspace_radius, length=high - low,
                                     rgbaColor=[0.2, 0.9, 0.3, 0.12], physicsClientId=self._c)
        p.createMultiBody(0, -1, visual, basePosition=[*self.task.arm_base[:2], (low + high) / 2],
                          physicsClientId=self._c)

    def _place_box(self) -> None:
        """The worker and the box in the worker's hands, where the worker's plan says they are now."""
        w = self.worker
        p.resetBasePositionAndOrientation(self.worker_id, [*w.position, TORSO[1] / 2], [0, 0, 0, 1],
                                          physicsClientId=self._c)
        if w.holding:
            orn = p.getQuaternionFromEuler([0, 0, self.subject.yaw])
            p.resetBasePositionAndOrientation(self.box_id, w.box_pose.tolist(), orn, physicsClientId=self._c)
            p.resetBaseVelocity(self.box_id, [0, 0, 0], [0, 0, 0], physicsClientId=self._c)

    # -- stepping --------------------------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """``n`` physics steps: pre-step hooks, the worker, the physics; collisions and the end at the monitor
        rate."""
        for _ in range(n):
            if self.finished:
                return
            for hook in self.pre_step_hooks:
                hook(self)
            held = self.arm.held_body == self.box_id
            clear = held and self.box_position()[2] > self.worker.presented[2] + LIFTED
            self.worker.update(self.time, held, clear)
            self._place_box()
            self.physics.step()
            self._steps += 1
            if self._taken_at is None and held:
                self._taken_at = self.time
            if self._steps % self._check_every == 0:
                self._monitor()

    def _monitor(self) -> None:
        c = self._c
        for a, b, what in ((self.arm.body_id, self.worker_id, "arm-worker"),
                           (self.arm.body_id, self.shelf_id, "arm-shelf"), (self.box_id, self.worker_id, "box-worker")):
            if what == "box-worker" and self.worker.holding:
                continue
            if p.getContactPoints(a, b, physicsClientId=c):
                self.fail("collision", contact=what, entity=what.split("-")[1])
                return
        if any(pt[3] in self._arm_links for pt in p.getContactPoints(self.arm.body_id, self.physics.floor_id,
                                                                      physicsClientId=c)):
            self.fail("collision", contact="arm-floor", entity="floor")
            return
        if p.getContactPoints(self.box_id, self.physics.floor_id, physicsClientId=c):
            self.fail("box_dropped", entity="box")
            return
        if self._done_at is None and self._shelved() and self.arm.held_body is None and self._arm_home() \
                and ("contact", "arm", "box") not in self.ground_truth().relations:
            self._done_at = self.time

    def _shelved(self) -> bool:
        pos, _ = p.getBasePositionAndOrientation(self.box_id, physicsClientId=self._c)
        return (math.dist(pos[:2], self.task.shelf_place) <= self.task.shelf_tolerance
                and ("contact", "box", "shelf") in self.ground_truth().relations)

    def _arm_home(self) -> bool:
        q = self.arm.joint_positions()
        home = self.model.configuration(self.task.arm_configuration)
        return bool(np.max(np.abs(q - home)) <= 0.02 and np.max(np.abs(self.arm.joint_velocities())) <= 0.02)

    # -- what is where ---------------------------------------------------------------------------------------------
    def box_position(self) -> np.ndarray:
        return np.asarray(p.getBasePositionAndOrientation(self.box_id, physicsClientId=self._c)[0])

    def locate(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose and half extents of ``box`` or ``shelf_place`` (the pose the box takes on the shelf; its +z axis
        points down, the way in)."""
        if name == "box":
            pos, orn = p.getBasePositionAndOrientation(self.box_id, physicsClientId=self._c)
            return np.asarray(pos), np.asarray(orn), self._half.copy()
        if name == "shelf_place":
            at = [*self.task.shelf_place, self.task.shelf_height + self._half[2] + 0.001]
            return np.asarray(at), np.asarray(_DOWN), self._half.copy()
        raise KeyError(f"cannot locate {name!r}; known: box, shelf_place")

    # -- semantics -------------------------------------------------------------------------------------------------
    def _near(self, a: int, b: int) -> bool:
        return bool(p.getClosestPoints(a, b, self.task.contact_tolerance, physicsClientId=self._c))

    def _relations(self) -> set[tuple[str, str, str]]:
        """The true relations now (:meth:`sim.taskworld.TaskWorld.ground_truth` caches them per physics step)."""
        rel: set[tuple[str, str, str]] = set(_STATIC)
        box, arm = self.box_id, self.arm.body_id
        held = self.arm.held_body == box
        if self.worker.holding:
            rel.add(("holding", "worker", "box"))
        if held:
            rel.add(("attached", "arm", "box"))
        if held or self.arm.touching(box) or self._near(box, arm):
            rel.add(("contact", "arm", "box"))
        if self._near(box, self.shelf_id):
            rel.add(("contact", "box", "shelf"))
        if self._near(box, self.physics.floor_id):  # type: ignore[arg-type]
            rel.add(("contact", "box", "floor"))
        pos = self.box_position()
        radius, (low, high) = self.task.workspace_radius, self.task.workspace_z
        if math.dist(pos[:2], self.task.arm_base[:2]) <= radius and low <= pos[2] <= high:
            rel.add(("within", "box", "workspace"))
        return rel

    def _measure(self) -> dict[str, float]:
        """The monitored variables now (:meth:`sim.taskworld.TaskWorld.variables` caches them per physics step)."""
        c = self._c
        held = self.arm.held_body == self.box_id
        speeds = [float(np.linalg.norm(s[6])) for s in p.getLinkStates(
            self.arm.body_id, [3, self.arm.tool_link], computeLinkVelocity=1, physicsClientId=c)]
        linear, angular = p.getBaseVelocity(self.box_id, physicsClientId=c)
        box_speed = float(np.linalg.norm(linear)) + float(np.linalg.norm(angular)) * float(np.linalg.norm(self._half))
        if self.worker.holding:  # the box moves with the worker's hands (the physics only let it fall for a step)
            box_speed = float(np.linalg.norm(self.worker.box_velocity))
        if held:
            speeds.append(box_speed)
        distance, towards = self._worker_gap(held)
        approach = max(0.0, float(self.worker.velocity @ towards))
        values = {"worker_distance": round(distance, 5), "approach_speed": round(approach, 5),
                  "arm_speed": round(max(speeds), 5), "box_speed": round(box_speed, 5)}
        return values

    def _worker_gap(self, held: bool) -> tuple[float, np.ndarray]:
        """The worker's distance to the arm (and the box it holds), and the unit vector (x, y) from the worker
        towards the nearest point."""
        best: tuple[float, np.ndarray] = (math.inf, np.zeros(2))
        for body in (self.arm.body_id, self.box_id) if held else (self.arm.body_id,):
            for point in p.getClosestPoints(self.worker_id, body, 10.0, physicsClientId=self._c):
                if point[8] < best[0]:
                    d = np.asarray(point[6][:2]) - np.asarray(point[5][:2])
                    n = float(np.linalg.norm(d))
                    best = (float(point[8]), d / n if n > 1e-9 else np.zeros(2))
        return best

    # -- the end ---------------------------------------------------------------------------------------------------
    def outcome(self) -> Outcome:
        details = self.subject.fields()
        if self._failure is not None:
            return Outcome(False, self._failure.reason, self._failure.t, {**details, **self._failure.details})
        if self._taken_at is not None:
            details["taken_at"] = round(self._taken_at, 3)
        if self._done_at is not None:
            return Outcome(True, "success", self.time, details)
        return Outcome(False, "timeout" if self.time >= self.task.timeout else "incomplete", self.time, details)
