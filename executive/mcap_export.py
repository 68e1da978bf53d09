"""A run log as an MCAP file typed for ROS 2: every record a message of a ROS 2 type, on simulated time.

::

    summary = export_mcap("out/run.jsonl", "out/run.mcap")    # wrc export-run out/run.jsonl --format mcap -o ...

The file uses MCAP's ``ros2`` profile (CDR messages, ``ros2msg`` schemas in the concatenated format rosbag2
writes), so Foxglove opens it as it is and ``mcap_ros2.decoder.DecoderFactory`` decodes every channel. The
definitions are shipped beside this module (``executive/msg/PACKAGE/NAME.msg``): the standard ones it uses
(``tf2_msgs/TFMessage``, ``sensor_msgs/Image``, ``sensor_msgs/JointState``, ...) and the project's ``wrc_msgs``.

Channels (``docs/ros2.md`` has the table; ``ROBOT``/``AGENT`` prefixes only in a log of several robots):

* ``/tf`` (``tf2_msgs/msg/TFMessage``), one message per ``poses`` record: ``world`` -> each body, ``world`` ->
  ``ROBOT/LINK`` for each link, ``world`` -> ``ROBOT/camera`` (the camera's optical frame: x right, y down, z along
  the view). A frame that never moves (given on the first ``poses`` record and never changed) goes once on
  ``/tf_static`` instead. A ``poses`` record may hold only what changed; every ``/tf`` message holds every moving
  frame. A log without ``poses`` records has neither.
* ``[/ROBOT]/joint_states`` (``sensor_msgs/msg/JointState``) from the ``poses`` records' ``joints``: every joint of
  the robot in each message.
* ``[/ROBOT]/camera/image`` (``sensor_msgs/msg/Image``, the ``mono8`` label image, frame ``ROBOT/camera``) and
  ``[/ROBOT]/camera/labels`` (``wrc_msgs/msg/ImageLabels``: what each pixel value means) from ``image`` records,
  with ``[/ROBOT]/camera/camera_info`` (``sensor_msgs/msg/CameraInfo``, from the ``scene`` record's camera model)
  when the log has one.
* per tick: ``[/AGENT]/tree`` (``wrc_msgs/msg/BehaviourTree``), ``[/AGENT]/decision`` (``wrc_msgs/msg/Decision``),
  ``[/AGENT]/observation`` (``wrc_msgs/msg/Observation``), ``[/AGENT]/variables``
  (``wrc_msgs/msg/MonitoredVariables``: the monitored variables and the guards).
* ``[/AGENT]/events`` (``wrc_msgs/msg/Event``) and ``/outcome`` (``wrc_msgs/msg/Outcome``); the events and the
  outcome also as text on ``/rosout`` (``rcl_interfaces/msg/Log``, the logger named after the robot), which
  Foxglove's Log panel lists.

``/scene`` (``visualization_msgs/msg/MarkerArray``) draws the ``scene`` record's boxes, cylinders and capsules in
their bodies' frames, once (a URDF robot is its links' frames). The header record is the file's metadata ``runlog``
and the ``scene`` record its metadata ``scene`` (each field's value as JSON text). Other records (the oracle's
summary) are left out.

The whole run log is read and checked before anything is written; a problem raises :class:`McapExportError`, one
line naming the file, the line and the field. The MCAP is written to a temporary file beside the output and moved
into place only when complete, so a failed export leaves any existing output as it was.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import os
import re
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.problems import FileProblems, Problems
from executive.runlog import RunLog, read_runlog

MSG_DIR = Path(__file__).with_name("msg")
"""The shipped message definitions: ``MSG_DIR/PACKAGE/NAME.msg``."""
WORLD = "world"
"""The fixed frame every transform is given in."""
PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
                        "uint32", "int64", "uint64", "string", "wstring"})
"""The ROS 2 field types that are no message."""
STATUS_CODES = {"INVALID": 1, "RUNNING": 2, "SUCCESS": 3, "FAILURE": 4}
"""py_trees status -> the ``wrc_msgs/Behaviour`` (and ``py_trees_ros_interfaces/Behaviour``) constant."""
ENCODINGS = {"mono8": 1}
"""Image encodings the export takes -> bytes per pixel."""
POSE = "[x, y, z, qx, qy, qz, qw] (7 finite numbers, a non-zero quaternion)"
SHAPES = {"box": ("hx", "hy", "hz"), "cylinder": ("r", "h"), "capsule": ("r", "h")}
"""The scene record's shapes drawn as markers, and their dimensions: half extents; radius and length (a capsule's
length between its end spheres' centres)."""

