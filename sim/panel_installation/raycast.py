"""The ray-cast camera model: which body a camera pixel shows, found by casting its ray instead of rendering.

A pixel of the segmentation render shows the body whose surface its centre's ray meets first. :class:`RayCaster`
casts the same rays (one per chosen pixel, from the camera's eye through the pixel centre out to the far plane) and
finds that first body in two ways combined:

- bodies whose visual shapes (what the render draws) are all boxes, spheres, capsules or cylinders (here every
  body: the wall, table, floor, panels, gun, nails, the worker's body and hands, the robot's links) are intersected
  in closed form. PyBullet's ray test would not do: it tests collision shapes, and bodies that do not collide (the
  worker, whatever its hands carry, the nails) are invisible to it while the render draws them, and a URDF's
  cylinders collide as convex meshes while they are drawn round;
- any other body (a mesh) is found by PyBullet's ``rayTestBatch`` on its collision shapes; its hit counts only
  where it is nearer than every closed-form hit.

Depths are along the view axis (the ray direction has unit component along it), as the render's linear depth is.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sim.panel_installation.task import Camera
from sim.physics import pybullet as p

Frame = tuple[np.ndarray, np.ndarray, np.ndarray]
"""Camera eye, unit view direction, unit up vector (world)."""

_NO_HIT = math.inf


@dataclass(frozen=True)
class _Shape:
    """One visual shape of a body's link: its geometry type, dimensions and frame in the link frame."""

    body: int
    link: int
    geometry: int
    dims: tuple[float, ...]
    local_pos: tuple[float, float, float]
    local_orn: tuple[float, float, float, float]


_CLOSED_FORM = (p.GEOM_BOX, p.GEOM_SPHERE, p.GEOM_CAPSULE, p.GEOM_CYLINDER)


