"""The task configuration: scene geometry, rates, tolerances, safety parameters and per-episode randomness.

Tasks ship as YAML under ``sim/tasks/`` and are loaded by registered name (``"panels"``) or by path. Every key is
checked before anything is built; an error names the file and the key (``panels.yaml: key 'wall.front_x': ...``).
"""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping

import yaml


class TaskError(ValueError):
    """A task file that is missing, unreadable, or has a missing or bad key (the message names both)."""


@dataclass(frozen=True)
class Safety:
    """ISO/TS 15066 speed and separation monitoring parameters."""

    reaction_time: float
    stopping_time: float
    intrusion: float
    position_uncertainty: float
    human_speed: float
    moving_speed: float

    def protective_distance(self, human_speed: float, robot_speed: float) -> float:
        """S_p = v_h (T_r + T_s) + v_r T_r + v_r T_s / 2 + C + Z_d + Z_r (robot braking at constant deceleration)."""
        v_h = max(human_speed, self.human_speed)
        return (v_h * (self.reaction_time + self.stopping_time) + robot_speed * self.reaction_time
                + 0.5 * robot_speed * self.stopping_time + self.intrusion + self.position_uncertainty)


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
    safety: Safety
    camera: Camera
    randomness: Mapping[str, tuple[float, float]]

    def with_panels(self, panels: int) -> Task:
        """This task with another number of panels (1..number of slots)."""
        if not 1 <= panels <= len(self.slots):
            raise TaskError(f"{self.path}: panels must be 1..{len(self.slots)} (one per slot), got {panels}")
        return replace(self, panels=panels)


class _Reader:
    """Reads keys of one YAML file, raising TaskError naming the file and the dotted key."""

    def __init__(self, path: Path, data: Any) -> None:
        self.path = path
        self.data = data

    def get(self, key: str) -> Any:
        node = self.data
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                raise TaskError(f"{self.path}: missing key '{key}'")
            node = node[part]
        return node

    def number(self, key: str, *, positive: bool = False, low: float | None = None) -> float:
        value = self.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TaskError(f"{self.path}: key '{key}' must be a number, got {value!r}")
        if positive and value <= 0:
            raise TaskError(f"{self.path}: key '{key}' must be > 0, got {value!r}")
        if low is not None and value < low:
            raise TaskError(f"{self.path}: key '{key}' must be >= {low}, got {value!r}")
        return float(value)

    def vector(self, key: str, n: int, value: Any = None) -> tuple[float, ...]:
        value = self.get(key) if value is None else value
        if (not isinstance(value, list) or len(value) != n
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            raise TaskError(f"{self.path}: key '{key}' must be a list of {n} numbers, got {value!r}")
        return tuple(float(v) for v in value)

    def string(self, key: str, choices: tuple[str, ...] | None = None) -> str:
        value = self.get(key)
        if not isinstance(value, str) or not value:
            raise TaskError(f"{self.path}: key '{key}' must be a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            raise TaskError(f"{self.path}: key '{key}' must be one of {', '.join(choices)}, got {value!r}")
        return value


def resolve(name_or_path: str | Path) -> Path:
    """The YAML of a registered task name (``sim/tasks/<name>.yaml``) or an existing path."""
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")):
        path = Path(text).expanduser()
        if not path.is_file():
            raise TaskError(f"task file {path} does not exist")
        return path.resolve()
    folder = importlib.resources.files("sim") / "tasks"
    candidate = folder / f"{text}.yaml"
    if not candidate.is_file():
        known = sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))
        raise TaskError(f"unknown task {text!r}; known: {', '.join(known)} (or pass a path to a YAML)")
    return Path(str(candidate)).resolve()


def load_task(name_or_path: str | Path = "panels") -> Task:
    """Load and check a task by registered name or path."""
    path = resolve(name_or_path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise TaskError(f"{path}: cannot read task YAML: {exc}") from exc
    if not isinstance(data, Mapping):
        raise TaskError(f"{path}: the top level must be a mapping, got {type(data).__name__}")
    r = _Reader(path, data)
    slots_raw = r.get("slots")
    if not isinstance(slots_raw, list) or not slots_raw:
        raise TaskError(f"{path}: key 'slots' must be a non-empty list of [x, y, z], got {slots_raw!r}")
    slots = tuple(r.vector(f"slots[{i}]", 3, s) for i, s in enumerate(slots_raw))
    places_raw = r.get("places")
    if not isinstance(places_raw, Mapping):
        raise TaskError(f"{path}: key 'places' must be a mapping of name to [x, y, yaw]")
    places = {str(k): r.vector(f"places.{k}", 3, v) for k, v in places_raw.items()}
    for needed in ("table", "gun", "aisle", "watch", "present", "nail", "idle"):
        if needed not in places:
            raise TaskError(f"{path}: missing key 'places.{needed}'")
    rand_raw = r.get("randomness")
    if not isinstance(rand_raw, Mapping):
        raise TaskError(f"{path}: key 'randomness' must be a mapping of name to r or [lo, hi]")
    randomness: dict[str, tuple[float, float]] = {}
    for k, v in rand_raw.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            randomness[str(k)] = (-abs(float(v)), abs(float(v)))
        else:
            lo, hi = r.vector(f"randomness.{k}", 2, v)
            if lo > hi:
                raise TaskError(f"{path}: key 'randomness.{k}' needs lo <= hi, got {v!r}")
            randomness[str(k)] = (lo, hi)
    for needed in ("stack_xy", "stack_yaw", "gun_xy", "gun_yaw"):
        if needed not in randomness:
            raise TaskError(f"{path}: missing key 'randomness.{needed}'")
    size = r.vector("panel.size", 3)
    if min(size) <= 0:
        raise TaskError(f"{path}: key 'panel.size' must be positive, got {list(size)}")
    panels = r.get("panels")
    if isinstance(panels, bool) or not isinstance(panels, int) or not 1 <= panels <= len(slots):
        raise TaskError(f"{path}: key 'panels' must be an integer 1..{len(slots)}, got {panels!r}")
    camera = Camera(
        width=int(r.number("camera.width", positive=True)), height=int(r.number("camera.height", positive=True)),
        fov=r.number("camera.fov", positive=True), near=r.number("camera.near", positive=True),
        far=r.number("camera.far", positive=True), offset=r.vector("camera.offset", 3),  # type: ignore[arg-type]
        pitch=r.number("camera.pitch"), mode=r.string("camera.mode", ("segmentation", "frustum")),
    )
    safety = Safety(**{k: r.number(f"safety.{k}", low=0.0) for k in (
        "reaction_time", "stopping_time", "intrusion", "position_uncertainty", "human_speed", "moving_speed")})
    return Task(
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
        safety=safety, camera=camera, randomness=randomness,
    )