TF = "tf2_msgs/msg/TFMessage"
JOINT_STATE = "sensor_msgs/msg/JointState"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
LABELS = "wrc_msgs/msg/ImageLabels"
TREE = "wrc_msgs/msg/BehaviourTree"
DECISION = "wrc_msgs/msg/Decision"
OBSERVATION = "wrc_msgs/msg/Observation"
VARIABLES = "wrc_msgs/msg/MonitoredVariables"
EVENT = "wrc_msgs/msg/Event"
OUTCOME = "wrc_msgs/msg/Outcome"
LOG = "rcl_interfaces/msg/Log"
MARKERS = "visualization_msgs/msg/MarkerArray"
CUBE, SPHERE, CYLINDER = 1, 2, 3
"""``visualization_msgs/Marker`` types."""
WARNINGS = frozenset({"skill_failed", "skill_halted", "guard_false", "skill_abandoned", "unguarded", "safety_hold",
                      "safety_abandon", "takeover"})
"""Events written on ``/rosout`` at level WARN; ``fault`` and ``gave_up`` are ERROR, the others INFO."""
LEVELS = {"info": 20, "warn": 30, "error": 40}
"""``rcl_interfaces/Log`` levels."""


class McapExportError(ValueError):
    """A run log that cannot be exported, or an output that cannot be written: one line, ``FILE:LINE: field: ...``
    for the first problem (and how many more there are)."""


# --------------------------------------------------------------------------------------------- definitions


def _msg_file(name: str) -> Path:
    package, _, message = name.replace("/msg/", "/").partition("/")
    return MSG_DIR / package / f"{message}.msg"


def _dependencies(package: str, text: str) -> list[str]:
    """The message types ``text`` (a ``.msg`` of ``package``) uses, as ``PACKAGE/NAME``, in order (constants and
    defaults are of primitive types, so only a field's type can name a message)."""
    found: list[str] = []
    for raw in text.splitlines():
        words = raw.split("#", 1)[0].split()
        if len(words) < 2:
            continue
        base = re.sub(r"(<=\d+)?(\[[^\]]*\])?$", "", words[0])
        if base in PRIMITIVES:
            continue
        qualified = base if "/" in base else f"{package}/{base}"
        if qualified not in found:
            found.append(qualified)
    return found


def message_definition(name: str) -> str:
    """The concatenated ROS 2 definition of the message ``name`` (``PACKAGE/msg/NAME``), as MCAP's ``ros2msg``
    schema encoding takes it (as rosbag2 writes it): its own ``.msg``, then a line of ``=`` and ``MSG: PACKAGE/NAME``
    before each message it uses, directly or not. Raises ``FileNotFoundError`` for a message not shipped."""
    top = name.replace("/msg/", "/")
    order: list[str] = []
    texts: dict[str, str] = {}
    pending = [top]
    while pending:
        current = pending.pop(0)
        if current in texts:
            continue
        path = _msg_file(current)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no definition of the message {current} shipped")
        texts[current] = path.read_text(encoding="utf-8")
        order.append(current)
        pending.extend(_dependencies(current.split("/")[0], texts[current]))
    parts = [texts[top].rstrip()]
    for dep in order[1:]:
        parts.append("=" * 80 + f"\nMSG: {dep}\n" + texts[dep].rstrip())
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------------------------------------------ reading


@dataclass
class _Records:
    """The run log's records beside what :func:`read_runlog` parses, checked, keyed by line number."""

    raw: dict[int, dict[str, Any]] = field(default_factory=dict)
    poses: list[tuple[int, float, dict[str, Any]]] = field(default_factory=list)
    images: list[tuple[int, float, dict[str, Any]]] = field(default_factory=list)
    scene: dict[str, Any] | None = None


