"""The robot's perception (paper section 4.2): a tool camera plus the suction force sensor.

The camera rides on the tool (offset and pitch from the task's ``camera`` section: on a mast above and behind
the cup, looking down onto the panel it holds and over it). In ``segmentation`` mode it renders a small
TinyRenderer segmentation image and sees the bodies whose id appears in it (occlusion included;
docs/sim-stack-notes.md, pitfall 13); ``raycast`` mode casts the rays of sample pixels of the same image instead
of rendering it (:mod:`sim.panel_installation.raycast`; occlusion included, see :meth:`Perception.raycast_visible`);
``frustum`` mode tests the entities' bounding boxes against the view frustum (cheaper, no occlusion).

Nail heads (8 mm) are smaller than a pixel of the 64x48 proxy render, which stands in for a real camera of much
higher resolution. A fired nail is therefore seen when its head projects inside the image and the rendered depth
at that pixel is not nearer than the head (nothing in front of it: the same render, so occlusion by the gun, the
worker or the robot's arm counts).
Of the ground truth, the robot perceives the spatial relations among the entities it sees and, from the force
sensor, ``attached`` robot→panel; every other kinematic relation is undetectable. The robot itself is always
"observed" (it knows its own body). Optional seeded noise drops true relations and adds false contacts.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from executive.world import Relation
from sim.panel_installation.raycast import RayCaster
from sim.panel_installation.scene import Scene
from sim.panel_installation.task import Camera
from sim.physics import pybullet as p


_HEAD_MARGIN = 0.015
"""A nail head is hidden when the rendered surface at its pixel is this much (m) nearer than the head."""


@dataclass(frozen=True)
class CameraView:
    """What the robot perceives at one instant: the entities in view and the relations sensed among them (the
    matcher's ``executive.observation.Observation`` is built from it)."""

    entities: frozenset[str]
    relations: frozenset[Relation]


@dataclass(frozen=True)
class Noise:
    """Perception errors: each perceived relation is missed with probability ``miss``; with probability
    ``false`` per observation a contact between two seen, untouching entities is reported."""

    miss: float = 0.0
    false: float = 0.0

    def __post_init__(self) -> None:
        for name in ("miss", "false"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"noise rate {name!r} must be within [0, 1], got {value}")


SAMPLES = 6
"""The ``raycast`` mode's samples per body: a grid of at most this many rows and columns of pixels."""

_CORNER_PICK = np.array(list(itertools.product((0, 1), repeat=3)))
"""The eight corners of a bounding box (lo, hi): which bound each axis takes (corner i's bits, x first)."""
_AXES = np.arange(3)
_EDGE_I, _EDGE_J = (np.array(v) for v in zip(*((i, i | bit) for i in range(8) for bit in (1, 2, 4) if not i & bit)))
"""The twelve edges of a box as pairs of indices of its corners."""


def _spread(lo: int, hi: int) -> list[int]:
    """At most ``SAMPLES`` integers spread evenly over [lo, hi], both ends included."""
    if hi - lo + 1 <= SAMPLES:
        return list(range(lo, hi + 1))
    return sorted({lo + round(k * (hi - lo) / (SAMPLES - 1)) for k in range(SAMPLES)})


MODES = ("segmentation", "frustum", "raycast")
"""The camera models (see the module)."""


class Perception:
    """The robot's tool camera and force sensor.

    Args:
        scene: The scene (``entity_of`` maps bodies to entities).
        robot: The robot (``tool_pose()``, ``suction_holding()``, ``held_body``).
        camera: Camera parameters; ``mode`` overrides ``camera.mode``.
        noise: Perception errors; ``rng`` draws them (seed it for repeatable runs).
    """

    def __init__(self, scene: Scene, robot: object, camera: Camera, *, mode: str | None = None,
                 noise: Noise | None = None, rng: np.random.Generator | None = None) -> None:
        self.scene = scene
        self.robot = robot
        self.camera = camera
        self.mode = mode or camera.mode
        if self.mode not in MODES:
            raise ValueError(f"perception mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        self.noise = noise or Noise()
        self.rng = rng or np.random.default_rng(0)
        self._c = scene.physics.client
        self._aspect = camera.width / camera.height
        self._projection = p.computeProjectionMatrixFOV(camera.fov, self._aspect, camera.near, camera.far,
                                                        physicsClientId=self._c)
        self.rays = RayCaster(self._c, camera)

    # -- camera -------------------------------------------------------------------------------------------------
    def camera_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Camera eye, unit view direction and unit up vector in the world."""
        tool_pos, tool_orn = self.robot.tool_pose()  # type: ignore[attr-defined]
        rot = np.array(p.getMatrixFromQuaternion(list(tool_orn))).reshape(3, 3)
        eye = np.asarray(tool_pos) + rot @ np.asarray(self.camera.offset)
        pitch = math.radians(self.camera.pitch)
        forward = math.cos(pitch) * rot[:, 2] + math.sin(pitch) * rot[:, 1]
        up = -(math.cos(pitch) * rot[:, 1] - math.sin(pitch) * rot[:, 2])
        return eye, forward / np.linalg.norm(forward), up / np.linalg.norm(up)

    def view_matrix(self) -> list[float]:
        eye, forward, up = self.camera_frame()
        return list(p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(),
                                        physicsClientId=self._c))

    def render(self, width: int | None = None, height: int | None = None,
               segmentation: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """RGB image (h, w, 3) uint8 and, when asked, the body-id segmentation mask (h, w) of the camera view."""
        w, h = width or self.camera.width, height or self.camera.height
        projection = self._projection if (w, h) == (self.camera.width, self.camera.height) else \
            p.computeProjectionMatrixFOV(self.camera.fov, w / h, self.camera.near, self.camera.far,
                                         physicsClientId=self._c)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgb, _, seg = p.getCameraImage(w, h, self.view_matrix(), projection, shadow=0,
                                             renderer=p.ER_TINY_RENDERER, flags=flags, physicsClientId=self._c)
        image = np.asarray(rgb, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        mask = np.asarray(seg, dtype=np.int64).reshape(h, w) if segmentation else None
        return image, mask

    def capture(self, frame: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The segmentation mask (h, w) and the linear depth (h, w, metres along the view axis) of the camera
        image (one render)."""
        cam = self.camera
        w, h = cam.width, cam.height
        eye, forward, up = frame or self.camera_frame()
        view = p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(), physicsClientId=self._c)
        _, _, _, depth, seg = p.getCameraImage(w, h, view, self._projection, shadow=0,
                                               renderer=p.ER_TINY_RENDERER,
                                               physicsClientId=self._c)
        mask = np.asarray(seg, dtype=np.int64).reshape(h, w)
        d = np.asarray(depth, dtype=np.float64).reshape(h, w)
        linear = cam.far * cam.near / (cam.far - (cam.far - cam.near) * d)
        return mask, linear

    def project(self, point: Iterable[float],
                frame: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> tuple[int, int, float] | None:
        """Pixel (row, column) and view depth (m) of a world point, or None outside the view (``frame``: a
        :meth:`camera_frame` already computed for this instant)."""
        eye, forward, up = frame or self.camera_frame()
        f, u = forward.tolist(), up.tolist()
        right = (f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0])
        rel = [a - b for a, b in zip(point, eye.tolist())]
        depth = rel[0] * f[0] + rel[1] * f[1] + rel[2] * f[2]
        cam = self.camera
        if not cam.near < depth < cam.far:
            return None
        tan_v = math.tan(math.radians(cam.fov) / 2)
        x = (rel[0] * right[0] + rel[1] * right[1] + rel[2] * right[2]) / (depth * tan_v * self._aspect)
        y = (rel[0] * u[0] + rel[1] * u[1] + rel[2] * u[2]) / (depth * tan_v)
        if abs(x) >= 1.0 or abs(y) >= 1.0:
            return None
        col = min(cam.width - 1, int((x + 1) / 2 * cam.width))
        row = min(cam.height - 1, int((1 - y) / 2 * cam.height))
        return row, col, depth

    def fired_nails(self) -> list[str]:
        """Nails that are in the world (fired), in id order."""
        return sorted(self.scene.nails.fired, key=lambda n: int(n.split("_")[1]))

    def visible_entities(self) -> set[str]:
        """Entities in the camera's view (by the selected mode); fired nails by their heads (see the module)."""
        entity_of = self.scene.entity_of
        if self.mode == "segmentation":
            frame = self.camera_frame()
            mask, depth = self.capture(frame)
            ids = np.unique(mask)
            seen = {entity_of[int(b)] for b in ids if int(b) in entity_of}
            for nail in self.fired_nails():
                if nail in seen:
                    continue
                pix = self.project(self.scene.nail_head(nail), frame)
                if pix is not None and depth[pix[0], pix[1]] >= pix[2] - _HEAD_MARGIN:
                    seen.add(nail)
            return seen
        if self.mode == "raycast":
            return self.raycast_visible()
        return self._frustum()

    def raycast_visible(self) -> set[str]:
        """Entities in view by casting the rays of sample pixels of the camera image (``raycast`` mode; it reads
        the world and changes nothing in it, so it can run beside the render): an entity is seen when the ray of
        one of its sample pixels meets it first; a fired nail, as in the render, when the first hit on the ray of
        its head's pixel is not nearer than the head by more than the margin."""
        frame = self.camera_frame()
        scene = self.scene
        fired = self.fired_nails()
        parked = frozenset(b for i, b in enumerate(scene.nail_ids) if f"nail_{i}" not in scene.nails.fired)
        heads: list[tuple[str, int, int, float]] = []
        for nail in fired:
            pix = self.project(scene.nail_head(nail), frame)
            if pix is not None:
                heads.append((nail, *pix))
        bodies = {b: e for b, e in scene.entity_of.items() if b not in parked}
        rows, cols = self.sample_pixels(frame, {b: e for b, e in bodies.items() if e != "robot"})
        rows = np.concatenate([rows, np.array([h[1] for h in heads], dtype=np.int64)])
        cols = np.concatenate([cols, np.array([h[2] for h in heads], dtype=np.int64)])
        hits, depth = self.rays.first_hits(frame, self.rays.directions(frame, rows, cols), bodies)
        seen = {e for e in hits if e is not None}
        first_head = len(rows) - len(heads)
        for k, (nail, _, _, head_depth) in enumerate(heads):
            if depth[first_head + k] >= head_depth - _HEAD_MARGIN:
                seen.add(nail)
        return seen

    def sample_pixels(self, frame: tuple[np.ndarray, np.ndarray, np.ndarray],
                      bodies: dict[int, str]) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of the pixels whose rays the ``raycast`` mode casts to see ``bodies``: each body's
        bounding box, clipped by the near plane, projects onto a rectangle of pixels; its samples are a grid of at
        most ``SAMPLES`` x ``SAMPLES`` pixels spread evenly over that rectangle (every pixel of a smaller one)."""
        cam = self.camera
        eye, forward, up = frame
        right = np.array([forward[1] * up[2] - forward[2] * up[1], forward[2] * up[0] - forward[0] * up[2],
                          forward[0] * up[1] - forward[1] * up[0]])
        tan_v = math.tan(math.radians(cam.fov) / 2)
        if not bodies:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        boxes = np.array([p.getAABB(b, -1, physicsClientId=self._c) for b in bodies])   # (k, 2, 3)
        corners = boxes[:, _CORNER_PICK, _AXES] - eye                                      # (k, 8, 3)
        depth = corners @ forward
        front = depth > cam.near
        i, j = _EDGE_I, _EDGE_J
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (cam.near * (1 + 1e-6) - depth[:, i]) / (depth[:, j] - depth[:, i])
            crossing = corners[:, i] + s[:, :, None] * (corners[:, j] - corners[:, i])       # (k, 12, 3)
        keep = np.concatenate([front, front[:, i] != front[:, j]], axis=1)
        points = np.where(keep[:, :, None], np.concatenate([corners, crossing], axis=1), forward)
        pdepth = points @ forward
        x = (points @ right) / (pdepth * tan_v * self._aspect)
        y = (points @ up) / (pdepth * tan_v)
        x_lo, x_hi = np.where(keep, x, np.inf).min(axis=1), np.where(keep, x, -np.inf).max(axis=1)
        y_lo, y_hi = np.where(keep, y, np.inf).min(axis=1), np.where(keep, y, -np.inf).max(axis=1)
        shown = front.any(axis=1) & ~(depth >= cam.far).all(axis=1) & (x_hi >= -1) & (x_lo <= 1) & (y_hi >= -1) & \
            (y_lo <= 1)
        w, h = cam.width, cam.height
        c0 = np.clip(np.floor((x_lo + 1) / 2 * w), 0, w - 1)
        c1 = np.clip(np.floor((x_hi + 1) / 2 * w), 0, w - 1)
        r0 = np.clip(np.floor((1 - y_hi) / 2 * h), 0, h - 1)
        r1 = np.clip(np.floor((1 - y_lo) / 2 * h), 0, h - 1)
        picked: set[int] = set()
        for k in np.flatnonzero(shown).tolist():
            rows = _spread(int(r0[k]), int(r1[k]))
            cols = _spread(int(c0[k]), int(c1[k]))
            picked.update(r * w + c for r in rows for c in cols)
        flat = np.array(sorted(picked), dtype=np.int64)
        return flat // w, flat % w

    def _frustum(self) -> set[str]:
        eye, forward, up = self.camera_frame()
        right = np.cross(forward, up)
        tan_v = math.tan(math.radians(self.camera.fov) / 2)
        tan_h = tan_v * self._aspect
        seen: set[str] = set()
        parked = {f"nail_{i}" for i in range(len(self.scene.nail_ids))} - set(self.scene.nails.fired)
        for body, entity in self.scene.entity_of.items():
            if entity in seen or entity in parked:
                continue
            lo, hi = p.getAABB(body, -1, physicsClientId=self._c)
            corners = np.array(list(itertools.product(*zip(lo, hi))) + [np.add(lo, hi) / 2])
            rel = corners - eye
            depth = rel @ forward
            ok = (depth > self.camera.near) & (depth < self.camera.far)
            ok &= np.abs(rel @ right) <= tan_h * depth
            ok &= np.abs(rel @ up) <= tan_v * depth
            if ok.any():
                seen.add(entity)
        return seen

    # -- observation --------------------------------------------------------------------------------------------
    def observe(self, ground_truth: Iterable[Relation], kinds: dict[str, str]) -> CameraView:
        """The robot's observation of a ground-truth relation set (``kinds``: relation type -> spatial/kinematic)."""
        seen = self.visible_entities()
        seen.add("robot")
        held = getattr(self.robot, "held_body", None)
        relations: set[Relation] = set()
        if self.robot.suction_holding() and held in self.scene.entity_of:  # type: ignore[attr-defined]
            entity = self.scene.entity_of[held]
            seen.add(entity)
            relations.add(("attached", "robot", entity))
        for rel in ground_truth:
            if kinds.get(rel[0]) == "spatial" and rel[1] in seen and rel[2] in seen:
                relations.add(rel)
        if self.noise.miss:
            relations = {r for r in sorted(relations) if self.rng.uniform() >= self.noise.miss}
        if self.noise.false and self.rng.uniform() < self.noise.false:
            touching = {(a, b) for _, a, b in relations}
            free = [(a, b) for a, b in itertools.combinations(sorted(seen), 2) if (a, b) not in touching]
            if free:
                a, b = free[int(self.rng.integers(len(free)))]
                relations.add(("contact", a, b))
        return CameraView(frozenset(seen), frozenset(relations))
