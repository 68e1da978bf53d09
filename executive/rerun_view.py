"""The Rerun viewer of a run: every run-log record (:mod:`executive.runlog`) logged to a Rerun recording, one record
at a time, live (the simulator tees each record it writes) or from a finished run log (``wrc viz run RUN.jsonl
--rerun FILE.rrd``). Needs the ``[viz]`` extra (``rerun-sdk``).

Two timelines: ``sim_time`` (the record's ``t``, seconds) and ``tick`` (the count of tree ticks: one per tick
time, shared by the robots of a team). Entity paths (``ROBOT`` is the robot's agent name, ``robot`` in a
single-robot run)::

    world/ENTITY                      the scene's bodies (boxes, cylinders, capsules) at their poses
    world/ROBOT/LINK/visual_I         the robot's links, from its URDF's visual geometry, at the links' poses
    world/cameras/ROBOT               the camera: its pose, a Pinhole (the frustum) and the segmentation image
    world/separation/ROBOT            the protective separation distance S_p around the robot and its load (a
                                      cylinder), green while the separation guard holds, red when it is false
    tree/ROBOT                        the behaviour tree as a graph, each node coloured by its status at the tick
    status/ROBOT                      decision, active behaviour, note, feedback, worker, observed relations
    events/ROBOT, decisions/ROBOT     events (started, halted, resumed, ...) and decision changes, as text logs
    plots/separation/ROBOT/NAME       separation distance against protective_distance (S_p); plots/speed,
                                      plots/stopping, plots/nails, plots/other likewise; plots/guards/ROBOT/GUARD
                                      (1 true, 0 false)
    outcome                           how the run ended

:func:`blueprint` lays the views out: the 3D scene beside the tree and the camera image, the plots and the text
logs below.
"""

from __future__ import annotations

import base64
import math
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from executive.picture import STATUS_COLOURS

SINGLE = "robot"
"""The agent name of a single-robot run's records (they carry no ``agent``)."""
GUARD_HOLDS = (60, 180, 75, 255)
GUARD_FALSE = (220, 40, 40, 255)
GUARD_UNKNOWN = (150, 150, 150, 255)
PLOT_GROUPS = (("stopping", ("stop",)), ("separation", ("distance", "separation")), ("speed", ("speed",)),
               ("nails", ("nail",)))
"""Plot group -> the words a monitored variable's name contains to be drawn in it (the first group matching wins;
other variables go to ``plots/other``)."""
SEPARATION_GUARD = "separation"
"""The guard that colours the protective-separation shape."""
PROTECTIVE_DISTANCE = "protective_distance"
"""The monitored variable that is S_p (m)."""
EVENT_LEVELS = {"skill_failed": "WARN", "guard_false": "WARN", "fault": "ERROR", "gave_up": "ERROR",
                "abandoned": "WARN", "takeover": "WARN"}
"""Text-log level of an event (others are INFO)."""
GROUND = 10.0
"""m: a box with a half extent beyond this is the ground, not drawn (it would frame the 3D view's first look)."""
BATCH_SECONDS = 0.5
"""Wall-clock seconds the recording gathers what is logged before sending it on (one chunk per entity per batch:
a live run's recording stays small)."""
Pose = Sequence[float]


def _rgb(hex_colour: str) -> tuple[int, int, int, int]:
    value = hex_colour.lstrip("#")
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16), 255


def _rgba(values: Sequence[float] | None, default: tuple[int, int, int, int] = (180, 180, 180, 255)
          ) -> tuple[int, int, int, int]:
    if not values or len(values) != 4:
        return default
    r, g, b, a = (int(round(255 * max(0.0, min(1.0, float(v))))) for v in values)
    return r, g, b, a


def plot_group(name: str) -> str:
    """The plot a monitored variable is drawn in (:data:`PLOT_GROUPS`)."""
    lower = name.lower()
    for group, words in PLOT_GROUPS:
        if any(w in lower for w in words):
            return group
    return "other"


# --------------------------------------------------------------------------------------------------- URDF