def _lines(path: str) -> Iterator[tuple[int, dict[str, Any]]]:
    """Every line that is a JSON object, with its number (read_runlog has reported the others)."""
    with open(path, encoding="utf-8") as handle:
        for number, text in enumerate(handle, 1):
            try:
                rec = json.loads(text)
            except ValueError:
                continue
            if isinstance(rec, dict):
                yield number, rec


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_pose(value: Any, line: int, where: str, problems: Problems) -> bool:
    if (isinstance(value, list) and len(value) == 7 and all(_finite(v) for v in value)
            and any(v != 0 for v in value[3:])):
        return True
    problems.add(line, where, POSE, value)
    return False


def _check_poses(rec: Mapping[str, Any], line: int, problems: Problems) -> None:
    for key in ("bodies", "cameras"):
        value = rec.get(key, {})
        if not isinstance(value, dict):
            problems.add(line, key, f"an object {{name: {POSE}}}", value)
            continue
        for name, pose in value.items():
            _check_pose(pose, line, f"{key}.{name}", problems)
    for key, inner in (("links", f"{{LINK: {POSE}}}"), ("joints", "{JOINT: position (a finite number)}")):
        value = rec.get(key, {})
        if not isinstance(value, dict):
            problems.add(line, key, f"an object {{ROBOT: {inner}}}", value)
            continue
        for robot, items in value.items():
            if not isinstance(items, dict):
                problems.add(line, f"{key}.{robot}", f"an object {inner}", items)
                continue
            for name, item in items.items():
                if key == "links":
                    _check_pose(item, line, f"links.{robot}.{name}", problems)
                elif not _finite(item):
                    problems.add(line, f"joints.{robot}.{name}", "a joint position (a finite number)", item)


def _check_image(rec: Mapping[str, Any], line: int, problems: Problems) -> bytes | None:
    n = len(problems)
    if not isinstance(rec.get("camera"), str) or not rec.get("camera"):
        problems.add(line, "camera", "the robot whose camera it is (a name)", rec.get("camera"))
    for key in ("width", "height"):
        value = rec.get(key)
        if not (isinstance(value, int) and not isinstance(value, bool) and value > 0):
            problems.add(line, key, "a positive whole number of pixels", value)
    encoding = rec.get("encoding")
    if encoding not in ENCODINGS:
        problems.add(line, "encoding", " or ".join(f'"{e}"' for e in ENCODINGS), encoding)
    labels = rec.get("labels")
    if not (isinstance(labels, list) and all(isinstance(x, str) for x in labels)):
        problems.add(line, "labels", 'a list of entity names (the first "", nothing)', labels)
    data: bytes | None = None
    try:
        data = base64.b64decode(rec.get("data") or "", validate=True)
    except (binascii.Error, TypeError, ValueError):
        problems.add(line, "data", "the pixels in base64", rec.get("data"))
    if len(problems) > n or data is None:
        return None
    size = rec["width"] * rec["height"] * ENCODINGS[encoding]
    if len(data) != size:
        problems.note(line, f"data: expected {size} bytes ({rec['width']} x {rec['height']} {encoding}), found "
                            f"{len(data)}")
        return None
    if data and max(data) >= len(labels):
        problems.note(line, f"data: a pixel value {max(data)} has no label; expected values below "
                            f"{len(labels)} (the number of labels)")
        return None
    return data


def _read_records(path: str, problems: Problems) -> _Records:
    records = _Records()
    for line, rec in _lines(path):
        records.raw[line] = rec
        kind = rec.get("kind")
        if kind not in ("poses", "image", "scene"):
            continue
        t = rec.get("t", 0.0)
        if not (_finite(t) and t >= 0):
            problems.add(line, "t", "a simulated time in seconds (a number >= 0)", t)
            continue
        if kind == "poses":
            n = len(problems)
            _check_poses(rec, line, problems)
            if len(problems) == n:
                records.poses.append((line, float(t), rec))
        elif kind == "image":
            data = _check_image(rec, line, problems)
            if data is not None:
                records.images.append((line, float(t), {**rec, "data": data}))
        elif records.scene is not None:
            problems.note(line, "kind: a second scene record; expected one")
        elif _check_scene(rec, line, problems):
            records.scene = rec
    return records


