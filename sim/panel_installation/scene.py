"""The panel-installation scene: wall with slots, worktable with a panel stack, nail gun and nails.

The scene is built once into a :class:`~sim.physics.Physics` world; episodes restore a saved state instead of
rebuilding (docs/sim-stack-notes.md, pitfall 12). Every body is registered with the semantic entity it belongs to
(:attr:`Scene.entity_of`) so that :mod:`sim.panel_installation.semantics` can turn geometry into relations. Nails are
created up front (four per panel), parked far below the floor without collisions; firing one moves it to a panel corner
and, with the panel's first nail, welds the panel to the wall with a fixed constraint, so a nailed panel stays put when
the robot releases it. Nail ids follow the firing order on each panel (``nail_{4 p + k}`` is the k-th nail fired into
panel p), so the states of demonstrations with different corner orders compare equal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from executive.world import Category, Entity
from sim.panel_installation.strategy import NAILS_PER_PANEL
from sim.panel_installation.task import Task
from sim.physics import pybullet as p
from sim.physics import Physics

RELATION_KINDS: dict[str, str] = {"contact": "spatial", "holding": "kinematic", "attached": "kinematic",
                                  "fixed": "kinematic"}
"""The relation types every recording of this world declares."""

_PARK_Z = -5.0
NAIL_HALF = (0.02, 0.004, 0.004)
"""Half extents of a nail body: 4 cm long along the panel's thickness axis (local x), 8 mm square."""
_NAIL_DEPTH = 0.01
"""A fired nail's centre lies this far behind the panel's room-side face: its head stands 1 cm proud of the face
and its point goes through the 2 cm panel 1 cm into the wall, so it touches both."""
_FLAT = p.getQuaternionFromEuler([0.0, -math.pi / 2, math.pi / 2])
"""Panel lying flat on the table: its thickness axis (local x) up, its width (local y) along world x."""

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]