@dataclass(frozen=True)
class Visual:
    """One visual element of a URDF link: its shape (``box`` sizes, ``cylinder`` [radius, length], ``sphere``
    [radius], ``mesh`` file), its origin in the link frame, its colour."""

    kind: str
    size: tuple[float, ...]
    origin: tuple[float, ...]
    """x, y, z, qx, qy, qz, qw."""
    rgba: tuple[int, int, int, int]
    mesh: Path | None = None


def _quaternion_rpy(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def _floats(text: str | None, n: int, default: float = 0.0) -> tuple[float, ...]:
    values = [float(x) for x in (text or "").split()]
    return tuple(values) if len(values) == n else (default,) * n


def urdf_visuals(path: str | Path) -> dict[str, list[Visual]]:
    """Link name -> its visual elements, read from a URDF file (materials by name or inline; meshes resolved
    beside the file)."""
    urdf = Path(path)
    root = ET.parse(urdf).getroot()
    materials: dict[str, tuple[int, int, int, int]] = {}
    for material in root.iter("material"):
        colour = material.find("color")
        if material.get("name") and colour is not None:
            materials[material.get("name", "")] = _rgba(_floats(colour.get("rgba"), 4, 0.7))
    links: dict[str, list[Visual]] = {}
    for link in root.findall("link"):
        visuals: list[Visual] = []
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3)
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3)
            material = visual.find("material")
            rgba = (180, 180, 180, 255)
            if material is not None:
                colour = material.find("color")
                rgba = (_rgba(_floats(colour.get("rgba"), 4, 0.7)) if colour is not None
                        else materials.get(material.get("name", ""), rgba))
            geometry = visual.find("geometry")
            shape = list(geometry) if geometry is not None else []
            if not shape:
                continue
            g = shape[0]
            pose = (*xyz, *_quaternion_rpy(*rpy))
            if g.tag == "box":
                visuals.append(Visual("box", _floats(g.get("size"), 3), pose, rgba))
            elif g.tag == "cylinder":
                visuals.append(Visual("cylinder", (float(g.get("radius", 0)), float(g.get("length", 0))), pose, rgba))
            elif g.tag == "sphere":
                visuals.append(Visual("sphere", (float(g.get("radius", 0)),), pose, rgba))
            elif g.tag == "mesh":
                name = g.get("filename", "")
                mesh = (urdf.parent / name.split("://", 1)[-1].split("/", 1)[-1]) if "://" in name \
                    else urdf.parent / name
                scale = _floats(g.get("scale"), 3, 1.0)
                visuals.append(Visual("mesh", scale, pose, rgba, mesh))
        links[link.get("name", "")] = visuals
    return links


# --------------------------------------------------------------------------------------------------- tree


@dataclass(frozen=True)
class TreeGraph:
    """A behaviour tree as a graph: node keys (as in a run log's ``statuses``), labels, edges and a layout."""

    keys: list[str]
    labels: list[str]
    edges: list[tuple[str, str]]
    positions: list[tuple[float, float]]


def tree_graph(root: Any) -> TreeGraph:
    """The graph of a py_trees tree: each node by its run-log key (:func:`executive.statuses.node_keys`), laid out
    top-down (leaves in order, a parent above the middle of its children)."""
    from executive.statuses import node_keys

    keys = node_keys(root)
    order: list[str] = []
    labels: list[str] = []
    edges: list[tuple[str, str]] = []
    place: dict[str, tuple[float, float]] = {}
    next_leaf = [0.0]

    def visit(node: Any, depth: int) -> float:
        key = keys[node.id]
        order.append(key)
        labels.append(node.name)
        xs = []
        for child in node.children:
            edges.append((key, keys[child.id]))
            xs.append(visit(child, depth + 1))
        if xs:
            x = sum(xs) / len(xs)
        else:
            x = next_leaf[0]
            next_leaf[0] += 1.0
        place[key] = (x * 140.0, depth * 90.0)
        return x

    visit(root, 0)
    return TreeGraph(order, labels, edges, [place[k] for k in order])


