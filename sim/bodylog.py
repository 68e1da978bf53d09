"""What a replay of a simulated run needs, as run-log records (``wrc run --log-poses``; implied by ``--rerun``): the
``scene`` (each body's shape once), its ``poses`` at the tick rate and the camera's ``image`` at the camera rate
(the records' fields: ``executive.runlog``). Reads any PyBullet world; a task names its bodies, robots and cameras.

An entity is a body, or one visual shape of a body with several (``NAME/I``); a body whose name another body already
has is ``NAME_K``. A robot loaded from a URDF is one entity described by its URDF, its links' frames in ``links``
and its joints in ``joints``. A ``poses`` record holds every pose on the first record and afterwards only those that
changed (by the rounding: 0.1 mm, 1e-5 of a quaternion component): a pose absent from a record is as it was.
A camera's pose is its optical frame: x right, y down, z along the view (as ROS ``sensor_msgs/Image`` and Rerun's
``Pinhole`` take it).
"""

from __future__ import annotations

import base64
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from sim.physics import pybullet as p

Pose = list[float]
_SHAPES = {p.GEOM_BOX: "box", p.GEOM_CYLINDER: "cylinder", p.GEOM_CAPSULE: "capsule", p.GEOM_SPHERE: "sphere"}


class Camera(Protocol):
    """A robot's camera as the records need it (``sim.panel_installation.perception.Perception`` is one)."""

    camera: Any
    """Its model: ``fov`` (vertical, degrees), ``width``, ``height``, ``near``, ``far``."""

    def camera_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eye, unit view direction and unit up vector in the world."""

    def capture(self) -> tuple[np.ndarray, np.ndarray]:
        """The body-id segmentation mask (h, w) and the depth of one render."""


def _quaternion(m: np.ndarray) -> list[float]:
    """x, y, z, w of a rotation matrix."""
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    return [float(x) for x in q]


def _pose(position: Sequence[float], orientation: Sequence[float]) -> Pose:
    return [round(float(x), 4) for x in position] + [round(float(x), 5) for x in orientation]


@dataclass(frozen=True)
class _Shape:
    entity: str
    body: int
    local: tuple[Sequence[float], Sequence[float]]
    """The shape's frame in the body's base (inertial) frame."""
    description: dict[str, Any]


class BodyLog:
    """The ``scene``, ``poses`` and ``image`` records of a PyBullet world.

    Args:
        client: The physics client.
        names: Body id -> entity name (bodies not named are ``body_ID``).
        robots: Agent name -> (body id, URDF path) of each robot.
        cameras: Agent name -> its camera.
    """

    def __init__(self, client: int, names: Mapping[int, str], robots: Mapping[str, tuple[int, str | Path]],
                 cameras: Mapping[str, Camera] | None = None) -> None:
        self.client = client
        self.robots = {agent: (body, str(urdf)) for agent, (body, urdf) in robots.items()}
        self.cameras = dict(cameras or {})
        robot_bodies = {body: agent for agent, (body, _) in self.robots.items()}
        self.label_of: dict[int, str] = {}
        """Body id -> the entity its pixels are labelled with in an image."""
        self.shapes: list[_Shape] = []
        used: dict[str, int] = {}
        for index in range(p.getNumBodies(physicsClientId=client)):
            body = p.getBodyUniqueId(index, physicsClientId=client)
            if body in robot_bodies:
                self.label_of[body] = robot_bodies[body]
                continue
            base = names.get(body, f"body_{body}")
            name = base if base not in used else f"{base}_{used[base]}"
            used[base] = used.get(base, 0) + 1
            self.label_of[body] = names.get(body, name)
            shapes = [s for s in p.getVisualShapeData(body, physicsClientId=client) if s[1] == -1
                      and s[2] in _SHAPES]
            for i, shape in enumerate(shapes):
                entity = name if len(shapes) == 1 else f"{name}/{i}"
                self.shapes.append(_Shape(entity, body, (shape[5], shape[6]), self._describe(shape)))
        self._last: dict[str, dict[str, Any]] = {}

    @staticmethod
    def _describe(shape: Sequence[Any]) -> dict[str, Any]:
        kind, dims, rgba = _SHAPES[shape[2]], shape[3], [round(float(x), 3) for x in shape[7]]
        if kind == "box":
            return {"box": [round(float(d) / 2, 5) for d in dims], "rgba": rgba}
        if kind == "sphere":
            return {"capsule": [round(float(dims[0]), 5), 0.0], "rgba": rgba}
        return {kind: [round(float(dims[1]), 5), round(float(dims[0]), 5)], "rgba": rgba}

    # -- records -----------------------------------------------------------------------------------------------
    def scene(self, t: float = 0.0) -> dict[str, Any]:
        """The ``scene`` record: every entity's static description, every camera's model."""
        bodies: dict[str, Any] = {shape.entity: shape.description for shape in self.shapes}
        for agent, (_, urdf) in self.robots.items():
            bodies[agent] = {"urdf": urdf}
        cameras = {agent: {"fov": float(c.camera.fov), "width": int(c.camera.width), "height": int(c.camera.height),
                           "near": float(c.camera.near), "far": float(c.camera.far)}
                   for agent, c in self.cameras.items()}
        return {"kind": "scene", "t": round(t, 4), "bodies": bodies, "camera": cameras}

    def poses(self, t: float) -> dict[str, Any]:
        """The ``poses`` record now: the poses (and joint positions) that changed since the last one."""
        c = self.client
        bodies: dict[str, Pose] = {}
        for shape in self.shapes:
            position, orientation = p.getBasePositionAndOrientation(shape.body, physicsClientId=c)
            world = p.multiplyTransforms(position, orientation, *shape.local)
            bodies[shape.entity] = _pose(*world)
        links: dict[str, dict[str, Pose]] = {}
        joints: dict[str, dict[str, float]] = {}
        for agent, (body, _) in self.robots.items():
            position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=c)
            bodies[agent] = _pose(position, orientation)
            inertial = p.getDynamicsInfo(body, -1, physicsClientId=c)[3:5]
            inverse = p.invertTransform(*inertial)
            named = {p.getBodyInfo(body, physicsClientId=c)[0].decode(): _pose(
                *p.multiplyTransforms(position, orientation, *inverse))}
            moving: dict[str, float] = {}
            for j in range(p.getNumJoints(body, physicsClientId=c)):
                info = p.getJointInfo(body, j, physicsClientId=c)
                state = p.getLinkState(body, j, computeForwardKinematics=True, physicsClientId=c)
                named[info[12].decode()] = _pose(state[4], state[5])
                if info[2] != p.JOINT_FIXED:
                    moving[info[1].decode()] = round(float(p.getJointState(body, j, physicsClientId=c)[0]), 5)
            links[agent] = named
            joints[agent] = moving
        cameras: dict[str, Pose] = {}
        for agent, camera in self.cameras.items():
            eye, forward, up = camera.camera_frame()
            right = np.cross(forward, up)
            cameras[agent] = _pose(eye, _quaternion(np.column_stack([right, -np.asarray(up), forward])))
        record = {"kind": "poses", "t": round(t, 4), "bodies": self._changed("bodies", bodies),
                  "links": {a: self._changed(f"links/{a}", v) for a, v in links.items()},
                  "joints": {a: self._changed(f"joints/{a}", v) for a, v in joints.items()},
                  "cameras": self._changed("cameras", cameras)}
        return record

    def _changed(self, key: str, values: Mapping[str, Any]) -> dict[str, Any]:
        last = self._last.setdefault(key, {})
        out = {name: value for name, value in values.items() if last.get(name) != value}
        last.update(out)
        return out

    def image(self, t: float, agent: str) -> dict[str, Any]:
        """The ``image`` record of ``agent``'s camera now (one render): each pixel the index of its entity in
        ``labels`` (0: nothing)."""
        mask, _ = self.cameras[agent].capture()
        height, width = mask.shape
        found, inverse = np.unique(mask, return_inverse=True)
        labels = [""]
        index: list[int] = []
        for body in (int(b) for b in found):
            label = self.label_of.get(body, f"body_{body}") if body >= 0 else ""
            if label not in labels:
                labels.append(label)
            index.append(labels.index(label))
        pixels = np.asarray(index, dtype=np.uint8)[inverse.reshape(-1)].reshape(height, width)
        return {"kind": "image", "t": round(t, 4), "camera": agent, "width": int(width), "height": int(height),
                "encoding": "mono8", "labels": labels, "data": base64.b64encode(pixels.tobytes()).decode("ascii")}


class PoseLogger:
    """Writes a world's ``scene`` record at once, then its ``poses`` every time it is called (a runtime's
    ``on_tick``: the tick rate) and each camera's ``image`` at ``camera_hz`` (except while ``blind(t)``)."""

    def __init__(self, bodies: BodyLog, write: Any, clock: Any, *, camera_hz: float = 10.0,
                 blind: Any = None) -> None:
        self.bodies = bodies
        self.write = write
        self.clock = clock
        self.period = 1.0 / camera_hz
        self.blind = blind
        self._next_image = 0.0
        write(bodies.scene(clock()))

    def __call__(self, *_: Any) -> None:
        t = float(self.clock())
        self.write(self.bodies.poses(t))
        if t >= self._next_image and not (self.blind is not None and self.blind(t)):
            for agent in self.bodies.cameras:
                self.write(self.bodies.image(t, agent))
            self._next_image = t + self.period


class RecordingFeed:
    """Feeds a live viewer (``executive.rerun_view.RerunView``) a demonstration recording as it is written (a
    ``RecordingWriter``'s ``sink``): before each frame, the world's poses (and camera images) through the
    :class:`PoseLogger` that ``poses_of(write)`` makes at the first frame, when the world is reset; then the record."""

    def __init__(self, viewer: Any, poses_of: Any) -> None:
        self.viewer = viewer
        self.poses_of = poses_of
        self._poses: PoseLogger | None = None

    def __call__(self, record: Any) -> None:
        if record.get("kind") == "frame":
            if self._poses is None:
                self._poses = self.poses_of(self.viewer.add)
            self._poses()
        self.viewer.add_recording(record)