def _check_shape(description: Any, line: int, where: str, problems: Problems) -> None:
    """A body's description in the scene record: the shapes :data:`SHAPES` names are checked (the others, a URDF
    among them, are drawn by no marker)."""
    if not isinstance(description, dict):
        problems.add(line, where, 'an object {"box": [hx, hy, hz]} | {"cylinder": [r, h]} | ..., "rgba"', description)
        return
    for shape, expected in SHAPES.items():
        dims = description.get(shape)
        if dims is None:
            continue
        if not (isinstance(dims, list) and len(dims) == len(expected) and all(_finite(d) and d >= 0 for d in dims)):
            problems.add(line, f"{where}.{shape}", f"[{', '.join(expected)}] (numbers >= 0, metres)", dims)
    rgba = description.get("rgba", [1, 1, 1, 1])
    if not (isinstance(rgba, list) and len(rgba) == 4 and all(_finite(c) and 0 <= c <= 1 for c in rgba)):
        problems.add(line, f"{where}.rgba", "[r, g, b, a] (numbers from 0 to 1)", rgba)


def _check_scene(rec: Mapping[str, Any], line: int, problems: Problems) -> bool:
    n = len(problems)
    if not isinstance(rec.get("bodies", {}), dict):
        problems.add(line, "bodies", "an object {ENTITY: description}", rec.get("bodies"))
    cameras = rec.get("camera", {})
    if not isinstance(cameras, dict):
        problems.add(line, "camera", "an object {ROBOT: {fov, width, height, near, far}}", cameras)
        return False
    bodies = rec.get("bodies", {})
    for entity, description in (bodies.items() if isinstance(bodies, dict) else ()):
        _check_shape(description, line, f"bodies.{entity}", problems)
    for robot, model in cameras.items():
        fov = model.get("fov") if isinstance(model, dict) else None
        if not (_finite(fov) and 0 < fov < 180):
            problems.add(line, f"camera.{robot}.fov", "the vertical field of view in degrees (0 < fov < 180)", fov)
    return len(problems) == n


def _first_problem(problems: Sequence[str]) -> McapExportError:
    more = f" (and {len(problems) - 1} more problem(s))" if len(problems) > 1 else ""
    return McapExportError(f"{problems[0]}{more}")


# ------------------------------------------------------------------------------------------------ messages


def _nanoseconds(t: float) -> int:
    return round(t * 1e9)


def _header(t: float, frame: str = "") -> dict[str, Any]:
    ns = _nanoseconds(t)
    return {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}, "frame_id": frame}


def _transform(t: float, child: str, pose: Sequence[float]) -> dict[str, Any]:
    x, y, z, qx, qy, qz, qw = (float(v) for v in pose)
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    return {"header": _header(t, WORLD), "child_frame_id": child,
            "transform": {"translation": {"x": x, "y": y, "z": z},
                          "rotation": {"x": qx / norm, "y": qy / norm, "z": qz / norm, "w": qw / norm}}}


def _frames(rec: Mapping[str, Any]) -> dict[str, list[float]]:
    """Frame -> pose of one ``poses`` record: bodies by name, links as ``ROBOT/LINK``, cameras as ``ROBOT/camera``."""
    frames: dict[str, list[float]] = dict(rec.get("bodies", {}))
    for robot, links in rec.get("links", {}).items():
        for link, pose in links.items():
            frames[f"{robot}/{link}"] = pose
    for robot, pose in rec.get("cameras", {}).items():
        frames[f"{robot}/camera"] = pose
    return frames


def _fields(rec: Mapping[str, Any], known: Sequence[str]) -> list[dict[str, str]]:
    return [{"key": k, "value": v if isinstance(v, str) else json.dumps(v, sort_keys=True)}
            for k, v in rec.items() if k not in known]


@dataclass(frozen=True)
class Channel:
    """One channel of an exported file: its topic, message type and number of messages."""

    topic: str
    schema: str
    messages: int