def load_tree(policy: str, guards: str | None, agent: str | None) -> Any:
    """The compiled tree of a run log's policy (the model learned for ``agent`` in a team) with its guards, as
    ``wrc run`` compiles it; raises what the loaders raise."""
    from executive.catalogue import InstalledSkills
    from executive.compiler import compile_tree, guard_schema
    from executive.guards import load_guards
    from executive.policy import load_policy

    loaded = load_policy(policy)
    model = next((m for m in loaded.models if m.robot == agent), loaded.models[0]) if agent else loaded.model(None)
    skills = InstalledSkills()
    guard_set = load_guards(guards, guard_schema(model, skills.names())) if guards else None
    return compile_tree(model, guard_set, skills=skills).root


# --------------------------------------------------------------------------------------------------- viewer


@dataclass
class _Robot:
    """What the viewer keeps of one robot between records."""

    tree: TreeGraph | None = None
    statuses: Mapping[str, str] = field(default_factory=dict)
    decision: tuple[str, str, str] | None = None
    status_text: str = ""
    attached: str | None = None
    protective: float | None = None
    separation_ok: bool | None = None
    shape: tuple[Any, ...] | None = None
    """The separation shape last drawn."""


class RerunView:
    """Logs run-log records to a Rerun recording stream (its own, never the global one), one :meth:`add` at a
    time. ``trees``: load each robot's behaviour tree from the header's policy (False: nodes only from the
    statuses, no edges)."""

    def __init__(self, stream: rr.RecordingStream, *, trees: bool = True) -> None:
        self.stream = stream
        self.trees = trees
        self.tick = -1
        self._tick_t: float | None = None
        self.header: dict[str, Any] = {}
        self.robots: dict[str, _Robot] = {}
        self.bodies: dict[str, dict[str, Any]] = {}
        """The scene's static description of each entity."""
        self.poses: dict[str, Pose] = {}
        self.links: dict[str, dict[str, Pose]] = {}
        self.labels: dict[str, int] = {"": 0}
        """Segmentation label -> class id (stable over the run)."""
        self.warnings: list[str] = []
        self.counts: dict[str, int] = {}
        """Records added, per kind."""

    # -- records ---------------------------------------------------------------------------------------------
    def add(self, record: Mapping[str, Any]) -> None:
        """Log one run-log record (a kind the viewer does not know is counted and skipped)."""
        kind = str(record.get("kind"))
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if kind == "runlog":
            self._header(record)
            return
        t = record.get("t")
        if isinstance(t, (int, float)):
            if kind == "tick" and t != self._tick_t:
                self.tick += 1
                self._tick_t = float(t)
            self.stream.set_time("sim_time", duration=float(t))
            self.stream.set_time("tick", sequence=max(self.tick, 0))
        handler = getattr(self, f"_{kind}", None)
        if handler is not None:
            handler(record)

    def add_recording(self, record: Mapping[str, Any]) -> None:
        """Log one record of a demonstration recording (``wrc-demo/1``, :mod:`executive.recording`) as the run-log
        record that says the same: the header as the run's, a frame as a tick (its relations, monitored variables
        and what the robot saw), a behaviour call as its start, a failed call and the safety layer's holds as events,
        the outcome as it is. ``scene``, ``poses`` and ``image`` records (:mod:`sim.bodylog`) pass as they are."""
        kind = record.get("kind")
        if kind == "header":
            self.add({**{k: v for k, v in record.items() if k not in ("entities", "relations", "variables")},
                      "kind": "runlog", "recording": record.get("format")})
        elif kind == "frame":
            self.add({"kind": "tick", "t": record.get("t"), "relations": record.get("relations") or [],
                      "variables": record.get("variables") or {}, "observed": record.get("observed") or [],
                      "decision": "operator", "worker": record.get("worker")})
        elif kind == "behaviour":
            self.add({"kind": "event", "t": record.get("t"), "event": "skill_started", "behaviour": record.get("name"),
                      "detail": record.get("params") or None, "agent": record.get("agent")})
        elif kind == "skill_failure":
            self.add({"kind": "event", "t": record.get("t"), "event": "skill_failed", "behaviour": record.get("skill"),
                      "detail": record.get("message")})
        elif kind == "safety":
            self.add({"kind": "event", "t": record.get("t"), "event": f"safety_{record.get('event')}",
                      "behaviour": record.get("skill"), "detail": record.get("detail")})
        else:
            self.add(record)

    def add_all(self, records: Iterable[Mapping[str, Any]]) -> None:
        for record in records:
            self.add(record)

    def robot(self, agent: str | None) -> _Robot:
        name = agent or SINGLE
        if name not in self.robots:
            self.robots[name] = _Robot()
            self._load_tree(name)
        return self.robots[name]

    def _header(self, record: Mapping[str, Any]) -> None:
        self.header = dict(record)
        text = "\n".join(f"- **{k}**: {v}" for k, v in record.items() if k not in ("kind",))
        self.stream.log("run", rr.TextDocument(f"# Run\n{text}", media_type="text/markdown"), static=True)
        self.stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        agents = record.get("agents")
        for agent in agents if isinstance(agents, list) else [SINGLE]:
            self.robot(str(agent))

    def _load_tree(self, agent: str) -> None:
        if not self.trees:
            return
        policies = self.header.get("policies")
        policy = policies.get(agent) if isinstance(policies, dict) else self.header.get("policy")
        if not isinstance(policy, str):
            return
        guards = self.header.get("guards")
        try:
            root = load_tree(policy, guards if isinstance(guards, str) else None,
                             agent if isinstance(policies, dict) else None)
        except (OSError, ValueError, KeyError) as e:
            self.warnings.append(f"{agent}: no tree drawn ({policy}: {e}); nodes from the statuses only")
            return
        graph = tree_graph(root)
        self.robots[agent].tree = graph
        path = f"tree/{agent}"
        self.stream.log(path, rr.GraphNodes(graph.keys, labels=graph.labels, positions=graph.positions), static=True)
        self.stream.log(path, rr.GraphEdges(graph.edges, graph_type="directed"), static=True)

    def _scene(self, record: Mapping[str, Any]) -> None:
        bodies = record.get("bodies", {})
        for entity, body in bodies.items() if isinstance(bodies, dict) else ():
            self.bodies[entity] = body
            path = f"world/{entity}"
            colour = _rgba(body.get("rgba"))
            if "urdf" in body:
                self._urdf(entity, body["urdf"])
            elif "box" in body and max(float(h) for h in body["box"]) > GROUND:
                continue  # the ground: the 3D view draws its own grid
            elif "box" in body:
                self.stream.log(path, rr.Boxes3D(half_sizes=[body["box"]], colors=[colour],
                                                 fill_mode="solid"), static=True)
            elif "cylinder" in body:
                r, h = body["cylinder"]
                self.stream.log(path, rr.Cylinders3D(lengths=[h], radii=[r], colors=[colour],
                                                     fill_mode="solid"), static=True)
            elif "capsule" in body:
                r, h = body["capsule"]
                self.stream.log(path, rr.Capsules3D(lengths=[h], radii=[r], translations=[[0, 0, -h / 2]],
                                                    colors=[colour]), static=True)
        cameras = record.get("camera", {})
        for agent, camera in cameras.items() if isinstance(cameras, dict) else ():
            self.stream.log(f"world/cameras/{agent}", rr.Pinhole(
                fov_y=math.radians(float(camera["fov"])), aspect_ratio=camera["width"] / camera["height"],
                resolution=[camera["width"], camera["height"]], camera_xyz=rr.ViewCoordinates.RDF,
                image_plane_distance=0.3), static=True)

    def _urdf(self, robot: str, urdf: str) -> None:
        try:
            links = urdf_visuals(urdf)
        except (OSError, ET.ParseError) as e:
            self.warnings.append(f"{robot}: no robot drawn ({urdf}: {e})")
            return
        for link, visuals in links.items():
            for i, v in enumerate(visuals):
                path = f"world/{robot}/{link}/visual_{i}"
                self.stream.log(path, rr.Transform3D(translation=v.origin[:3], quaternion=v.origin[3:]), static=True)
                if v.kind == "box":
                    self.stream.log(path, rr.Boxes3D(sizes=[v.size], colors=[v.rgba], fill_mode="solid"),
                                    static=True)
                elif v.kind == "cylinder":
                    self.stream.log(path, rr.Cylinders3D(lengths=[v.size[1]], radii=[v.size[0]], colors=[v.rgba],
                                                         fill_mode="solid"), static=True)
                elif v.kind == "sphere":
                    self.stream.log(path, rr.Ellipsoids3D(radii=[v.size[0]], colors=[v.rgba], fill_mode="solid"),
                                    static=True)
                elif v.kind == "mesh" and v.mesh is not None and v.mesh.is_file():
                    if v.size != (1.0, 1.0, 1.0):
                        self.stream.log(path, rr.Transform3D(translation=v.origin[:3], quaternion=v.origin[3:],
                                                             scale=v.size), static=True)
                    self.stream.log(path, rr.Asset3D(path=v.mesh, albedo_factor=v.rgba), static=True)

    def _poses(self, record: Mapping[str, Any]) -> None:
        bodies = record.get("bodies", {})
        for entity, pose in bodies.items() if isinstance(bodies, dict) else ():
            self.poses[entity] = pose
            if "urdf" not in self.bodies.get(entity, {}):
                self._transform(f"world/{entity}", pose)
        links = record.get("links", {})
        for robot, named in links.items() if isinstance(links, dict) else ():
            self.links.setdefault(robot, {}).update(named)
            for link, pose in named.items():
                self._transform(f"world/{robot}/{link}", pose)
        cameras = record.get("cameras", {})
        for agent, pose in cameras.items() if isinstance(cameras, dict) else ():
            self._transform(f"world/cameras/{agent}", pose)
        for agent in self.robots:
            self._separation_shape(agent)

    def _transform(self, path: str, pose: Pose) -> None:
        self.stream.log(path, rr.Transform3D(translation=pose[:3], quaternion=pose[3:7]))

    def _separation_shape(self, agent: str) -> None:
        """S_p around the robot's links and its load: a vertical cylinder from the floor to their top, whose radius
        is S_p beyond the farthest of them from their centre (drawn once S_p and the robot's links are known)."""
        state = self.robots[agent]
        links = self.links.get(agent)
        if state.protective is None or not links:
            return
        points = [p[:3] for p in links.values()]
        if state.attached is not None and state.attached in self.poses:
            load = self.poses[state.attached]
            size = self.bodies.get(state.attached, {}).get("box", [0.0, 0.0, 0.0])
            reach = max(float(x) for x in size) if size else 0.0
            points += [(load[0] + dx, load[1] + dy, load[2]) for dx in (-reach, reach) for dy in (-reach, reach)]
        xy = np.asarray([[p[0], p[1]] for p in points], dtype=float)
        centre = xy.mean(axis=0)
        radius = float(np.max(np.linalg.norm(xy - centre, axis=1))) + state.protective
        top = max(float(p[2]) for p in points)
        colour = GUARD_UNKNOWN if state.separation_ok is None else GUARD_HOLDS if state.separation_ok else GUARD_FALSE
        shape = (round(float(centre[0]), 3), round(float(centre[1]), 3), round(radius, 3), round(top, 3), colour)
        if shape == state.shape:
            return
        state.shape = shape
        self.stream.log(f"world/separation/{agent}", rr.Cylinders3D(
            lengths=[top], radii=[radius], centers=[[centre[0], centre[1], top / 2]], colors=[colour],
            fill_mode="MajorWireframe", labels=[f"S_p {state.protective:.2f} m"]))

    def _image(self, record: Mapping[str, Any]) -> None:
        agent = str(record.get("camera") or SINGLE)
        width, height = int(record["width"]), int(record["height"])
        pixels = np.frombuffer(base64.b64decode(record["data"]), dtype=np.uint8).reshape(height, width)
        labels = list(record.get("labels", [""]))
        new = [label for label in labels if label not in self.labels]
        for label in new:
            self.labels[label] = len(self.labels)
        path = f"world/cameras/{agent}"
        if new:
            self.stream.log(path, rr.AnnotationContext([
                rr.AnnotationInfo(id=i, label=label or "nothing", color=self._label_colour(label))
                for label, i in self.labels.items()]), static=True)
        lookup = np.asarray([self.labels[label] for label in labels], dtype=np.uint8)
        self.stream.log(f"{path}/image", rr.SegmentationImage(lookup[pixels]))

    def _label_colour(self, label: str) -> tuple[int, int, int, int]:
        if not label:
            return 0, 0, 0, 0
        return _rgba(self.bodies.get(label, {}).get("rgba"), (200, 120, 220, 255))

    def _tick(self, record: Mapping[str, Any]) -> None:
        agent = record.get("agent")
        name = str(agent or SINGLE)
        state = self.robot(agent)
        self._tree_statuses(name, state, record.get("statuses") or {})
        variables = record.get("variables") or {}
        for var, value in variables.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                self.stream.log(f"plots/{plot_group(var)}/{name}/{var}", rr.Scalars(float(value)))
        guards = record.get("guards") or {}
        for guard, value in guards.items():
            self.stream.log(f"plots/guards/{name}/{guard}", rr.Scalars(1.0 if value else 0.0))
        if PROTECTIVE_DISTANCE in variables:
            state.protective = float(variables[PROTECTIVE_DISTANCE])
        state.separation_ok = guards.get(SEPARATION_GUARD) if SEPARATION_GUARD in guards else None
        relations = [tuple(r) for r in record.get("relations") or []]
        state.attached = next((r[2] for r in relations if r[0] == "attached" and r[1] in ("robot", name)), None)
        decision = (str(record.get("decision")), ", ".join(record.get("static") or []),
                    ", ".join(record.get("dynamic") or []))
        if decision != state.decision:
            state.decision = decision
            note = record.get("note") or ""
            self.stream.log(f"decisions/{name}", rr.TextLog(
                f"static [{decision[1]}]  dynamic [{decision[2] or '-'}]  -> {decision[0]}"
                + (f"   ({note})" if note else ""), level="INFO"))
        text = "\n".join([
            f"t = {record.get('t')} s, tick {self.tick}",
            f"decision: {record.get('decision')}" + (f" ({record.get('note')})" if record.get("note") else ""),
            f"active: {record.get('active') or '-'}",
            f"feedback: {record.get('feedback') or '-'}",
            f"worker: {record.get('worker') or '-'}",
            *( [f"operator: {record['operator']}"] if record.get("operator") else []),
            f"observed: {', '.join(record.get('observed') or [])}",
            "relations:", *(f"  {r[0]}({r[1]}, {r[2]})" for r in relations)])
        if text.split("\n", 1)[1] != state.status_text:
            state.status_text = text.split("\n", 1)[1]
            self.stream.log(f"status/{name}", rr.TextDocument(text))

    def _tree_statuses(self, name: str, state: _Robot, statuses: Mapping[str, str]) -> None:
        if statuses == state.statuses:
            return
        state.statuses = dict(statuses)
        keys = state.tree.keys if state.tree is not None else list(statuses)
        colours = [_rgb(STATUS_COLOURS.get(statuses.get(k, "INVALID"), STATUS_COLOURS["INVALID"])) for k in keys]
        if state.tree is not None:  # ids, labels and layout are static (static data wins over temporal)
            self.stream.log(f"tree/{name}", rr.GraphNodes.from_fields(colors=colours))
        else:
            self.stream.log(f"tree/{name}", rr.GraphNodes(keys, colors=colours, labels=keys))

    def _event(self, record: Mapping[str, Any]) -> None:
        name = str(record.get("agent") or SINGLE)
        self.robot(record.get("agent"))
        event = str(record.get("event"))
        detail = record.get("detail")
        behaviour = record.get("behaviour")
        self.stream.log(f"events/{name}", rr.TextLog(
            f"{event}" + (f" {behaviour}" if behaviour else "") + (f": {detail}" if detail else ""),
            level=EVENT_LEVELS.get(event, "INFO")))

    def _outcome(self, record: Mapping[str, Any]) -> None:
        verdict = "success" if record.get("success") else f"failure ({record.get('reason')})"
        self.stream.log("outcome", rr.TextLog(f"{verdict} at t = {record.get('t')} s",
                                              level="INFO" if record.get("success") else "ERROR"))

    def _oracle(self, record: Mapping[str, Any]) -> None:
        self.stream.log("outcome", rr.TextLog(f"oracle: agreed on {record.get('agree')} of {record.get('ticks')} "
                                              "ticks", level="INFO"))