def entities(panels: int) -> list[Entity]:
    """The entity table of a scene with ``panels`` panels (four nails declared per panel)."""
    out = [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot")]
    out += [Entity(f"panel_{i}", Category.MOVABLE, "panel") for i in range(panels)]
    out.append(Entity("nail_gun", Category.MOVABLE, "nail_gun"))
    out += [Entity(f"nail_{i}", Category.MOVABLE, "nail") for i in range(NAILS_PER_PANEL * panels)]
    out += [Entity("table", Category.STATIC, "table"), Entity("wall", Category.STATIC, "wall"),
            Entity("floor", Category.STATIC, "floor")]
    return out


@dataclass
class NailState:
    """Bookkeeping of fired nails (Python-side, reset with the scene)."""

    fired: dict[str, int] = field(default_factory=dict)
    """nail id -> panel index it fixes."""
    per_panel: dict[int, list[str]] = field(default_factory=dict)
    wall_welds: dict[int, int] = field(default_factory=dict)
    """panel index -> constraint id of its panel-wall weld."""


class Scene:
    """The static scene and its movable objects in one physics world.

    Args:
        physics: The world (needs its floor).
        task: The task (geometry, number of panels).
    Attributes:
        panel_ids / nail_ids: Body ids by index. gun_id, wall_id, table_id, floor_id: body ids.
        entity_of: body id -> entity id, for every body with semantics (robot and worker register theirs).
        nails: Fired-nail bookkeeping.
    """

    def __init__(self, physics: Physics, task: Task) -> None:
        if physics.floor_id is None:
            raise ValueError("the scene needs a Physics world created with floor=True")
        self.physics = physics
        self.task = task
        c = self._c = physics.client
        self.floor_id: int = physics.floor_id
        self.entity_of: dict[int, str] = {self.floor_id: "floor"}
        t = task
        wall_half = [t.wall_thickness / 2, t.wall_width / 2, t.wall_height / 2]
        self.wall_id = self._box(wall_half, 0.0, [t.wall_front_x + wall_half[0], 0.0, wall_half[2]],
                                 [0.85, 0.82, 0.75, 1])
        table_half = [(t.table_x[1] - t.table_x[0]) / 2, (t.table_y[1] - t.table_y[0]) / 2, t.table_height / 2]
        self.table_id = self._box(table_half, 0.0, [sum(t.table_x) / 2, sum(t.table_y) / 2, t.table_height / 2],
                                  [0.55, 0.4, 0.25, 1])
        self.entity_of[self.wall_id] = "wall"
        self.entity_of[self.table_id] = "table"
        half = [s / 2 for s in t.panel_size]
        self.panel_ids: list[int] = []
        for i in range(t.panels):
            body = self._box(half, t.panel_mass, [0, 0, 2 + i], [0.9, 0.9, 0.95, 1])
            self.panel_ids.append(body)
            self.entity_of[body] = f"panel_{i}"
        self.gun_id = self._box([s / 2 for s in t.gun_size], t.gun_mass, [0, 0, 1.5], [0.1, 0.3, 0.8, 1])
        self.entity_of[self.gun_id] = "nail_gun"
        self.nail_ids: list[int] = []
        nail_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(NAIL_HALF), physicsClientId=c)
        nail_visual = p.createVisualShape(p.GEOM_BOX, halfExtents=list(NAIL_HALF), rgbaColor=[0.2, 0.2, 0.2, 1],
                                          physicsClientId=c)
        for i in range(NAILS_PER_PANEL * t.panels):
            body = p.createMultiBody(0, nail_shape, nail_visual, basePosition=[0, 0.1 * i, _PARK_Z],
                                     physicsClientId=c)
            p.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=c)
            self.nail_ids.append(body)
            self.entity_of[body] = f"nail_{i}"
        for body in (*self.panel_ids, self.gun_id):
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, lateralFriction=0.8,
                             physicsClientId=c)
        self.nails = NailState()
        self.arrange(np.random.default_rng(0), jitter=False)

    # -- building blocks ------------------------------------------------------------------------------------------
    def _box(self, half: list[float], mass: float, position: list[float], rgba: list[float]) -> int:
        c = self._c
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        return p.createMultiBody(mass, shape, visual, basePosition=position, physicsClientId=c)

    def register(self, body: int, entity: str) -> None:
        """Declare that ``body`` is (part of) ``entity`` (the robot, the worker's body and hands)."""
        self.entity_of[body] = entity

    # -- layout ----------------------------------------------------------------------------------------------------
    def stack_pose(self, level: int, dx: float = 0.0, dy: float = 0.0, dyaw: float = 0.0) -> Pose:
        """Pose of the panel at ``level`` (0 = bottom) of the stack, with optional jitter (m, m, rad)."""
        t = self.task
        z = t.table_height + t.panel_size[0] * (level + 0.5) + 0.0005 * (level + 1)
        orn = p.multiplyTransforms([0, 0, 0], p.getQuaternionFromEuler([0, 0, dyaw]), [0, 0, 0], _FLAT)[1]
        return (t.stack_centre[0] + dx, t.stack_centre[1] + dy, z), tuple(orn)  # type: ignore[return-value]

    def arrange(self, rng: np.random.Generator, jitter: bool = True) -> None:
        """Put the panels on the stack (panel_0 on top: the first to be installed) and the gun on the table,
        drawing the jitter of the task's ``randomness`` ranges when ``jitter``."""
        t, c = self.task, self._c

        def draw(key: str) -> float:
            lo, hi = t.randomness[key]
            return float(rng.uniform(lo, hi)) if jitter else 0.0

        dx, dy, dyaw = draw("stack_xy"), draw("stack_xy"), math.radians(draw("stack_yaw"))
        for i, body in enumerate(self.panel_ids):
            pos, orn = self.stack_pose(t.panels - 1 - i, dx, dy, dyaw)
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        gx, gy = t.gun_position[0] + draw("gun_xy"), t.gun_position[1] + draw("gun_xy")
        gun_orn = p.getQuaternionFromEuler([0, 0, math.radians(t.gun_yaw + draw("gun_yaw"))])
        p.resetBasePositionAndOrientation(self.gun_id, [gx, gy, t.table_height + t.gun_size[2] / 2 + 0.0005],
                                          gun_orn, physicsClientId=c)
        p.resetBaseVelocity(self.gun_id, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        for i, body in enumerate(self.nail_ids):
            p.resetBasePositionAndOrientation(body, [0, 0.1 * i, _PARK_Z], [0, 0, 0, 1], physicsClientId=c)

    def settle(self, seconds: float = 0.5) -> None:
        """Let the dropped-in objects come to rest (used once after building)."""
        self.physics.step(max(1, int(seconds / self.physics.timestep)))

    def clear(self) -> None:
        """Remove the Python-side state of an episode: panel-wall welds and fired nails (before a restore)."""
        for panel, weld in self.nails.wall_welds.items():
            p.removeConstraint(weld, physicsClientId=self._c)
            p.setCollisionFilterPair(self.panel_ids[panel], self.wall_id, -1, -1, 1, physicsClientId=self._c)
        self.nails = NailState()

    # -- slots, corners and nails ----------------------------------------------------------------------------------
    def slot_pose(self, slot: int) -> Pose:
        """Pose of an installed panel's centre in ``slot`` (flat against the wall, identity orientation)."""
        if not 0 <= slot < len(self.task.slots):
            raise ValueError(f"slot {slot} does not exist; slots: 0..{len(self.task.slots) - 1}")
        return self.task.slots[slot], (0.0, 0.0, 0.0, 1.0)

    def pose(self, body: int) -> Pose:
        """Base pose of a body."""
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self._c)
        return tuple(pos), tuple(orn)  # type: ignore[return-value]

    def corner(self, panel: int, corner: str) -> tuple[float, float, float]:
        """World position of a nailing point on the panel's room-side face; corner is ``tl``, ``tr``, ``bl``, ``br``
        (top/bottom, left/right seen from the room: left = +y)."""
        if corner not in ("tl", "tr", "bl", "br"):
            raise ValueError(f"corner must be one of tl, tr, bl, br, got {corner!r}")
        t = self.task
        dy = (t.panel_size[1] / 2 - t.nail_inset) * (1 if corner[1] == "l" else -1)
        dz = (t.panel_size[2] / 2 - t.nail_inset) * (1 if corner[0] == "t" else -1)
        pos, orn = self.pose(self.panel_ids[panel])
        local = [-t.panel_size[0] / 2, dy, dz]
        return tuple(p.multiplyTransforms(pos, orn, local, [0, 0, 0, 1])[0])  # type: ignore[return-value]

    def nail_head(self, nail: str) -> tuple[float, float, float]:
        """World position of the centre of a fired nail's head (its room-side end face)."""
        body = self.nail_ids[int(nail.split("_")[1])]
        pos, orn = self.pose(body)
        return tuple(p.multiplyTransforms(pos, orn, [-NAIL_HALF[0], 0, 0], [0, 0, 0, 1])[0])  # type: ignore[return-value]

    def nails_in(self, panel: int) -> int:
        """Number of nails fired into a panel."""
        return len(self.nails.per_panel.get(panel, []))

    def fire_nail(self, panel: int, corner: str) -> str:
        """Fire the panel's next nail at ``corner``; welds the panel to the wall on its first nail. Returns the
        nail entity id. Raises ValueError when the panel already has all its nails."""
        done = self.nails.per_panel.setdefault(panel, [])
        if len(done) >= NAILS_PER_PANEL:
            raise ValueError(f"panel_{panel} already has {NAILS_PER_PANEL} nails")
        index = NAILS_PER_PANEL * panel + len(done)
        nail_id = f"nail_{index}"
        pos = self.corner(panel, corner)
        _, orn = self.pose(self.panel_ids[panel])
        tip = p.multiplyTransforms(pos, orn, [_NAIL_DEPTH, 0, 0], [0, 0, 0, 1])[0]
        p.resetBasePositionAndOrientation(self.nail_ids[index], tip, orn, physicsClientId=self._c)
        done.append(nail_id)
        self.nails.fired[nail_id] = panel
        if panel not in self.nails.wall_welds:
            self.nails.wall_welds[panel] = self._weld_to_wall(self.panel_ids[panel])
            # Nailed, the panel is part of the wall: the weld holds it, so the solver need not also resolve its
            # resting contact with the wall (semantics still sees the contact: closest points ignore filters).
            p.setCollisionFilterPair(self.panel_ids[panel], self.wall_id, -1, -1, 0, physicsClientId=self._c)
        return nail_id

    def _weld_to_wall(self, body: int) -> int:
        c = self._c
        pos, orn = self.pose(body)
        wall_pos, wall_orn = self.pose(self.wall_id)
        inv = p.invertTransform(wall_pos, wall_orn)
        rel_pos, rel_orn = p.multiplyTransforms(inv[0], inv[1], pos, orn)
        weld = p.createConstraint(self.wall_id, -1, body, -1, p.JOINT_FIXED, [0, 0, 0], parentFramePosition=rel_pos,
                                  childFramePosition=[0, 0, 0], parentFrameOrientation=rel_orn,
                                  childFrameOrientation=[0, 0, 0, 1], physicsClientId=c)
        p.changeConstraint(weld, maxForce=5000.0, physicsClientId=c)
        return weld

    def panel_error(self, panel: int, slot: int) -> tuple[float, float]:
        """Position (m) and angle (deg) error of a panel to a slot."""
        pos, orn = self.pose(self.panel_ids[panel])
        target, target_orn = self.slot_pose(slot)
        dist = float(np.linalg.norm(np.subtract(pos, target)))
        diff = p.getDifferenceQuaternion(orn, target_orn)
        angle = 2 * math.degrees(math.acos(min(1.0, abs(diff[3]))))
        return dist, angle