@dataclass(frozen=True)
class Exported:
    """What :func:`export_mcap` wrote."""

    path: Path
    channels: tuple[Channel, ...]
    warnings: tuple[str, ...] = ()
    """What the run log reader warned of (a truncated last line: an interrupted run)."""

    @property
    def messages(self) -> int:
        return sum(c.messages for c in self.channels)


class _Out:
    """The messages to write, gathered before the file is opened: (log time, topic, schema, message)."""

    def __init__(self) -> None:
        self.items: list[tuple[int, int, str, str, dict[str, Any]]] = []

    def add(self, t: float, topic: str, schema: str, message: dict[str, Any]) -> None:
        self.items.append((_nanoseconds(t), len(self.items), topic, schema, message))


def _prefix(name: str | None, several: bool) -> str:
    return f"/{name}" if several and name else ""


def _add_poses(out: _Out, poses: list[tuple[int, float, dict[str, Any]]], several: bool) -> None:
    """``/tf_static``, ``/tf`` and the joint states of the ``poses`` records, which may hold only what changed since
    the record before (a frame or joint absent is as it was): each message holds the whole state then."""
    frames = [_frames(rec) for _, _, rec in poses]
    first = frames[0] if frames else {}
    static = {name for name, pose in first.items() if all(f.get(name, pose) == pose for f in frames)}
    if static:
        t0 = poses[0][1]
        out.add(t0, "/tf_static", TF, {"transforms": [_transform(t0, n, first[n]) for n in sorted(static)]})
    state: dict[str, list[float]] = {}
    joints: dict[str, dict[str, float]] = {}
    for (_, t, rec), by_frame in zip(poses, frames):
        state.update((name, pose) for name, pose in by_frame.items() if name not in static)
        if state:
            out.add(t, "/tf", TF, {"transforms": [_transform(t, n, p) for n, p in state.items()]})
        for robot, changed in rec.get("joints", {}).items():
            joints.setdefault(robot, {}).update(changed)
        for robot, positions in joints.items():
            out.add(t, f"{_prefix(robot, several)}/joint_states", JOINT_STATE,
                    {"header": _header(t), "name": list(positions),
                     "position": [float(q) for q in positions.values()], "velocity": [], "effort": []})