# --------------------------------------------------------------------------------------------------- layout


def blueprint(agents: Sequence[str] = (SINGLE,), camera: bool = True) -> rrb.Blueprint:
    """The first screen: the 3D scene (left), each robot's tree and the camera image (right), the separation and
    speed plots, the guards, and the events and decisions (bottom)."""
    right: list[Any] = [rrb.GraphView(origin=f"tree/{a}", name=f"tree {a}") for a in agents]
    if camera:
        right.append(rrb.Spatial2DView(origin=f"world/cameras/{agents[0]}", name="camera (segmentation)"))
    plots = [rrb.TimeSeriesView(origin=f"plots/{group}", name=group)
             for group in ("separation", "speed", "stopping", "nails", "guards")]
    texts: list[Any] = [rrb.TextLogView(origin="/", contents=["events/**", "outcome"], name="events"),
                        rrb.TextLogView(origin="decisions", name="decisions")]
    texts += [rrb.TextDocumentView(origin=f"status/{a}", name=f"status {a}") for a in agents]
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(rrb.Spatial3DView(origin="world", name="scene"), rrb.Vertical(*right),
                           column_shares=[3, 2]),
            rrb.Horizontal(rrb.Tabs(*plots, name="plots"), *texts),
            row_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="sim_time", state="collapsed"))


