"""`WindowWorld`: one episode of the two-robot window installation — physics, scene, both robots, semantics from
physics, stages and outcome.

Entities: ``ugv`` and ``arm`` (agents), ``window`` (movable), ``wall`` (with the opening), ``floor``, ``goal_area``
(static). Relations, from the physics: ``contact`` (spatial: closest points within the task's contact tolerance),
``within`` (spatial: the window's centre in the goal area), ``attached`` arm→window (the suction weld exists),
``fixed`` wall→window (the opening's latches hold it). Monitored variables: ``ugv_speed``, ``arm_speed`` (the
fastest of the arm's elbow, its flange and the window it holds), ``window_goal_distance`` and ``window_target_error``.

The world is built once and saved; :meth:`WindowWorld.reset` restores it and draws one episode's randomness (the
UGV's start, uniform in the start area; the window's place on its deck). It advances one physics step at a time
(:meth:`step`); a controller steps its skills in ``pre_step_hooks``. At the tick rate it checks collisions, the
latches and the stages the paper counts: **arrive** (the UGV at rest with the window's centre in the goal area),
**pick** (the arm holds the window off the UGV) and **install** (the window in the opening within the install
tolerance, fixed by its latches). The episode succeeds once the window is installed, released, the cup clear of
it and the arm back in its initial posture, with no collision; it ends 0.5 s later.

Faults (:mod:`sim.faults`, set on :attr:`WindowWorld.faults` after :meth:`WindowWorld.reset`): a ``suction_loss``
triggered by a behaviour of either robot makes the iiwa's cup let go, and grip nothing, for its seconds. A window
that leaves the cup other than by ``release`` before it is fixed in the opening is a *drop*, listed in the
outcome's ``drops`` once it has landed (``on``: ``floor``, ``deck`` (the UGV), ``wall``, ``arm`` or ``cup`` when
the cup caught it again first). On the floor it ends the episode (``window_dropped``); anywhere else the episode
goes on, and a window picked up again counts as picked off the UGV anew (it may touch the UGV until it is).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from executive.world import Category, Entity, Vocabulary
from robot_models.model import load
from sim.faults import Fault, FaultInjector
from sim.physics import pybullet as p
from sim.physics import Physics
from sim.taskworld import TaskWorld
from sim.window_installation.robots import SimArm, SimVehicle
from sim.window_installation.task import FAULT_KINDS, WindowTask, load_window_task

ENTITIES = (Entity("ugv", Category.AGENT, "ugv"), Entity("arm", Category.AGENT, "arm"),
            Entity("window", Category.MOVABLE, "window"), Entity("wall", Category.STATIC, "wall"),
            Entity("floor", Category.STATIC, "floor"), Entity("goal_area", Category.STATIC, "goal_area"))
RELATION_KINDS = {"contact": "spatial", "within": "spatial", "attached": "kinematic", "fixed": "kinematic"}
VARIABLES = {"ugv_speed": "m/s", "arm_speed": "m/s", "window_goal_distance": "m", "window_target_error": "m"}
STAGES = ("arrive", "pick", "install")
"""The stages the paper's Table I counts, in order."""
MONITOR_HZ = 30.0
"""How often the world checks collisions, latches and stages (Hz)."""
DECK = 0.30
"""Height of the UGV's deck (m): robot_models/ugv/ugv.urdf."""
INSERTING = 0.05
"""m: a held window touching the wall is installing, not colliding, while its centre is this close to the target."""
LANDED_SPEED = 0.01
"""m/s: a dropped window moving slower than this (its centre) has landed."""
_STATIC_CONTACTS = frozenset({("contact", "floor", "ugv"), ("contact", "arm", "floor"), ("contact", "floor", "wall")})
_TARGET_ROTATION = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
"""The installed window's axes in the world: its length along y, its width up, its thickness (+z) into the wall."""


@dataclass
class Outcome:
    """How an episode ended, with the time each stage was first reached (None: not reached)."""

    success: bool
    reason: str
    t: float
    stages: dict[str, float | None]
    details: dict[str, Any] = field(default_factory=dict)

    def record_fields(self) -> dict[str, Any]:
        return {"success": self.success, "reason": self.reason,
                "stages": {k: v is not None for k, v in self.stages.items()},
                "stage_times": {k: (round(v, 3) if v is not None else None) for k, v in self.stages.items()},
                **self.details}