def _camera_info(t: float, frame: str, width: int, height: int, fov: float) -> dict[str, Any]:
    """The pinhole model of a camera of vertical field of view ``fov`` (degrees) and square pixels, as PyBullet
    renders (``computeProjectionMatrixFOV``), centred, without distortion."""
    f = (height / 2) / math.tan(math.radians(fov) / 2)
    cx, cy = width / 2, height / 2
    return {"header": _header(t, frame), "height": height, "width": width, "distortion_model": "plumb_bob",
            "d": [0.0] * 5, "k": [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [f, 0.0, cx, 0.0, 0.0, f, cy, 0.0, 0.0, 0.0, 1.0, 0.0], "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


def _marker(t: float, entity: str, index: int, kind: int, scale: Sequence[float], z: float,
            rgba: Sequence[float]) -> dict[str, Any]:
    r, g, b, a = (float(c) for c in rgba)
    return {"header": _header(t, entity), "ns": entity, "id": index, "type": kind, "action": 0,
            "pose": {"position": {"x": 0.0, "y": 0.0, "z": z},
                     "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "scale": dict(zip("xyz", (float(v) for v in scale))), "color": {"r": r, "g": g, "b": b, "a": a},
            "lifetime": {"sec": 0, "nanosec": 0}, "frame_locked": True, "points": [], "colors": [], "text": "",
            "mesh_resource": "", "mesh_use_embedded_materials": False}


def _add_scene(out: _Out, scene: Mapping[str, Any] | None) -> None:
    """``/scene``: each body's box, cylinder or capsule (a cylinder and two spheres) as markers in its frame."""
    if scene is None:
        return
    t = float(scene.get("t", 0.0))
    markers: list[dict[str, Any]] = []
    for entity, description in scene.get("bodies", {}).items():
        rgba = description.get("rgba", [1, 1, 1, 1])
        if "box" in description:
            markers.append(_marker(t, entity, 0, CUBE, [2 * h for h in description["box"]], 0.0, rgba))
        for shape in ("cylinder", "capsule"):
            if shape not in description:
                continue
            r, h = description[shape]
            if h > 0:
                markers.append(_marker(t, entity, 0, CYLINDER, [2 * r, 2 * r, h], 0.0, rgba))
            if shape == "capsule":
                ends = (h / 2, -h / 2) if h > 0 else (0.0,)
                markers.extend(_marker(t, entity, i + 1, SPHERE, [2 * r] * 3, z, rgba) for i, z in enumerate(ends))
    if markers:
        out.add(t, "/scene", MARKERS, {"markers": markers})


def _add_images(out: _Out, images: list[tuple[int, float, dict[str, Any]]], scene: Mapping[str, Any] | None,
                several: bool) -> None:
    models = (scene or {}).get("camera", {})
    for _, t, rec in images:
        robot = rec["camera"]
        frame = f"{robot}/camera"
        base = f"{_prefix(robot, several)}/camera"
        out.add(t, f"{base}/image", IMAGE,
                {"header": _header(t, frame), "height": rec["height"], "width": rec["width"],
                 "encoding": rec["encoding"], "is_bigendian": 0, "step": rec["width"] * ENCODINGS[rec["encoding"]],
                 "data": rec["data"]})
        out.add(t, f"{base}/labels", LABELS, {"header": _header(t, frame), "labels": list(rec["labels"])})
        if robot in models:
            out.add(t, f"{base}/camera_info", CAMERA_INFO,
                    _camera_info(t, frame, rec["width"], rec["height"], float(models[robot]["fov"])))


def _add_ticks(out: _Out, log: RunLog, raw: Mapping[int, dict[str, Any]], several: bool) -> None:
    previous: dict[str | None, Mapping[str, str]] = {}
    for tick in log.ticks:
        base = _prefix(tick.agent, several)
        rec = raw.get(tick.line, {})
        changed = previous.get(tick.agent) != tick.statuses
        previous[tick.agent] = tick.statuses
        header = _header(tick.t)
        out.add(tick.t, f"{base}/tree", TREE, {
            "header": header, "changed": changed, "active": tick.active or "", "feedback": tick.feedback or "",
            "behaviours": [{"name": name, "status": STATUS_CODES[status], "is_active": status != "INVALID"}
                           for name, status in tick.statuses.items()]})
        operator = rec.get("operator")
        out.add(tick.t, f"{base}/decision", DECISION, {
            "header": header, "static_candidates": list(tick.static), "dynamic_candidates": list(tick.dynamic),
            "decision": tick.decision, "note": tick.note or "", "active": tick.active or "",
            "operator": operator if isinstance(operator, str) else ""})
        out.add(tick.t, f"{base}/observation", OBSERVATION, {
            "header": header, "entities": list(tick.observed), "worker": tick.worker or "",
            "relations": [{"type": r, "a": a, "b": b} for r, a, b in tick.relations]})
        variables = rec.get("variables", {})
        out.add(tick.t, f"{base}/variables", VARIABLES, {
            "header": header,
            "variables": [{"name": k, "value": float(v)} for k, v in
                          (variables.items() if isinstance(variables, dict) else ()) if _finite(v)],
            "guards": [{"name": k, "value": v} for k, v in tick.guards.items()]})


def _add_events(out: _Out, log: RunLog, raw: Mapping[int, dict[str, Any]], several: bool) -> None:
    for event in log.events:
        out.add(event.t, f"{_prefix(event.agent, several)}/events", EVENT, {
            "header": _header(event.t), "event": event.event, "behaviour": event.behaviour or "",
            "detail": event.detail,
            "fields": _fields(raw.get(event.line, {}), ("kind", "t", "event", "behaviour", "detail", "agent"))})
        level = ("error" if event.event in ("fault", "gave_up") else "warn" if event.event in WARNINGS
                 else "info")
        text = " ".join(x for x in (event.event, event.behaviour) if x) + (f": {event.detail}" if event.detail
                                                                            else "")
        out.add(event.t, "/rosout", LOG, _log(event.t, level, event.agent or "executive", text))
    if log.outcome is not None:
        o = log.outcome
        out.add(o.t, "/outcome", OUTCOME, {"header": _header(o.t), "success": o.success, "reason": o.reason,
                                           "fields": _fields(o.extra, ())})
        out.add(o.t, "/rosout", LOG, _log(o.t, "info" if o.success else "error", "outcome",
                                          f"{'success' if o.success else 'failure'}: {o.reason}"))


def _log(t: float, level: str, name: str, text: str) -> dict[str, Any]:
    return {"stamp": _header(t)["stamp"], "level": LEVELS[level], "name": name, "msg": text, "file": "",
            "function": "", "line": 0}


def _metadata(rec: Mapping[str, Any], known: Sequence[str]) -> dict[str, str]:
    return {item["key"]: item["value"] for item in _fields(rec, known)}


# ------------------------------------------------------------------------------------------------ writing


def _target(output: str | os.PathLike[str], runlog: str) -> Path:
    target = Path(output)
    if target.suffix != ".mcap":
        raise McapExportError(f"{target}: output: expected a file name ending in .mcap, found {target.suffix!r}")
    if not target.parent.is_dir():
        raise McapExportError(f"{target}: output: no folder {target.parent}; expected an existing folder")
    if target.is_dir():
        raise McapExportError(f"{target}: output: a folder; expected a file name")
    if target.exists() and target.resolve() == Path(runlog).resolve():
        raise McapExportError(f"{target}: output: the run log itself; expected another file")
    return target


def _mode(target: Path) -> int:
    """The permissions the output gets: an existing output's, else a new file's (``0o666`` less the umask; the
    temporary file it is written to has ``0o600``)."""
    if target.exists():
        return target.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def export_mcap(runlog: str | os.PathLike[str], output: str | os.PathLike[str]) -> Exported:
    """Write the run log ``runlog`` as the MCAP file ``output`` (ROS 2 profile); see the module's docstring.

    Raises :class:`McapExportError` (one line) for a run log with problems or an output that cannot be written,
    ``FileNotFoundError`` for a missing run log; the output is then as it was."""
    from mcap_ros2.writer import Writer  # noqa: PLC0415 - the [viz] extra, needed only here

    source = str(runlog)
    target = _target(output, source)
    try:
        log = read_runlog(source)
    except FileProblems as err:
        raise _first_problem(err.problems) from err
    problems = Problems(source)
    records = _read_records(source, problems)
    if problems.items:
        raise _first_problem(problems.items)
    several = bool(log.agents())
    out = _Out()
    _add_poses(out, records.poses, several)
    _add_scene(out, records.scene)
    _add_images(out, records.images, records.scene, several)
    _add_ticks(out, log, records.raw, several)
    _add_events(out, log, records.raw, several)
    out.items.sort(key=lambda item: (item[0], item[1]))
    header_line = min(records.raw) if records.raw else None
    handle = tempfile.NamedTemporaryFile(dir=target.parent, prefix=f".{target.name}.", suffix=".part",
                                         delete=False)
    counts: dict[tuple[str, str], int] = {}
    try:
        with handle:
            writer = Writer(handle)
            schemas = {name: writer.register_msgdef(name, message_definition(name))
                       for name in dict.fromkeys(item[3] for item in out.items)}
            if header_line is not None:
                writer.add_metadata("runlog", _metadata(records.raw[header_line], ("kind",)))
            if records.scene is not None:
                writer.add_metadata("scene", _metadata(records.scene, ("kind",)))
            for log_time, _, topic, schema, message in out.items:
                writer.write_message(topic, schemas[schema], message, log_time=log_time, publish_time=log_time,
                                     sequence=counts.get((topic, schema), 0))
                counts[(topic, schema)] = counts.get((topic, schema), 0) + 1
            writer.finish()
        os.chmod(handle.name, _mode(target))
        os.replace(handle.name, target)
    except BaseException:
        Path(handle.name).unlink(missing_ok=True)
        raise
    return Exported(target, tuple(Channel(topic, schema, n) for (topic, schema), n in counts.items()),
                    tuple(log.warnings))
