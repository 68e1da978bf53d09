"""The worker engine: a kinematic body with two hands acting out a strategy (data) with a subject's human variety.

A *strategy* (:mod:`sim.panel_installation.strategy`, ``sim/panel_installation/strategies/*.yaml``) is a step list
interpreted by one small engine, :class:`Worker`: its steps run once per panel, then its ``finally`` steps once;
when the episode reports the current panel dropped (:meth:`Worker.panel_dropped`), the subject's ``on_drop``
variant runs and the program goes on after the handover. A *subject* (:mod:`sim.panel_installation.subject`) is who
performs it: speeds, pauses, hesitations, mistakes, all drawn from ``(index, seed)``.

``Strategy``, ``StrategyError``, ``load_strategy``, ``STRATEGIES``, ``CONDITIONS``, ``Subject`` and
``CORNER_ORDERS`` are re-exported here for code that still imports them from ``sim.panel_installation.worker``; import
them from :mod:`sim.panel_installation.strategy` and :mod:`sim.panel_installation.subject`.

The worker is kinematic (docs/sim-stack-notes.md, pitfall 6): its bodies have no mass and collide with nothing; objects
in a hand are made collision-free too while carried (semantics still sees their contacts, since closest points ignore
filters).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from typing import Any, Protocol

import numpy as np

from sim.panel_installation.scene import NAILS_PER_PANEL, Pose, Scene
from sim.panel_installation.strategy import (CONDITIONS, DROPPED, STRATEGIES, Strategy, StrategyError, fetches,
                                             load_strategy)
from sim.panel_installation.subject import CORNER_ORDERS, Subject
from sim.physics import pybullet as p

__all__ = ["CONDITIONS", "CORNER_ORDERS", "STRATEGIES", "RobotView", "Strategy", "StrategyError", "Subject",
           "Worker", "load_strategy"]

HAND_RADIUS = 0.05
BODY_RADIUS = 0.2
BODY_HEIGHT = 1.7
_REST = {"right": ((0.1, -0.22, 0.85), (0.0, 0.0, 0.0, 1.0)), "left": ((0.1, 0.22, 0.85), (0.0, 0.0, 0.0, 1.0))}
_CARRY_PANEL = (0.28, 0.0, 1.1)
"""Where a carried panel's centre is, in the body frame (upright, its room-side face forward; its lower edge clears
the table top, so turning away from the table does not sweep it through the table)."""
_LOW = 0.95
"""Height (m) at which the gun moves between the hip and the panel: below the robot's arm."""
_CARRY_GUN = {"right": (0.1, -0.36, 0.95), "left": (0.1, 0.36, 0.95)}
_PRESS = 0.1
"""Seconds the nail gun's muzzle rests on the panel around a shot (contact trip: press, fire, lift)."""
_LIFT_PANEL = 0.2
"""How high (m) a panel is lifted off the stack before it is swung upright (clears the table)."""
_FLOOR_LIFT = 0.65
"""Height (m) a panel picked from the floor is lifted to (its centre) before it is swung upright: more than its
half diagonal, so no corner sweeps through the floor."""
_BESIDE = 0.65
"""How far (m) from a dropped panel's centre the worker stands to pick it up."""


class RobotView(Protocol):
    """What the worker sees of the robot."""

    body_id: int
    held_body: int | None

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]: ...

    def joint_velocities(self) -> np.ndarray: ...


def _mul(a: Pose, b: Pose) -> Pose:
    pos, orn = p.multiplyTransforms(a[0], a[1], b[0], b[1])
    return tuple(pos), tuple(orn)  # type: ignore[return-value]


def _inv(a: Pose) -> Pose:
    pos, orn = p.invertTransform(a[0], a[1])
    return tuple(pos), tuple(orn)  # type: ignore[return-value]