def check_faults(faults: Iterable[Fault]) -> tuple[Fault, ...]:
    """``faults`` as a tuple; ValueError naming a fault of a kind this world does not inject (:data:`FAULT_KINDS`)."""
    out = tuple(faults)
    for fault in out:
        if fault.kind not in FAULT_KINDS:
            raise ValueError(f"fault {fault.kind}:{fault.during}: the window task injects only "
                             f"{', '.join(FAULT_KINDS)}")
    return out


def _quat(rotation: np.ndarray) -> list[float]:
    from skills.kinematics import matrix_to_quat

    return [float(v) for v in matrix_to_quat(rotation)]


class WindowWorld(TaskWorld):
    """The window-installation world (see the module doc).

    Attributes: task, physics, arm (SimArm), ugv (SimVehicle), robots (agent id -> robot), window_id, wall_id,
    pre_step_hooks (``fn(world)`` before every physics step), vocabulary.
    """

    ENTITIES = ENTITIES
    RELATION_KINDS = RELATION_KINDS
    VARIABLES = VARIABLES

    def __init__(self, task: WindowTask | str = "window_installation", *, gui: bool = False) -> None:
        self.task = task if isinstance(task, WindowTask) else load_window_task(task)
        t = self.task
        self.physics = Physics(gui=gui, timestep=1.0 / t.physics_hz)
        self._c = self.physics.client
        p.setPhysicsEngineParameter(numSolverIterations=t.solver_iterations, physicsClientId=self._c)
        self.models = {agent: load(robot) for agent, robot in t.agents.items()}
        self._half = np.asarray(t.window_size) / 2
        self.wall_id = self._build_wall()
        self._markers()
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=self._half.tolist(), physicsClientId=self._c)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=self._half.tolist(), rgbaColor=[0.3, 0.55, 0.95, 0.6],
                                     physicsClientId=self._c)
        self.window_id = p.createMultiBody(t.window_mass, shape, visual, basePosition=[0, 0, 2],
                                           physicsClientId=self._c)
        p.changeDynamics(self.window_id, -1, lateralFriction=0.9, physicsClientId=self._c)
        self.ugv = SimVehicle(self.physics, self.models["ugv"])
        self.arm = SimArm(self.physics, self.models["arm"], t.arm_base,
                          graspable={self.window_id: self._half}, locate=self.locate)
        self.robots: dict[str, Any] = {"ugv": self.ugv, "arm": self.arm}
        self.vocabulary = Vocabulary.build(ENTITIES, RELATION_KINDS)
        self.pre_step_hooks: list[Callable[[WindowWorld], None]] = []
        self._check_every = max(1, int(round(t.physics_hz / MONITOR_HZ)))
        self._arm_links = frozenset(range(1, p.getNumJoints(self.arm.body_id, physicsClientId=self._c)))
        self._saved = self.physics.save()
        self.seed: int | None = None
        self._bookkeeping()

    # -- building --------------------------------------------------------------------------------------------------
    def _build_wall(self) -> int:
        """The wall with the opening (a rectangular hole with a lip at the far face), one static body."""
        t = self.task
        x0, th = t.wall_front_x, t.wall_thickness
        y0, y1 = t.wall_y
        w, h = t.window_size[0] / 2 + t.clearance, t.window_size[1] / 2 + t.clearance
        cy, cz = t.opening_y, t.opening_z
        boxes: list[tuple[list[float], list[float]]] = []  # (centre, half extents)

        def box(xa: float, xb: float, ya: float, yb: float, za: float, zb: float) -> None:
            boxes.append(([(xa + xb) / 2, (ya + yb) / 2, (za + zb) / 2], [(xb - xa) / 2, (yb - ya) / 2, (zb - za) / 2]))

        box(x0, x0 + th, y0, cy - w, 0.0, t.wall_height)                  # left of the opening
        box(x0, x0 + th, cy + w, y1, 0.0, t.wall_height)                  # right
        box(x0, x0 + th, cy - w, cy + w, 0.0, cz - h)                     # below
        box(x0, x0 + th, cy - w, cy + w, cz + h, t.wall_height)           # above
        lip_x = x0 + th - t.lip / 2
        inner_w, inner_h = w - t.clearance - t.lip, h - t.clearance - t.lip
        box(lip_x, x0 + th, cy - w, cy - inner_w, cz - h, cz + h)          # the lip, round the far face
        box(lip_x, x0 + th, cy + inner_w, cy + w, cz - h, cz + h)
        box(lip_x, x0 + th, cy - inner_w, cy + inner_w, cz - h, cz - inner_h)
        box(lip_x, x0 + th, cy - inner_w, cy + inner_w, cz + inner_h, cz + h)
        centres = [b[0] for b in boxes]
        halves = [b[1] for b in boxes]
        n = len(boxes)
        shape = p.createCollisionShapeArray([p.GEOM_BOX] * n, halfExtents=halves, collisionFramePositions=centres,
                                            physicsClientId=self._c)
        visual = p.createVisualShapeArray([p.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=centres,
                                          rgbaColors=[[0.75, 0.72, 0.68, 1]] * n, physicsClientId=self._c)
        return int(p.createMultiBody(0, shape, visual, physicsClientId=self._c))

    def _markers(self) -> None:
        """The goal area (a green disc on the floor) and the target (a transparent green box): not collidable."""
        t = self.task
        disc = p.createVisualShape(p.GEOM_CYLINDER, radius=t.goal_radius, length=0.002, rgbaColor=[0.2, 0.8, 0.3, 0.5],
                                   physicsClientId=self._c)
        p.createMultiBody(0, -1, disc, basePosition=[*t.goal_centre, 0.001], physicsClientId=self._c)
        target = p.createVisualShape(p.GEOM_BOX, halfExtents=self._half.tolist(), rgbaColor=[0.2, 0.9, 0.3, 0.25],
                                     physicsClientId=self._c)
        p.createMultiBody(0, -1, target, basePosition=list(t.target), baseOrientation=_quat(_TARGET_ROTATION),
                          physicsClientId=self._c)

    # -- episodes --------------------------------------------------------------------------------------------------
    def _bookkeeping(self) -> None:
        self._t0 = self.physics.time
        self._steps = 0
        self._latch: int | None = None
        self._graph = None
        self._vars = None
        self.stages: dict[str, float | None] = {s: None for s in STAGES}
        self._failure: Outcome | None = None
        self._done_at: float | None = None
        self.behaviours: dict[str, str | None] = {agent: None for agent in self.robots}
        self.collisions: list[str] = []
        self.faults = FaultInjector()
        """The faults injected in this episode (set after :meth:`reset`)."""
        self.drops: list[dict[str, Any]] = []
        """Each drop of the window once it has landed: t (when it left the cup), entity, how (``suction_loss``,
        ``torn``, ``fell``), on (where it landed), landed (when), at (its centre, m), tilt (deg of its face from
        level)."""
        self._falling: dict[str, Any] | None = None
        self._was_held = False
        self._lifted = False
        """The held window has been off the UGV since it was last picked up (it may not touch the UGV again)."""

    def reset(self, seed: int) -> None:
        """Restore the built world and draw episode ``seed``'s randomness: the UGV's start and the window's place
        on its deck."""
        t = self.task
        if self._latch is not None:  # constraints are not part of a saved state
            p.removeConstraint(self._latch, physicsClientId=self._c)
            self._latch = None
        self.physics.restore(self._saved)
        rng = np.random.default_rng(seed)
        start = (rng.uniform(*t.start_x), rng.uniform(*t.start_y), rng.uniform(*t.start_yaw))
        offset = (rng.uniform(*t.offset_x), rng.uniform(*t.offset_y), rng.uniform(*t.offset_yaw))
        self.seed = seed
        self.start, self.offset = start, offset
        q = np.zeros(len(self.ugv.joint_names))
        q[self.models["ugv"].base_indices] = start
        self.ugv.reset(q)
        self.arm.reset(self.models["arm"].configuration(t.arm_configuration))
        x, y, yaw = start
        dx, dy, dyaw = offset
        wx = x + dx * math.cos(yaw) - dy * math.sin(yaw)
        wy = y + dx * math.sin(yaw) + dy * math.cos(yaw)
        orn = p.getQuaternionFromEuler([0, 0, yaw + dyaw])
        p.resetBasePositionAndOrientation(self.window_id, [wx, wy, DECK + self._half[2] + 0.0005], orn,
                                          physicsClientId=self._c)
        p.resetBaseVelocity(self.window_id, [0, 0, 0], [0, 0, 0], physicsClientId=self._c)
        self.pre_step_hooks.clear()
        self._bookkeeping()

    @property
    def window_falling(self) -> bool:
        """Whether the window was dropped and has not landed yet."""
        return self._falling is not None

    def behaviour_started(self, agent: str, name: str) -> None:
        """``agent`` starts behaviour ``name`` now: the faults it triggers start (:mod:`sim.faults`)."""
        self.behaviours[agent] = name
        self.faults.behaviour_started(self.time, name)

    def _failure_outcome(self, reason: str, details: dict[str, Any]) -> Outcome:
        return Outcome(False, reason, self.time, dict(self.stages), {**details, **self._injected()})

    def _injected(self) -> dict[str, Any]:
        """The outcome's ``faults`` (what was injected) and ``drops``, each only when there is one."""
        out: dict[str, Any] = {}
        if self.faults.log:
            out["faults"] = [dict(f) for f in self.faults.log]
        if self.drops:
            out["drops"] = [dict(d) for d in self.drops]
        return out

    # -- stepping --------------------------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """``n`` physics steps (pre-step hooks before each; collisions, latches and stages checked at the tick
        rate)."""
        for _ in range(n):
            if self.finished:
                return
            for hook in self.pre_step_hooks:
                hook(self)
            self.arm.cup.failed = self.faults.active("suction_loss", self.time)
            self.physics.step()
            self._steps += 1
            if self._steps % self._check_every == 0:
                self._monitor()

    def _monitor(self) -> None:
        c = self._c
        for a, b, what in ((self.arm.body_id, self.ugv.body_id, "arm-ugv"), (self.arm.body_id, self.wall_id, "arm-wall"),
                           (self.ugv.body_id, self.wall_id, "ugv-wall")):
            if p.getContactPoints(a, b, physicsClientId=c):
                self.collisions.append(what)
                self.fail("collision", contact=what)
                return
        links = self._arm_links  # any link but the base (on the floor by design); field 3 is the arm's link
        if any(point[3] in links for point in p.getContactPoints(self.arm.body_id, self.physics.floor_id,
                                                                  physicsClientId=c)):
            self.fail("collision", contact="arm-floor")
            return
        self._track_drop()
        if p.getContactPoints(self.window_id, self.physics.floor_id, physicsClientId=c):
            self._landed("floor")
            self.fail("window_dropped", entity="window", on="floor")
            return
        if self._latch is None and self.arm.held_body == self.window_id:
            # The window on the cup is part of the arm: against the UGV once it was picked off it, or against the
            # wall anywhere but in the last centimetres of its insertion (INSERTING), it is a collision.
            if self._lifted and p.getContactPoints(self.window_id, self.ugv.body_id, physicsClientId=c):
                self.collisions.append("window-ugv")
                self.fail("collision", contact="window-ugv")
                return
            if p.getContactPoints(self.window_id, self.wall_id, physicsClientId=c) and not self._inserting():
                self.collisions.append("window-wall")
                self.fail("collision", contact="window-wall")
                return
        if self._latch is None and self.arm.held_body == self.window_id:
            error, angle = self.target_error()
            if error <= self.task.latch_tolerance and angle <= math.radians(1.5):
                pos, orn = p.getBasePositionAndOrientation(self.window_id, physicsClientId=c)
                self._latch = p.createConstraint(self.wall_id, -1, self.window_id, -1, p.JOINT_FIXED, [0, 0, 0],
                                                 parentFramePosition=pos, childFramePosition=[0, 0, 0],
                                                 parentFrameOrientation=orn, physicsClientId=c)
        self._stages()

    def _stages(self) -> None:
        now = self.time
        rel = self.ground_truth().relations
        if self.stages["arrive"] is None and ("within", "goal_area", "window") in rel \
                and self.ugv.speed() <= self.task.arrive_speed:
            self.stages["arrive"] = now
        if ("attached", "arm", "window") in rel and ("contact", "ugv", "window") not in rel:
            self._lifted = True
            if self.stages["pick"] is None:
                self.stages["pick"] = now
        error, angle = self.target_error()
        installed = (self._latch is not None and error <= self.task.install_tolerance
                     and angle <= self.task.angle_tolerance)
        if self.stages["install"] is None and installed:
            self.stages["install"] = now
        if self._done_at is None and installed and self.arm.held_body is None \
                and ("contact", "arm", "window") not in rel and self._arm_home():
            self._done_at = now

    def _track_drop(self) -> None:
        """Note the window leaving the cup other than by ``release`` before it is fixed (a drop begins), and where
        a dropped window comes to rest (it has landed: :meth:`_landed`)."""
        held = self.arm.held_body == self.window_id
        if self._was_held and not held and self._latch is None and self.behaviours["arm"] != "release":
            how = "suction_loss" if self.faults.active("suction_loss", self.time) else "torn"
            self._falling = {"t": round(self.time, 3), "entity": "window", "how": how}
            self._lifted = False
        self._was_held = held
        if self._falling is None or p.getContactPoints(self.window_id, self.physics.floor_id, physicsClientId=self._c):
            return  # nothing falling, or on the floor (the monitor ends the episode)
        if held:
            self._landed("cup")
            return
        linear, _ = p.getBaseVelocity(self.window_id, physicsClientId=self._c)
        if float(np.linalg.norm(linear)) > LANDED_SPEED:
            return
        window = self.window_id
        on = next((name for name, body in (("deck", self.ugv.body_id), ("wall", self.wall_id),
                                           ("arm", self.arm.body_id))
                   if p.getContactPoints(window, body, physicsClientId=self._c)), None)
        if on is not None:
            self._landed(on)

    def _landed(self, on: str) -> None:
        """The window has landed ``on`` something: the drop (begun at :meth:`_track_drop`, or now, when it fell
        with no drop noted: ``how`` ``fell``) goes into :attr:`drops`."""
        drop = self._falling or {"t": round(self.time, 3), "entity": "window", "how": "fell"}
        self._falling = None
        pos, orn = self.window_pose()
        normal = np.asarray(p.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)[:, 2]
        tilt = math.degrees(math.acos(min(1.0, abs(float(normal[2])))))
        self.drops.append({**drop, "on": on, "landed": round(self.time, 3), "at": [round(float(v), 3) for v in pos],
                           "tilt": round(tilt, 1)})

    def _inserting(self) -> bool:
        """The held window is in the last centimetres of its insertion: its centre within :data:`INSERTING` of the
        target and its axes within the task's angle tolerance of the target's (its intended contact with the
        opening)."""
        error, angle = self.target_error()
        return error <= INSERTING and angle <= self.task.angle_tolerance

    def _arm_home(self) -> bool:
        """The arm at rest in its initial posture (within 0.02 rad a joint)."""
        q = self.arm.joint_positions()
        home = self.models["arm"].configuration(self.task.arm_configuration)
        return bool(np.max(np.abs(q - home)) <= 0.02 and np.max(np.abs(self.arm.joint_velocities())) <= 0.02)

    # -- what is where ---------------------------------------------------------------------------------------------
    def window_pose(self) -> tuple[np.ndarray, np.ndarray]:
        pos, orn = p.getBasePositionAndOrientation(self.window_id, physicsClientId=self._c)
        return np.asarray(pos), np.asarray(orn)

    def target_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.task.target), np.asarray(_quat(_TARGET_ROTATION))

    def target_error(self) -> tuple[float, float]:
        """(distance m, angle rad) of the window's centre and axes to the target, the box's symmetry allowed."""
        pos, orn = self.window_pose()
        rot = np.asarray(p.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)
        dots = np.abs(np.sum(rot * _TARGET_ROTATION, axis=0))  # each axis against its target axis, sign-free
        angle = float(math.acos(max(-1.0, min(1.0, float(np.min(dots))))))
        return float(np.linalg.norm(pos - np.asarray(self.task.target))), angle

    def locate(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose and half extents of ``window``, ``opening`` (the window's target pose) or ``goal_area``."""
        if name == "window":
            pos, orn = self.window_pose()
            return pos, orn, self._half.copy()
        if name == "opening":
            pos, orn = self.target_pose()
            return pos, orn, self._half.copy()
        if name == "goal_area":
            r = self.task.goal_radius
            return np.array([*self.task.goal_centre, 0.0]), np.array([0.0, 0.0, 0.0, 1.0]), np.array([r, r, 0.0])
        raise KeyError(f"cannot locate {name!r}; known: window, opening, goal_area")

    # -- semantics -------------------------------------------------------------------------------------------------
    def _near(self, a: int, b: int, link_a: int | None = None) -> bool:
        tol = self.task.contact_tolerance
        if link_a is None:
            return bool(p.getClosestPoints(a, b, tol, physicsClientId=self._c))
        return bool(p.getClosestPoints(a, b, tol, linkIndexA=link_a, physicsClientId=self._c))

    def _relations(self) -> set[tuple[str, str, str]]:
        """The true relations now (:meth:`sim.taskworld.TaskWorld.ground_truth` caches them per physics step)."""
        rel: set[tuple[str, str, str]] = set(_STATIC_CONTACTS)
        window, arm, ugv, wall = self.window_id, self.arm.body_id, self.ugv.body_id, self.wall_id
        held = self.arm.held_body == window
        if self._near(window, ugv):
            rel.add(("contact", "ugv", "window"))
        if held or self.arm.touching(window) or self._near(window, arm):
            rel.add(("contact", "arm", "window"))
        if self._near(window, wall):
            rel.add(("contact", "wall", "window"))
        if self._near(window, self.physics.floor_id):  # type: ignore[arg-type]
            rel.add(("contact", "floor", "window"))
        if self._near(arm, ugv):
            rel.add(("contact", "arm", "ugv"))
        if self._near(arm, wall):
            rel.add(("contact", "arm", "wall"))
        if self._near(ugv, wall):
            rel.add(("contact", "ugv", "wall"))
        pos, _ = self.window_pose()
        if math.dist(pos[:2], self.task.goal_centre) <= self.task.goal_radius:
            rel.add(("within", "goal_area", "window"))
        if held:
            rel.add(("attached", "arm", "window"))
        if self._latch is not None:
            rel.add(("fixed", "wall", "window"))
        return rel

    def _measure(self) -> dict[str, float]:
        """The monitored variables now (:meth:`sim.taskworld.TaskWorld.variables` caches them per physics step)."""
        speeds = [float(np.linalg.norm(s[6])) for s in p.getLinkStates(
            self.arm.body_id, [3, self.arm.tool_link], computeLinkVelocity=1, physicsClientId=self._c)]
        if self.arm.held_body == self.window_id and self._latch is None:
            # The window on the cup is part of the arm: its fastest corner counts.
            linear, angular = p.getBaseVelocity(self.window_id, physicsClientId=self._c)
            speeds.append(float(np.linalg.norm(linear)) + float(np.linalg.norm(angular)) * float(
                np.linalg.norm(self._half)))
        pos, _ = self.window_pose()
        values = {"ugv_speed": round(self.ugv.speed(), 5), "arm_speed": round(max(speeds), 5),
                  "window_goal_distance": round(math.dist(pos[:2], self.task.goal_centre), 5),
                  "window_target_error": round(self.target_error()[0], 5)}
        return values

    # -- the end ---------------------------------------------------------------------------------------------------
    def outcome(self) -> Outcome:
        if self._failure is not None:
            return self._failure
        details = {"start": [round(v, 4) for v in self.start], "offset": [round(v, 4) for v in self.offset],
                   **self._injected()}
        if self._done_at is not None:
            return Outcome(True, "success", self.time, dict(self.stages), details)
        reason = "timeout" if self.time >= self.task.timeout else "incomplete"
        return Outcome(False, reason, self.time, dict(self.stages), details)