class RayCaster:
    """First-hit ray casting through pixel centres of a camera image.

    Args:
        client: The physics client.
        camera: The camera's resolution, field of view and clipping planes.
    """

    def __init__(self, client: int, camera: Camera) -> None:
        self._c = client
        self.camera = camera
        self._tan_v = math.tan(math.radians(camera.fov) / 2)
        self._tan_h = self._tan_v * camera.width / camera.height
        self._shapes: dict[int, tuple[_Shape, ...] | None] = {}
        self._inertial: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {}
        """body -> the inverse of its base's inertial frame in its base link frame."""

    # -- rays ---------------------------------------------------------------------------------------------------
    def directions(self, frame: Frame, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """World directions (n, 3) of the rays through the centres of pixels (rows, cols), scaled so that their
        component along the view axis is 1 (a point at ray parameter t is at view depth t)."""
        _, forward, up = frame
        right = _cross(forward, up)
        x = (2.0 * (cols + 0.5) / self.camera.width - 1.0) * self._tan_h
        y = (1.0 - 2.0 * (rows + 0.5) / self.camera.height) * self._tan_v
        return forward[None, :] + x[:, None] * right[None, :] + y[:, None] * up[None, :]

    def shapes(self, body: int) -> tuple[_Shape, ...] | None:
        """The visual shapes of ``body`` (what the render draws) when all are boxes, spheres, capsules or
        cylinders (None otherwise: the body is left to PyBullet's ray test of its collision shapes)."""
        if body not in self._shapes:
            data = p.getVisualShapeData(body, physicsClientId=self._c)
            found = tuple(_Shape(body, int(d[1]), int(d[2]), tuple(float(v) for v in d[3]), tuple(d[5]), tuple(d[6]))
                          for d in data)
            self._shapes[body] = found if all(s.geometry in _CLOSED_FORM for s in found) else None
            if -1 in {s.link for s in found}:
                info = p.getDynamicsInfo(body, -1, physicsClientId=self._c)
                self._inertial[body] = p.invertTransform(info[3], info[4])
        return self._shapes[body]

    def first_hits(self, frame: Frame, directions: np.ndarray, bodies: Mapping[int, str]
                   ) -> tuple[list[str | None], np.ndarray]:
        """The entity each ray meets first (None: none before the far plane, or a body without an entity) and
        the view depth of that hit (the far plane when none), among ``bodies`` (body id -> entity) and the
        world's other colliding bodies."""
        eye = frame[0]
        cam = self.camera
        n = len(directions)
        best = np.full(n, _NO_HIT)
        owner = np.full(n, -1, dtype=np.int64)
        by_kind: dict[int, list[tuple[_Shape, Sequence[float], Sequence[float]]]] = {}
        for body in bodies:
            shapes = self.shapes(body)
            if shapes is None:
                continue
            frames = self._link_frames(body, {s.link for s in shapes})
            for shape in shapes:
                pos, orn = frames[shape.link]
                if shape.local_pos != (0.0, 0.0, 0.0) or shape.local_orn != (0.0, 0.0, 0.0, 1.0):
                    pos, orn = p.multiplyTransforms(pos, orn, shape.local_pos, shape.local_orn)
                by_kind.setdefault(shape.geometry, []).append((shape, pos, p.getMatrixFromQuaternion(orn)))
        for geometry, items in by_kind.items():
            t = _intersect(geometry, items, eye, directions)      # (shapes, rays)
            t[(t < cam.near) | (t > cam.far)] = _NO_HIT
            k = t.argmin(axis=0)
            nearest = t[k, np.arange(n)]
            nearer = nearest < best
            best[nearer] = nearest[nearer]
            ids = np.array([s.body for s, _, _ in items], dtype=np.int64)
            owner[nearer] = ids[k[nearer]]
        others = [b for b in bodies if self.shapes(b) is None]
        if others:
            self._ray_test(eye, directions, others, best, owner)
        entities = [bodies.get(int(b)) if b >= 0 else None for b in owner]
        return entities, np.minimum(best, cam.far)

    def _link_frames(self, body: int, links: set[int]) -> dict[int, tuple[tuple[float, ...], tuple[float, ...]]]:
        """World pose of the link frame of each of ``links`` (-1: the base) of ``body`` (visual shapes are placed
        in it)."""
        out: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {}
        if -1 in links:
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self._c)
            inv_pos, inv_orn = self._inertial[body]
            if inv_pos != (0.0, 0.0, 0.0) or inv_orn != (0.0, 0.0, 0.0, 1.0):
                pos, orn = p.multiplyTransforms(pos, orn, inv_pos, inv_orn)
            out[-1] = (pos, orn)
        moving = sorted(links - {-1})
        if moving:
            for link, state in zip(moving, p.getLinkStates(body, moving, physicsClientId=self._c)):
                out[link] = (state[4], state[5])
        return out

    def _ray_test(self, eye: np.ndarray, d: np.ndarray, bodies: list[int], best: np.ndarray,
                  owner: np.ndarray) -> None:
        """Lower ``best``/``owner`` where PyBullet's ray test meets one of ``bodies`` (bodies with shapes other
        than boxes, spheres, capsules and cylinders) nearer. Only the rays that pass through one of their links'
        bounding boxes before their closed-form hit are cast, each up to that hit."""
        cam = self.camera
        reach = np.minimum(best, cam.far)
        boxes = []
        for body in bodies:
            for link in range(-1, p.getNumJoints(body, physicsClientId=self._c)):
                boxes.append(p.getAABB(body, link, physicsClientId=self._c))
        lo = np.array([b[0] for b in boxes])
        hi = np.array([b[1] for b in boxes])
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / np.where(d == 0.0, 1e-300, d)
            t1 = (lo[:, None, :] - eye[None, None, :]) * inv[None, :, :]
            t2 = (hi[:, None, :] - eye[None, None, :]) * inv[None, :, :]
        near = np.minimum(t1, t2).max(axis=2)
        far = np.maximum(t1, t2).min(axis=2)
        crosses = ((near <= far) & (far > 0.0) & (near < reach[None, :])).any(axis=0)
        rays = np.flatnonzero(crosses)
        if not len(rays):
            return
        starts = np.repeat(eye[None, :], len(rays), axis=0)
        ends = eye[None, :] + reach[rays, None] * d[rays]
        wanted = set(bodies)
        for i, hit in zip(rays, p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=self._c)):
            body = int(hit[0])
            if body not in wanted:
                continue
            t = float(hit[2]) * reach[i]
            if cam.near <= t < best[i]:
                best[i] = t
                owner[i] = body


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of two 3-vectors (``np.cross`` costs more for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _intersect(geometry: int, items: list[tuple[_Shape, Sequence[float], Sequence[float]]], eye: np.ndarray,
               d: np.ndarray) -> np.ndarray:
    """Ray parameter (= view depth) of each ray's entry into each shape of one geometry type, (shapes, rays);
    infinity where it misses or the shape is behind (``items``: shape, world position, world rotation matrix as
    nine numbers, row by row)."""
    centres = np.array([pos for _, pos, _ in items])
    rot = np.array([matrix for _, _, matrix in items]).reshape(-1, 3, 3)
    o = ((eye[None, :] - centres)[:, None, :] @ rot)[:, 0, :]     # the eye in each shape's frame (m, 3)
    dl = d[None, :, :] @ rot                                      # the rays in each shape's frame (m, n, 3)
    dims = np.array([s.dims[:3] for s, _, _ in items])
    if geometry == p.GEOM_BOX:
        return _box(o, dl, 0.5 * dims)
    if geometry == p.GEOM_SPHERE:
        return _sphere(o, dl, dims[:, 0])
    half, radius = dims[:, 0] / 2, dims[:, 1]
    if geometry == p.GEOM_CYLINDER:
        return np.minimum(_cylinder_z(o, dl, half, radius), _caps(o, dl, half, radius))
    ends = np.stack([np.zeros_like(half), np.zeros_like(half), half], axis=1)
    return np.minimum(_cylinder_z(o, dl, half, radius),
                      np.minimum(_sphere(o - ends, dl, radius), _sphere(o + ends, dl, radius)))


def _box(o: np.ndarray, d: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Entry into boxes centred at their origins (o: (m, 3), d: (m, n, 3), half extents (m, 3))."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / np.where(d == 0.0, 1e-300, d)
        t1 = (-half[:, None, :] - o[:, None, :]) * inv
        t2 = (half[:, None, :] - o[:, None, :]) * inv
    near = np.minimum(t1, t2).max(axis=2)
    far = np.maximum(t1, t2).min(axis=2)
    return np.where((near <= far) & (near > 0.0), near, _NO_HIT)


def _sphere(o: np.ndarray, d: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Entry into spheres centred at their origins (o: (m, 3) the eye from each centre, d: (m, n, 3))."""
    a = (d * d).sum(axis=2)
    b = 2.0 * (d @ o[:, :, None])[:, :, 0]
    c = ((o * o).sum(axis=1) - radius * radius)[:, None]
    disc = b * b - 4.0 * a * c
    with np.errstate(invalid="ignore"):
        t = (-b - np.sqrt(disc)) / (2.0 * a)
    return np.where((disc >= 0.0) & (t > 0.0), t, _NO_HIT)


def _cylinder_z(o: np.ndarray, d: np.ndarray, half: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Entry through the side of cylinders along z centred at their origins, |z| <= half (ends not included)."""
    a = d[:, :, 0] ** 2 + d[:, :, 1] ** 2
    b = 2.0 * (d[:, :, 0] * o[:, None, 0] + d[:, :, 1] * o[:, None, 1])
    c = (o[:, 0] ** 2 + o[:, 1] ** 2 - radius * radius)[:, None]
    disc = b * b - 4.0 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (-b - np.sqrt(disc)) / (2.0 * a)
    z = o[:, None, 2] + t * d[:, :, 2]
    return np.where((disc >= 0.0) & (a > 0.0) & (t > 0.0) & (np.abs(z) <= half[:, None]), t, _NO_HIT)


def _caps(o: np.ndarray, d: np.ndarray, half: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Entry through the flat ends (z = +-half) of cylinders along z centred at their origins."""
    best = np.full(d.shape[:2], _NO_HIT)
    for sign in (1.0, -1.0):
        with np.errstate(invalid="ignore", divide="ignore"):
            t = (sign * half[:, None] - o[:, None, 2]) / d[:, :, 2]
        x = o[:, None, 0] + t * d[:, :, 0]
        y = o[:, None, 1] + t * d[:, :, 1]
        ok = (t > 0.0) & (x * x + y * y <= (radius * radius)[:, None])
        best = np.minimum(best, np.where(ok, t, _NO_HIT))
    return best