def _yaw_q(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


class Worker:
    """A kinematic worker in a scene, acting out a subject's strategy reactively.

    Args:
        scene: The scene (the worker registers its bodies there as entity ``worker``).
        robot: The robot it works with.
    Call :meth:`reset` with a subject, then :meth:`update` once per physics step.
    Attributes:
        bodies: The worker's body ids (body, right hand, left hand). slot: the current panel/slot index.
        finished: True once the whole program ran.  activity: a short label of what it is doing.
    """

    def __init__(self, scene: Scene, robot: RobotView) -> None:
        self.scene = scene
        self.robot = robot
        c = self._c = scene.physics.client
        self.dt = scene.physics.timestep
        body_shape = p.createCollisionShape(p.GEOM_CAPSULE, radius=BODY_RADIUS,
                                            height=BODY_HEIGHT - 2 * BODY_RADIUS, physicsClientId=c)
        body_visual = p.createVisualShape(p.GEOM_CAPSULE, radius=BODY_RADIUS, length=BODY_HEIGHT - 2 * BODY_RADIUS,
                                          rgbaColor=[0.2, 0.6, 0.3, 1], physicsClientId=c)
        hand_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=HAND_RADIUS, physicsClientId=c)
        hand_visual = p.createVisualShape(p.GEOM_SPHERE, radius=HAND_RADIUS, rgbaColor=[0.9, 0.7, 0.5, 1],
                                          physicsClientId=c)
        self.body_id = p.createMultiBody(0, body_shape, body_visual, basePosition=[0, 0, BODY_HEIGHT / 2],
                                         physicsClientId=c)
        self.hand_ids = {h: p.createMultiBody(0, hand_shape, hand_visual, basePosition=[0, 0, 1], physicsClientId=c)
                         for h in ("right", "left")}
        self.bodies: tuple[int, ...] = (self.body_id, self.hand_ids["right"], self.hand_ids["left"])
        for b in self.bodies:
            p.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=c)
            scene.register(b, "worker")
        self._grips: dict[str, tuple[int, int, Pose]] = {}
        self._applied: tuple[Any, ...] | None = None
        self._carried: list[tuple[int, Pose]] = []
        self.subject: Subject | None = None
        self.finished = True
        self.activity = "idle"
        self._program: Iterator[None] | None = None
        self._speed = 0.0
        self.robot_home: Callable[[], bool] = lambda: True
        """Whether the robot is back at its receiving location and configuration (the episode sets it:
        ``wait: robot_back``)."""

    # -- state --------------------------------------------------------------------------------------------------
    def held(self) -> list[int]:
        """Bodies held in a hand now."""
        return [body for body, _, _ in self._grips.values()]

    @property
    def speed(self) -> float:
        """Speed (m/s) of the worker's fastest part over the last step."""
        return self._speed

    def position(self) -> tuple[float, float]:
        """Body position on the floor."""
        return self._x, self._y

    def reset_grips(self) -> None:
        """Open both hands (removes the hand constraints)."""
        for hand in list(self._grips):
            self._release(hand)

    def reset(self, subject: Subject, strategy: Strategy, rng: np.random.Generator) -> None:
        """Start ``subject``'s program from the beginning (drops anything held; the scene must be reset too)."""
        self.reset_grips()
        self.subject = subject
        self.strategy = strategy
        self.rng = rng
        self.slot = 0
        self.finished = False
        self.activity = "starting"
        start = self._place("idle")
        self._x, self._y, self._yaw = start
        self._local: dict[str, Pose] = dict(_REST)
        self._rolled_back = False
        self._mistaken = False
        self._intruded = False
        self._intrusion: Iterator[None] | None = None
        self._pick_pose: dict[str, Pose] = {}
        self._stack_pose: dict[int, Pose] = {}
        """Per panel, where it lay on the stack when first picked (``place: {on: table}``)."""
        self.on_drop = subject.on_drop_variant(list(strategy.on_drop)) if strategy.on_drop else None
        """The name of the ``on_drop`` variant this subject uses (None: the strategy has none)."""
        self._applied = None
        self._carried = []
        self._last_parts = self._apply()
        self._program = self._run()

    def robot_behaviour(self, name: str) -> None:
        """The robot has started behaviour ``name`` (what the worker sees it do); may trigger an intrusion."""
        s = self.subject
        if s is not None and s.intrude_during == name and not self._intruded and self._intrusion is None:
            self._intruded = True
            self._intrusion = self._intrude()

    def panel_dropped(self, how: str) -> None:
        """The current panel fell (``how="fell"``) or was torn from the robot's cup while this worker holds it
        (``"torn"``): the program stops at the next step and, after an intrusion in progress, runs the subject's
        ``on_drop`` variant, then the panel's steps after the handover, the later panels and ``finally``. Nothing
        changes for a strategy without ``on_drop``."""
        if how not in ("fell", "torn"):
            raise ValueError(f"how a panel dropped: 'fell' or 'torn', got {how!r}")
        if self.on_drop is None:
            return
        self.finished = False
        self._program = self._recover()

    def update(self) -> None:
        """Advance the worker by one physics step."""
        if self._intrusion is not None:
            try:
                next(self._intrusion)
            except StopIteration:
                self._intrusion = None
        elif self._program is not None:
            try:
                next(self._program)
            except StopIteration:
                self._program = None
                self.finished = True
                self.activity = "done"
        parts = self._apply()
        if parts is self._last_parts:  # nothing moved
            self._speed = 0.0
        else:
            self._speed = max(math.dist(a, b) for a, b in zip(parts, self._last_parts)) / self.dt
        self._last_parts = parts

    # -- geometry -----------------------------------------------------------------------------------------------
    def _body_pose(self) -> Pose:
        return (self._x, self._y, 0.0), _yaw_q(self._yaw)

    def _hand_world(self, hand: str) -> Pose:
        return _mul(self._body_pose(), self._local[hand])

    def _apply(self) -> list[tuple[float, float, float]]:
        """Put the body, the hands and what they carry where the program says; returns the part positions (body
        on the floor, right hand, left hand). Bodies that did not move are not touched (a waiting worker costs
        nothing); carried objects are set every step (the weld alone would let them sag)."""
        c = self._c
        key = (self._x, self._y, self._yaw, self._local["right"], self._local["left"])
        if key == self._applied:
            for held, pose in self._carried:
                p.resetBasePositionAndOrientation(held, pose[0], pose[1], physicsClientId=c)
                p.resetBaseVelocity(held, [0, 0, 0], [0, 0, 0], physicsClientId=c)
            return self._last_parts
        body_pose = self._body_pose()  # once for the body and both hands
        p.resetBasePositionAndOrientation(self.body_id, [self._x, self._y, BODY_HEIGHT / 2], body_pose[1],
                                          physicsClientId=c)
        self._applied = key
        parts: list[tuple[float, float, float]] = [(self._x, self._y, 0.0)]
        self._carried = []
        for hand, body in self.hand_ids.items():
            pos, orn = _mul(body_pose, self._local[hand])
            parts.append(pos)  # type: ignore[arg-type]
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)
            if hand in self._grips:  # carried objects follow the hand exactly (the weld alone lags)
                held, _, in_hand = self._grips[hand]
                obj = _mul((pos, orn), in_hand)
                self._carried.append((held, obj))
                p.resetBasePositionAndOrientation(held, obj[0], obj[1], physicsClientId=c)
                p.resetBaseVelocity(held, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        return parts

    def _place(self, name: str) -> tuple[float, float, float]:
        places = self.scene.task.places
        if name not in places:
            raise ValueError(f"{self.scene.task.path}: the worker needs place {name!r}; known: {', '.join(places)}")
        x, y, yaw = places[name]
        if name in ("nail", "intrude"):
            y += self.scene.task.slots[min(self.slot, len(self.scene.task.slots) - 1)][1]
        dx, dy = (self.subject.offsets.get(name, (0.0, 0.0)) if self.subject else (0.0, 0.0))
        return x + dx, y + dy, math.radians(yaw)

    # -- program ------------------------------------------------------------------------------------------------
    def _run(self, first_slot: int = 0, first_step: int = 0) -> Iterator[None]:
        """The program from step ``first_step`` of panel ``first_slot`` on."""
        assert self.subject is not None
        for slot in range(first_slot, self.scene.task.panels):
            self.slot = slot
            for step in self.strategy.steps[first_step if slot == first_slot else 0:]:
                yield from self._step(step)
        for step in self.strategy.final:
            yield from self._step(step)

    def _recover(self) -> Iterator[None]:
        """The subject's ``on_drop`` variant for the current panel, then the program after the handover."""
        assert self.on_drop is not None
        variant = self.strategy.on_drop[self.on_drop]
        panel = self.scene.panel_ids[self.slot]
        hands = [step["pick"]["hand"] for step in variant if step.get("pick", {}).get("object") == "panel"]
        for hand in dict.fromkeys(hands):
            if hand in self._grips and self._grips[hand][0] == self.scene.gun_id:  # free the hand the panel needs
                yield from self._walk("gun")
                yield from self._put_back(hand)
        for step in variant:
            if fetches(step) and panel in self.held():
                continue
            yield from self._step(step)
        yield from self._run(self.slot, self.strategy.resume_at)

    def _step(self, step: Mapping[str, Any]) -> Iterator[None]:
        assert self.subject is not None
        (name, arg), = step.items()
        if self.subject.hesitation and self.rng.uniform() < self.subject.hesitation:
            self.activity = "hesitating"
            yield from self._wait_for(float(self.rng.uniform(0.5, 2.0)))
        if name in ("walk", "sidestep"):
            for place in arg if isinstance(arg, list) else [arg]:
                yield from self._walk(place, turn=name == "walk")
        elif name == "pick" and arg["object"] == "panel" and self._off_stack():
            yield from self._pick_dropped(arg["hand"])
        elif name == "pick":
            yield from self._pick(arg["object"], arg["hand"])
            if self.subject.rollback == arg["object"] and not self._rolled_back:
                self._rolled_back = True
                self.activity = f"putting the {arg['object']} back"
                yield from self._wait_for(self.subject.pause)
                yield from self._put_back(arg["hand"])
                yield from self._wait_for(self.subject.pause * 2)
                yield from self._pick(arg["object"], arg["hand"])
        elif name == "present":
            yield from self._present(arg["hand"])
        elif name == "let_go":
            self.activity = "letting go"
            self._release(arg["hand"])
            yield from self._wait_for(0.2)
            yield from self._reach(arg["hand"], _REST[arg["hand"]])
        elif name == "place":
            yield from self._put_back(arg["hand"], self._stack_pose[self.slot] if "on" in arg else None)
        elif name == "wait":
            if arg == "panel_at_slot" and self.subject.stand_close:
                return
            self.activity = f"waiting: {arg}"
            while not self.condition(arg):
                yield
            yield from self._wait_for(self.subject.pause * 0.5)
        elif name == "nail":
            yield from self._nail(int(arg))
        elif name == "pause":
            yield from self._wait_for(float(arg))
        yield from self._wait_for(self.subject.pause * float(self.rng.uniform(0.3, 1.0)))

    def condition(self, name: str) -> bool:
        """Whether a ``wait`` condition holds now (what the worker sees of the robot)."""
        panel = self.scene.panel_ids[self.slot]
        if name == "robot_attached":
            return self.robot.held_body == panel
        if name == "robot_released":
            return self.robot.held_body != panel
        if name == "panel_at_slot":
            return self._robot_at_rest() and self.scene.panel_error(self.slot, self.slot)[0] < 0.02
        if name == "robot_left":  # gone from the panel and at rest
            return self._robot_at_rest() and not p.getClosestPoints(self.robot.body_id, panel, 0.6,
                                                                      physicsClientId=self._c)
        if name == "robot_back":  # back where it receives and at rest: done backing off, not just held still
            return self._robot_at_rest() and self.robot_home()
        raise ValueError(f"unknown condition {name!r}; known: {', '.join(CONDITIONS)}")

    def _robot_at_rest(self) -> bool:
        """Every joint of the robot slower than 0.02 (rad or m per s)."""
        return float(np.max(np.abs(self.robot.joint_velocities()))) < 0.02

    def _intrude(self) -> Iterator[None]:
        """Interrupt the program: into the robot's path, stand, back to where the worker was, resume."""
        assert self.subject is not None
        s = self.subject
        activity = self.activity
        yield from self._wait_for(s.intrude_delay)
        home = (self._x, self._y, self._yaw)
        for place in s.intrude_route:
            yield from self._walk(place)
        self.activity = "standing in the robot's way"
        yield from self._wait_for(s.intrude_for)
        for place in reversed(s.intrude_route[:-1]):
            yield from self._walk(place)
        self.activity = "stepping back"
        yield from self._walk_to(home)
        self.activity = activity

    def _walk_to(self, pose: tuple[float, float, float], turn: bool = True, snap: bool = True) -> Iterator[None]:
        """Turn towards ``pose`` (unless sidestepping), walk there (smooth start and stop), turn to its heading.
        Closer than 5 cm the worker does not walk; ``snap`` then sets the position exactly."""
        assert self.subject is not None
        x, y, yaw = pose
        x0, y0 = self._x, self._y
        dist = math.hypot(x - x0, y - y0)
        if dist > 0.05:
            if turn:
                yield from self._turn(math.atan2(y - y0, x - x0))
            n = max(1, int(dist / self.subject.walk_speed / self.dt))
            for i in range(1, n + 1):
                s = i / n
                s = s * s * (3 - 2 * s)
                self._x, self._y = x0 + (x - x0) * s, y0 + (y - y0) * s
                yield
        if snap:
            self._x, self._y = x, y
        yield from self._turn(yaw)

    def _wait_for(self, seconds: float) -> Iterator[None]:
        for _ in range(int(round(seconds / self.dt))):
            yield

    def _walk(self, place: str, turn: bool = True) -> Iterator[None]:
        """Turn towards the place (unless sidestepping), walk there (smooth start and stop), turn to the place's
        heading."""
        if place == DROPPED:
            self.activity = "walking to the dropped panel"
            yield from self._walk_to(self._beside_dropped(), turn, snap=False)
            return
        self.activity = f"walking to {place}"
        yield from self._walk_to(self._place(place), turn, snap=False)

    def _beside_dropped(self) -> tuple[float, float, float]:
        """Where to stand to pick up the current panel: ``_BESIDE`` from its centre, facing it, on the side away
        from the robot's base (of eight directions, the farthest from the robot that is clear of the wall)."""
        (x, y, _), _ = self.scene.pose(self.scene.panel_ids[self.slot])
        rx, ry, _ = p.getBasePositionAndOrientation(self.robot.body_id, physicsClientId=self._c)[0]
        wall = self.scene.task.wall_front_x - BODY_RADIUS - 0.05
        spots = [(x + _BESIDE * math.cos(a), y + _BESIDE * math.sin(a), a + math.pi)
                 for a in (k * math.pi / 4 for k in range(8))]
        clear = [s for s in spots if s[0] <= wall] or spots
        return max(clear, key=lambda s: math.hypot(s[0] - rx, s[1] - ry))

    def _turn(self, yaw: float) -> Iterator[None]:
        yaw0 = self._yaw
        dyaw = (yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi
        n = int(abs(dyaw) / 3.0 / self.dt)
        for i in range(1, n + 1):
            self._yaw = yaw0 + dyaw * i / n
            yield
        self._yaw = yaw0 + dyaw

    def _reach(self, hand: str, local_target: Pose) -> Iterator[None]:
        """Move a hand (and what it holds) to a pose in the body frame."""
        assert self.subject is not None
        start = self._local[hand]
        dist = float(np.linalg.norm(np.subtract(local_target[0], start[0])))
        n = max(int(0.3 / self.dt), int(dist / self.subject.reach_speed / self.dt))
        for i in range(1, n + 1):
            s = i / n
            s = s * s * (3 - 2 * s)
            pos = tuple(a + (b - a) * s for a, b in zip(start[0], local_target[0]))
            orn = tuple(p.getQuaternionSlerp(start[1], local_target[1], s))
            self._local[hand] = (pos, orn)  # type: ignore[assignment]
            yield

    def _reach_world(self, hand: str, world_target: Pose) -> Iterator[None]:
        yield from self._reach(hand, _mul(_inv(self._body_pose()), world_target))

    def _object_to(self, hand: str, world_target: Pose) -> Iterator[None]:
        """Move the held object of ``hand`` to a world pose."""
        _, _, in_hand = self._grips[hand]
        yield from self._reach_world(hand, _mul(world_target, _inv(in_hand)))

    def _grip(self, hand: str, body: int) -> None:
        c = self._c
        hand_pose = self._hand_world(hand)
        obj_pose = self.scene.pose(body)
        in_hand = _mul(_inv(hand_pose), obj_pose)
        constraint = p.createConstraint(self.hand_ids[hand], -1, body, -1, p.JOINT_FIXED, [0, 0, 0],
                                        parentFramePosition=in_hand[0], childFramePosition=[0, 0, 0],
                                        parentFrameOrientation=in_hand[1], childFrameOrientation=[0, 0, 0, 1],
                                        physicsClientId=c)
        p.changeConstraint(constraint, maxForce=3000.0, physicsClientId=c)
        p.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=c)
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=c)
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c)
        self._grips[hand] = (body, constraint, in_hand)
        self._applied = None  # what the hands carry changed: set everything on the next step

    def _release(self, hand: str) -> None:
        if hand not in self._grips:
            return
        body, constraint, _ = self._grips.pop(hand)
        self._applied = None
        p.removeConstraint(constraint, physicsClientId=self._c)
        p.setCollisionFilterGroupMask(body, -1, 1, -1, physicsClientId=self._c)
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=self._c)
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self._c)

    def _grip_point(self, body: int) -> Pose:
        """Where a hand grips an object (world): a panel on its upper face, the gun behind its rear."""
        t = self.scene.task
        if body == self.scene.gun_id:
            local = (-(t.gun_size[0] / 2 + HAND_RADIUS + 0.001), 0.0, 0.0)
        else:
            local = (t.panel_size[0] / 2 + HAND_RADIUS + 0.001, 0.0, 0.0)
        pose = self.scene.pose(body)
        return _mul(pose, (local, (0.0, 0.0, 0.0, 1.0)))[0], pose[1]

    def _pick(self, what: str, hand: str) -> Iterator[None]:
        self.activity = f"picking the {what}"
        body = self.scene.gun_id if what == "gun" else self.scene.panel_ids[self.slot]
        self._pick_pose[hand] = self.scene.pose(body)
        if what == "panel":
            self._stack_pose.setdefault(self.slot, self._pick_pose[hand])
        grip_pos, grip_orn = self._grip_point(body)
        above = (grip_pos[0], grip_pos[1], grip_pos[2] + 0.15)
        yield from self._reach_world(hand, (above, grip_orn))
        yield from self._reach_world(hand, (grip_pos, grip_orn))
        self._grip(hand, body)
        yield from self._wait_for(0.2)
        lifted = self.scene.pose(body)
        lift = _LIFT_PANEL if what == "panel" else 0.12
        yield from self._object_to(hand, ((lifted[0][0], lifted[0][1], lifted[0][2] + lift), lifted[1]))
        if what == "panel":
            carry = ((_CARRY_PANEL[0], _CARRY_PANEL[1], _CARRY_PANEL[2]), _yaw_q(math.pi))
        else:
            carry = (_CARRY_GUN[hand], (0.0, 0.0, 0.0, 1.0))
        yield from self._object_to(hand, _mul(self._body_pose(), carry))  # type: ignore[arg-type]

    def _off_stack(self) -> bool:
        """The current panel lies elsewhere than where it was first picked from (fell; not on the stack)."""
        stack = self._stack_pose.get(self.slot)
        pos = self.scene.pose(self.scene.panel_ids[self.slot])[0]
        return stack is not None and math.dist(pos, stack[0]) > 0.02

    def _pick_dropped(self, hand: str) -> Iterator[None]:
        """Pick the current panel wherever it lies: grip the centre of the face looking up, lift it clear of the
        floor, bring it upright to the carry pose."""
        self.activity = "picking the panel from the floor"
        body = self.scene.panel_ids[self.slot]
        pose = self.scene.pose(body)
        self._pick_pose[hand] = pose
        normal = p.getMatrixFromQuaternion(pose[1])[6]  # world z of the panel's x axis (its thickness)
        side = 1.0 if normal >= 0 else -1.0
        grip_pos = _mul(pose, ((side * (self.scene.task.panel_size[0] / 2 + HAND_RADIUS + 0.001), 0.0, 0.0),
                               (0.0, 0.0, 0.0, 1.0)))[0]
        yield from self._reach_world(hand, ((grip_pos[0], grip_pos[1], grip_pos[2] + 0.15), pose[1]))
        yield from self._reach_world(hand, (grip_pos, pose[1]))
        self._grip(hand, body)
        yield from self._wait_for(0.2)
        pos, orn = self.scene.pose(body)
        yield from self._object_to(hand, ((pos[0], pos[1], max(pos[2], _FLOOR_LIFT)), orn))
        yield from self._object_to(hand, _mul(self._body_pose(), (_CARRY_PANEL, _yaw_q(math.pi))))

    def _put_back(self, hand: str, at: Pose | None = None) -> Iterator[None]:
        """Put what ``hand`` holds down where it was picked from (or at ``at``) and let go."""
        if hand not in self._grips:
            return
        body = self._grips[hand][0]
        what = "gun" if body == self.scene.gun_id else "panel"
        if at is not None and what != "panel":
            raise RuntimeError("'place: {on: table}' puts a panel on the stack; the hand holds the nail gun")
        self.activity = f"putting the {what} down"
        pos, orn = self._pick_pose[hand] if at is None else at
        lift = _LIFT_PANEL if what == "panel" else 0.12
        yield from self._object_to(hand, ((pos[0], pos[1], pos[2] + lift), orn))
        yield from self._object_to(hand, ((pos[0], pos[1], pos[2] + 0.001), orn))
        self._release(hand)
        yield from self._wait_for(0.2)
        hand_pos, hand_orn = self._hand_world(hand)
        yield from self._reach_world(hand, ((hand_pos[0], hand_pos[1], hand_pos[2] + 0.12), hand_orn))
        yield from self._reach(hand, _REST[hand])

    def _cup_pose_for_panel(self) -> Pose:
        """Where the panel must be to touch the cup (room-side face on the cup face, long edge horizontal)."""
        tool_pos, tool_orn = self.robot.tool_pose()
        t = self.scene.task
        # panel axes in the tool frame: x (thickness) = tool z, y = -tool x, z = -tool y
        m = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
        quat = _matrix_quat(m)
        return _mul((tuple(tool_pos), tuple(tool_orn)), ((0.0, 0.0, t.panel_size[0] / 2 + 0.002), quat))

    def _present(self, hand: str) -> Iterator[None]:
        assert self.subject is not None
        self.activity = "presenting the panel"
        target = self._cup_pose_for_panel()
        near = _mul(target, ((0.12, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
        yield from self._object_to(hand, near)
        if self.subject.mistake and not self._mistaken:
            self._mistaken = True
            yield from self._object_to(hand, target)
            yield from self._wait_for(0.15)
            self.activity = "pulling the panel back"
            yield from self._object_to(hand, near)
            yield from self._wait_for(self.subject.pause + 1.0)
            self.activity = "presenting the panel"
        yield from self._object_to(hand, target)

    def _gun_hand(self) -> str:
        for hand, (body, _, _) in self._grips.items():
            if body == self.scene.gun_id:
                return hand
        raise RuntimeError("the strategy nails without holding the nail gun (add a 'pick: {object: gun}' step)")

    def _nail(self, count: int) -> Iterator[None]:
        assert self.subject is not None
        hand = self._gun_hand()
        t = self.scene.task
        done = self.scene.nails_in(self.slot)
        order = [c for c in self.subject.corner_order]
        panel_orn = self.scene.pose(self.scene.panel_ids[self.slot])[1]
        for k in range(done, min(NAILS_PER_PANEL, done + count)):
            corner = order[k]
            self.activity = f"nailing corner {corner}"
            point = self.scene.corner(self.slot, corner)
            on = _mul((point, panel_orn), ((-(t.gun_size[0] / 2 + 0.002), 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
            back = _mul(on, ((-0.12, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
            if k == done:  # from the hip: below the robot's arm first, then up to the corner
                yield from self._object_to(hand, ((back[0][0], back[0][1], _LOW), back[1]))
            yield from self._object_to(hand, back)
            yield from self._object_to(hand, on)
            yield from self._wait_for(_PRESS / 2)  # a nail gun touches the panel for a fraction of a second
            self.scene.fire_nail(self.slot, corner)
            yield from self._wait_for(_PRESS / 2)
            yield from self._object_to(hand, back)
        yield from self._object_to(hand, ((back[0][0], back[0][1], _LOW), back[1]))
        yield from self._object_to(hand, _mul(self._body_pose(), (_CARRY_GUN[hand], (0.0, 0.0, 0.0, 1.0))))


def _matrix_quat(m: np.ndarray) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation matrix."""
    w = math.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
    return (x, y, z, w)
