"""The task configuration: scene geometry, rates, tolerances, the referee's terms and per-episode randomness.

Tasks ship as YAML under ``sim/tasks/`` and are loaded by registered name (``"panel_installation"``) or by path. Every key is
checked before the task is used; an error lists every problem at its line (``panels.yaml:13: key 'wall.front_x'
must be a number, got 'three'``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from executive.datafiles import resolve
from executive.problems import FileProblems, Problems, brief_repr, short
from executive.yamlfile import line_of, load_mapping
from sim.referee import RefereeTerms


class TaskError(FileProblems):
    """A task file that is missing, unreadable, or has missing or bad keys: the message says the first problem,
    then lists every problem as ``FILE:LINE: key '...' ...``."""

    what = "task"
    lead_with_first = True


@dataclass(frozen=True)
class Camera:
    """The robot's tool camera."""

    width: int
    height: int
    fov: float
    near: float
    far: float
    offset: tuple[float, float, float]
    pitch: float
    mode: str


@dataclass(frozen=True)
class Task:
    """A loaded task file. Lengths in m, angles in degrees (as written), times in s."""

    path: Path
    name: str
    robot: str
    panels: int
    physics_hz: float
    record_hz: float
    perception_hz: float
    timeout: float
    contact_tolerance: float
    wall_front_x: float
    wall_thickness: float
    wall_width: float
    wall_height: float
    panel_size: tuple[float, float, float]
    panel_mass: float
    nail_inset: float
    slots: tuple[tuple[float, float, float], ...]
    table_x: tuple[float, float]
    table_y: tuple[float, float]
    table_height: float
    stack_centre: tuple[float, float]
    gun_position: tuple[float, float]
    gun_yaw: float
    gun_size: tuple[float, float, float]
    gun_mass: float
    places: Mapping[str, tuple[float, float, float]]
    position_tolerance: float
    angle_tolerance: float
    receiving_tolerance: float
    referee: RefereeTerms
    camera: Camera
    randomness: Mapping[str, tuple[float, float]]

    def with_panels(self, panels: int) -> Task:
        """This task with another number of panels (1..number of slots)."""
        if not 1 <= panels <= len(self.slots):
            problem = f"{self.path}: panels must be 1..{len(self.slots)} (one per slot), got {panels}"
            raise TaskError(self.path, [problem])
        return replace(self, panels=panels)


_MISSING = object()
_REFEREE_KEYS = tuple(f.name for f in fields(RefereeTerms))


class _Reader:
    """Reads the dotted keys of one loaded YAML file; every bad or missing key is a problem at its line, and the
    reading goes on (a placeholder stands in), so one pass reports every problem of the file."""

    def __init__(self, data: Mapping[str, Any], problems: Problems) -> None:
        self.data = data
        self.problems = problems

    def problem(self, key: str, text: str) -> None:
        self.problems.note(self.line(key), f"key '{key}' {text}")

    def line(self, key: str) -> int:
        """The line of ``key`` (dotted; ``[i]`` indexes a list), or of the deepest part of it that exists."""
        node: Any = self.data
        line = line_of(node) or 1
        for part in key.replace("[", ".[").split("."):
            if re.fullmatch(r"\[\d+\]", part) and isinstance(node, list):
                index = int(part[1:-1])
                if index >= len(node):
                    break
                line, node = line_of(node, index), node[index]
            elif isinstance(node, Mapping) and part in node:
                line, node = line_of(node, part), node[part]
            else:
                break
        return line

    def get(self, key: str) -> Any:
        """The value of a dotted key, or ``_MISSING`` (a problem) when a part of it is not there."""
        node: Any = self.data
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                self.problems.note(self.line(key), f"missing key '{key}'")
                return _MISSING
            node = node[part]
        return node

    def number(self, key: str, *, positive: bool = False, low: float | None = None) -> float:
        value = self.get(key)
        if value is _MISSING:
            return 0.0
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.problem(key, f"must be a number, got {brief_repr(value)}")
        elif positive and value <= 0:
            self.problem(key, f"must be > 0, got {brief_repr(value)}")
        elif low is not None and value < low:
            self.problem(key, f"must be >= {low}, got {brief_repr(value)}")
        else:
            return float(value)
        return 0.0

    def vector(self, key: str, n: int, value: Any = _MISSING) -> tuple[float, ...]:
        if value is _MISSING:
            value = self.get(key)
            if value is _MISSING:
                return (0.0,) * n
        if (not isinstance(value, list) or len(value) != n
                or not all(_is_number(v) for v in value)):
            self.problem(key, f"must be a list of {n} numbers, got {brief_repr(value)}")
            return (0.0,) * n
        return tuple(float(v) for v in value)

    def string(self, key: str, choices: tuple[str, ...] | None = None) -> str:
        value = self.get(key)
        if value is _MISSING:
            return ""
        if not isinstance(value, str) or not value:
            self.problem(key, f"must be a non-empty string, got {brief_repr(value)}")
        elif choices is not None and value not in choices:
            self.problem(key, f"must be one of {', '.join(choices)}, got {brief_repr(value)}")
        else:
            return value
        return ""

    def mapping(self, key: str, expected: str) -> Mapping[Any, Any]:
        value = self.get(key)
        if value is not _MISSING and not isinstance(value, Mapping):
            self.problem(key, f"must be a mapping of {expected}")
        return value if isinstance(value, Mapping) else {}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _slots(r: _Reader) -> tuple[tuple[float, ...], ...]:
    raw = r.get("slots")
    if raw is _MISSING:
        return ()
    if not isinstance(raw, list) or not raw:
        r.problem("slots", f"must be a non-empty list of [x, y, z], got {brief_repr(raw)}")
        return ()
    return tuple(r.vector(f"slots[{i}]", 3, s) for i, s in enumerate(raw))


