"""The task configuration: scene geometry, rates, tolerances, the referee's terms and per-episode randomness.

Tasks ship as YAML in ``sim/panel_installation/`` and are loaded by registered name (``"panel_installation"``) or by
path. Every key is checked before the task is used; an error lists every problem at its line
(``panel_installation.yaml:13: key 'wall.front_x' must be a number, got 'three'``).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path

from executive.datafiles import resolve
from executive.problems import Problem, Problems, brief_repr, short
from executive.yamlfile import load_mapping
from sim.referee import RefereeTerms
from sim.taskfile import MISSING, Reader, TaskError, is_number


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
            raise TaskError(self.path, [Problem(self.path, None, None, "", f"panels must be 1..{len(self.slots)} (one "
                                                f"per slot), got {panels}")])
        return replace(self, panels=panels)


_REFEREE_KEYS = tuple(f.name for f in fields(RefereeTerms))


def _slots(r: Reader) -> tuple[tuple[float, ...], ...]:
    raw = r.get("slots")
    if raw is MISSING:
        return ()
    if not isinstance(raw, list) or not raw:
        r.problem("slots", f"must be a non-empty list of [x, y, z], got {brief_repr(raw)}")
        return ()
    return tuple(r.vector(f"slots[{i}]", 3, s) for i, s in enumerate(raw))


def _places(r: Reader) -> dict[str, tuple[float, ...]]:
    raw = r.mapping("places", "name to [x, y, yaw]")
    places = {str(k): r.vector(f"places.{short(k)}", 3, v) for k, v in raw.items()}
    if isinstance(r.get("places"), Mapping):
        for needed in PLACES:
            if needed not in places:
                r.problems.note(r.line("places"), f"missing key 'places.{needed}'")
    return places


def _randomness(r: Reader) -> dict[str, tuple[float, float]]:
    raw = r.mapping("randomness", "name to r or [lo, hi]")
    randomness: dict[str, tuple[float, float]] = {}
    for k, v in raw.items():
        key = f"randomness.{short(k)}"
        if is_number(v):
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
    """Load and check a task by registered name (``sim/panel_installation/<name>.yaml``) or path; raises
    :class:`TaskError` listing every problem of the file at its line."""
    path = resolve(name_or_path, package="sim.panel_installation", what="task", error=TaskError)
    data = load_mapping(path, TaskError, "the top level must be a mapping, got {found}")
    problems = Problems(path)
    r = Reader(data, problems)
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
    r.taken("scene", "panels")  # the plugin reads the scene; panels is checked above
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
    r.raise_if_any(TaskError)
    return task