@dataclass(frozen=True)
class ViewerTarget:
    """Where a viewer's recording goes: ``spawn`` a viewer, ``save`` to an ``.rrd`` file, ``connect`` to a
    running viewer's gRPC address (any of them)."""

    spawn: bool = False
    save: str | None = None
    connect: str | None = None

    @property
    def wanted(self) -> bool:
        return self.spawn or self.save is not None or self.connect is not None


def open_view(target: ViewerTarget, *, name: str = "wrc run", agents: Sequence[str] = (SINGLE,),
              camera: bool = True, trees: bool = True) -> RerunView:
    """A viewer whose recording goes to ``target`` (with the :func:`blueprint` as its default layout)."""
    stream = rr.RecordingStream("wrc-executive", batcher_config=rr.ChunkBatcherConfig(
        flush_tick=timedelta(seconds=BATCH_SECONDS)))
    layout = blueprint(agents, camera)
    sinks: list[Any] = []
    if target.spawn:
        stream.spawn(connect=False)
        sinks.append(rr.GrpcSink())  # the spawned viewer's default address
    if target.connect is not None:
        sinks.append(rr.GrpcSink(target.connect))
    if target.save is not None:
        sinks.append(rr.FileSink(target.save))
    stream.set_sinks(*sinks, default_blueprint=layout)
    stream.send_recording_name(name)
    return RerunView(stream, trees=trees)


def close_view(view: RerunView) -> None:
    """Flush and close the viewer's recording (a saved ``.rrd`` is complete after this)."""
    view.stream.flush()
    view.stream.disconnect()
    for warning in view.warnings:
        print(f"warning: rerun: {warning}", file=sys.stderr)


# --------------------------------------------------------------------------------------------------- reading back


def rrd_summary(path: str | Path) -> dict[str, dict[str, int]]:
    """What a saved recording holds: entity path -> component -> rows logged (static rows included), read back with
    Rerun's chunk reader (``rerun.chunk.RrdReader``)."""
    from rerun.chunk import RrdReader

    summary: dict[str, dict[str, int]] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch()
        entity = summary.setdefault(chunk.entity_path, {})
        for column, name in zip(batch.columns, batch.schema.names):
            meta = batch.schema.field(name).metadata or {}
            if meta.get(b"rerun:kind") != b"data":
                continue
            component = (meta.get(b"rerun:component") or name.encode()).decode()
            entity[component] = entity.get(component, 0) + sum(1 for v in column.to_pylist() if v is not None)
    return summary