def _places(r: _Reader) -> dict[str, tuple[float, ...]]:
    raw = r.mapping("places", "name to [x, y, yaw]")
    places = {str(k): r.vector(f"places.{short(k)}", 3, v) for k, v in raw.items()}
    if isinstance(r.get("places"), Mapping):
        for needed in PLACES:
            if needed not in places:
                r.problems.note(r.line("places"), f"missing key 'places.{needed}'")
    return places


def _randomness(r: _Reader) -> dict[str, tuple[float, float]]:
    raw = r.mapping("randomness", "name to r or [lo, hi]")
    randomness: dict[str, tuple[float, float]] = {}
    for k, v in raw.items():
        key = f"randomness.{short(k)}"
        if _is_number(v):
            randomness[str(k)] = (-abs(float(v)), abs(float(v)))
            continue
        lo, hi = r.vector(key, 2, v)
        if lo > hi:
            r.problem(key, f"needs lo <= hi, got {brief_repr(v)}")
        randomness[str(k)] = (lo, hi)
    if isinstance(r.get("randomness"), Mapping):
        for needed in RANDOMNESS:
            if needed not in randomness:
                r.problems.note(r.line("randomness"), f"missing key 'randomness.{needed}'")
    return randomness


PLACES = ("table", "gun", "aisle", "watch", "present", "nail", "idle")
"""The places every task names (the worker's program and the robot's locations refer to them)."""
RANDOMNESS = ("stack_xy", "stack_yaw", "gun_xy", "gun_yaw")
"""The per-episode draws every task gives."""


def load_task(name_or_path: str | Path = "panel_installation") -> Task:
    """Load and check a task by registered name (``sim/tasks/<name>.yaml``) or path; raises :class:`TaskError`
    listing every problem of the file at its line."""
    path = resolve(name_or_path, package="sim", folder="tasks", what="task", error=TaskError)
    data = load_mapping(path, TaskError, "the top level must be a mapping, got {found}")
    problems = Problems(path)
    r = _Reader(data, problems)
    slots = _slots(r)
    places = _places(r)
    randomness = _randomness(r)
    before = len(problems)
    size = r.vector("panel.size", 3)
    if len(problems) == before and min(size) <= 0:
        r.problem("panel.size", f"must be positive, got {list(size)}")
    panels = data.get("panels")
    if "panels" not in data:
        r.get("panels")
    elif isinstance(panels, bool) or not isinstance(panels, int) or not 1 <= panels <= max(len(slots), 1):
        r.problem("panels", f"must be an integer 1..{len(slots)}, got {brief_repr(panels)}")
    camera = Camera(
        width=int(r.number("camera.width", positive=True)), height=int(r.number("camera.height", positive=True)),
        fov=r.number("camera.fov", positive=True), near=r.number("camera.near", positive=True),
        far=r.number("camera.far", positive=True), offset=r.vector("camera.offset", 3),  # type: ignore[arg-type]
        pitch=r.number("camera.pitch"), mode=r.string("camera.mode", ("segmentation", "frustum")),
    )
    referee = RefereeTerms(**{k: r.number(f"referee.{k}", low=0.0) for k in _REFEREE_KEYS})
    if isinstance(data.get("referee"), Mapping):
        for key in sorted(set(data["referee"]) - set(_REFEREE_KEYS)):
            r.problem(f"referee.{key}", f"is not a referee term; expected one of {', '.join(_REFEREE_KEYS)}")
    if "safety" in data:
        r.problem("safety", "is no longer read: the world's judge of speed and separation monitoring is the "
                            "'referee:' section (sim/referee.py)")
    task = Task(
        path=path, name=r.string("name"), robot=r.string("robot"), panels=panels,
        physics_hz=r.number("rates.physics_hz", positive=True), record_hz=r.number("rates.record_hz", positive=True),
        perception_hz=r.number("rates.perception_hz", positive=True), timeout=r.number("timeout", positive=True),
        contact_tolerance=r.number("contact_tolerance", positive=True),
        wall_front_x=r.number("wall.front_x"), wall_thickness=r.number("wall.thickness", positive=True),
        wall_width=r.number("wall.width", positive=True), wall_height=r.number("wall.height", positive=True),
        panel_size=size, panel_mass=r.number("panel.mass", positive=True),  # type: ignore[arg-type]
        nail_inset=r.number("panel.nail_inset", positive=True), slots=slots,  # type: ignore[arg-type]
        table_x=r.vector("table.x", 2), table_y=r.vector("table.y", 2),  # type: ignore[arg-type]
        table_height=r.number("table.height", positive=True),
        stack_centre=r.vector("stack_centre", 2), gun_position=r.vector("nail_gun.position", 2), gun_yaw=r.number("nail_gun.yaw"),  # type: ignore[arg-type]
        gun_size=r.vector("nail_gun.size", 3), gun_mass=r.number("nail_gun.mass", positive=True),  # type: ignore[arg-type]
        places=places,  # type: ignore[arg-type]
        position_tolerance=r.number("tolerance.position", positive=True),
        angle_tolerance=r.number("tolerance.angle", positive=True),
        receiving_tolerance=r.number("tolerance.receiving", positive=True),
        referee=referee, camera=camera, randomness=randomness,
    )
    problems.raise_if_any(TaskError, in_line_order=True)
    return task
