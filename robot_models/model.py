"""`RobotModel`: a robot's URDF plus its operating description (limits, suction, named configurations and places)."""
from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from executive import datafiles
from executive.problems import FileProblems, Problem, Problems, brief_repr, is_file, short, unknown_key
from executive.yamlfile import line_of, load_mapping
from robot_models import braking
from robot_models.braking import BrakingSpec

LIMIT_KEYS: tuple[str, ...] = ("position", "velocity", "acceleration", "jerk", "effort")
STOP_KEYS: dict[str, str] = {"stop_acceleration": "acceleration", "stop_jerk": "jerk"}
"""Optional per-joint limits of a protective stop, and the motion limit each defaults to (and may not be below)."""
JOINT_KEYS: tuple[str, ...] = (*LIMIT_KEYS, *STOP_KEYS)
"""The keys of a joint's limits."""


class RobotModelError(FileProblems):
    """A robot description file that is missing, unreadable or has missing, unknown or bad keys: every problem
    once, as ``FILE:LINE: key '...' ...``."""

    what = "robot description"


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A robot description: joint order, limits per joint (arrays in joint order), suction and named poses.

    Attributes:
        name: The robot's name.
        urdf_path: Absolute path of the URDF.
        yaml_path: Absolute path of the YAML this model was loaded from.
        joint_names: All actuated joints, in order (base joints first, then the arm, then any others, e.g. steering).
        base_joints / arm_joints: The two joint groups (names); a fixed-base arm has no base joints, a vehicle no
            arm joints.
        position_lower / position_upper / velocity / acceleration / jerk / effort: Limits, shape (n,).
        stop_acceleration / stop_jerk: Limits of a protective stop, shape (n,): what the drives do to brake
            (``stop()``), at least the motion limits (default: equal to them).
        holding_force: Force (N) the suction cup holds before the held object tears off.
        configurations: Named arm configurations (arm joint positions, shape (6,)).
        locations: Named base locations (x, y, yaw).
        tool_frame: Name of the tool frame (its +z points out of the cup face).
        tool_offset: Where the cup face is in the tool frame (m); zero when the URDF has a frame on the face.
    """

    name: str
    urdf_path: Path
    yaml_path: Path
    joint_names: tuple[str, ...]
    base_joints: tuple[str, ...]
    arm_joints: tuple[str, ...]
    position_lower: np.ndarray
    position_upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: np.ndarray
    holding_force: float
    stop_acceleration: np.ndarray
    stop_jerk: np.ndarray
    configurations: Mapping[str, np.ndarray] = field(default_factory=dict)
    locations: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    tool_frame: str = "tool0"
    tool_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    extra: Mapping[str, Any] = field(default_factory=dict)
    """Top-level sections this loader does not read (e.g. a vehicle's ``vehicle`` limits), for the skills that do."""
    braking: BrakingSpec | None = None
    """What a protective stop's physics needs (``braking:``: support polygon, friction, the heaviest load; see
    :mod:`robot_models.braking`); None: not described, the stop limits are not checked against physics."""
    stop_scale: float | None = None
    """Set by :meth:`with_stop_scale`: the stop limits are this multiple of the motion limits (None: as shipped)."""

    def indices(self, joints: tuple[str, ...] | list[str]) -> np.ndarray:
        """Indices of `joints` in `joint_names`; raises KeyError naming an unknown joint."""
        out = []
        for j in joints:
            if j not in self.joint_names:
                raise KeyError(f"joint {j!r} is not in robot {self.name!r}; joints: {', '.join(self.joint_names)}")
            out.append(self.joint_names.index(j))
        return np.asarray(out, dtype=int)

    @functools.cached_property
    def arm_indices(self) -> np.ndarray:
        """Indices of the arm joints in the full joint vector (read-only; worked out once: a skill indexes with
        them every control cycle)."""
        return _read_only(self.indices(list(self.arm_joints)))

    @functools.cached_property
    def base_indices(self) -> np.ndarray:
        """Indices of the base joints (x, y, yaw) in the full joint vector (read-only, worked out once)."""
        return _read_only(self.indices(list(self.base_joints)))

    def with_stop_scale(self, scale: float) -> RobotModel:
        """This robot with every joint's stop_acceleration and stop_jerk set to ``scale`` times its motion
        acceleration and jerk (1: the motion limits themselves). Raises :class:`RobotModelError` for a scale below 1
        or one whose decelerations exceed a braking bound (naming the joint, its limit and the bound)."""
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale >= 1.0):
            raise RobotModelError(self.yaml_path, [Problem(self.yaml_path, None, None, "", "stop limits scale must be "
                                                           f"a number >= 1 (1: the motion limits), got {scale!r}")])
        scaled = replace(self, stop_acceleration=self.acceleration * float(scale),
                         stop_jerk=self.jerk * float(scale), stop_scale=float(scale))
        problems = braking_problems(scaled)
        if problems:
            raise RobotModelError(self.yaml_path, [Problem(self.yaml_path, None, None, "", f"stop limits at {scale:g}x "
                                                           f"the motion limits: {p}") for p in problems])
        return scaled

    def configuration(self, name: str) -> np.ndarray:
        """The named arm configuration; raises KeyError listing the known ones."""
        if name not in self.configurations:
            raise KeyError(f"unknown arm configuration {name!r}; known: {', '.join(sorted(self.configurations))}")
        return self.configurations[name].copy()

    def location(self, name: str) -> tuple[float, float, float]:
        """The named base location (x, y, yaw); raises KeyError listing the known ones."""
        if name not in self.locations:
            raise KeyError(f"unknown base location {name!r}; known: {', '.join(sorted(self.locations))}")
        return self.locations[name]

    def full_configuration(self, arm: str, location: str) -> np.ndarray:
        """The full joint vector for a named base location and a named arm configuration."""
        q = np.zeros(len(self.joint_names))
        q[self.base_indices] = self.location(location)
        q[self.arm_indices] = self.configuration(arm)
        return q


_MISSING = object()


class _Keys:
    """Reads keys of the loaded YAML; a missing or bad key is a problem at its line and reading goes on."""

    def __init__(self, problems: Problems) -> None:
        self.problems = problems

    def require(self, container: Any, key: str, where: str = "") -> Any:
        """``container[key]``, or ``_MISSING`` (a problem: ``missing key 'WHERE KEY'``)."""
        if not isinstance(container, Mapping) or key not in container:
            self.problems.note(max(line_of(container), 1), f"missing key '{where}{key}'")
            return _MISSING
        return container[key]

    def problem(self, container: Any, key: Any, text: str) -> None:
        self.problems.note(max(line_of(container, key), 1), text)

    def floats(self, container: Any, key: Any, n: int | None, name: str) -> np.ndarray | None:
        """``n`` finite numbers (a list, or one number when ``n`` is 1) at ``container[key]``, or None (a problem)."""
        value = container[key]
        items = value if isinstance(value, list) else [value]
        if (not items or (n is not None and len(items) != n) or n != 1 and not isinstance(value, list)
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                           for x in items)):
            count = "a finite number" if n == 1 else f"{n if n else 'some'} finite numbers"
            self.problem(container, key, f"key '{name}' must be {count}, got {brief_repr(value)}")
            return None
        return np.asarray(items, dtype=float)

    def joint_list(self, data: Mapping[str, Any], key: str, names: tuple[str, ...]) -> tuple[str, ...] | None:
        value = self.require(data, key)
        if value is _MISSING:
            return None
        if not isinstance(value, list) or not all(isinstance(j, str) for j in value):
            self.problem(data, key, f"key '{key}' must be a list of joint names, got {brief_repr(value)}")
            return None
        for j in value:
            if names and j not in names:
                self.problem(data, key, f"key '{key}' names joint {short(repr(j))}, which is not under 'joints'")
                return None
        return tuple(value)


def _joint_limits(keys: _Keys, joints: Mapping[Any, Any]) -> dict[str, list[float]]:
    limits: dict[str, list[float]] = {k: [] for k in ("lower", "upper", *LIMIT_KEYS[1:], *STOP_KEYS)}
    for j, spec in joints.items():
        where = f"joints.{short(j)}."
        if isinstance(spec, Mapping):
            for key in spec:
                if key not in JOINT_KEYS:
                    keys.problem(spec, key, unknown_key(key, JOINT_KEYS, f"in '{where.rstrip('.')}'", given=spec))
        if keys.require(spec, "position", where) is not _MISSING:
            pos = keys.floats(spec, "position", 2, f"{where}position")
            if pos is not None and pos[0] >= pos[1]:
                keys.problem(spec, "position", f"key '{where}position' needs lower < upper, got {pos.tolist()}")
            elif pos is not None:
                limits["lower"].append(float(pos[0]))
                limits["upper"].append(float(pos[1]))
        for k in LIMIT_KEYS[1:]:
            if keys.require(spec, k, where) is _MISSING:
                continue
            value = keys.floats(spec, k, 1, f"{where}{k}")
            if value is not None and value[0] <= 0:
                keys.problem(spec, k, f"key '{where}{k}' must be > 0, got {float(value[0])}")
            elif value is not None:
                limits[k].append(float(value[0]))
        for k, motion in STOP_KEYS.items():
            _stop_limit(keys, spec, k, motion, where, limits)
    return limits


def _stop_limit(keys: _Keys, spec: Any, key: str, motion: str, where: str, limits: dict[str, list[float]]) -> None:
    """An optional stop limit: a number >= the joint's motion limit (a protective stop brakes at least as hard as
    a planned motion); absent, the motion limit."""
    base = spec.get(motion) if isinstance(spec, Mapping) else None
    base_ok = isinstance(base, (int, float)) and not isinstance(base, bool) and math.isfinite(base) and base > 0
    if not isinstance(spec, Mapping) or key not in spec:
        limits[key].append(float(base) if base_ok else 0.0)
        return
    value = keys.floats(spec, key, 1, f"{where}{key}")
    if value is None:
        return
    if value[0] <= 0:
        keys.problem(spec, key, f"key '{where}{key}' must be > 0, got {float(value[0])}")
    elif base_ok and value[0] < base:
        keys.problem(spec, key, f"key '{where}{key}' must be >= '{where}{motion}' ({float(base)}): a protective "
                                f"stop brakes at least as hard as a planned motion, got {float(value[0])}")
    else:
        limits[key].append(float(value[0]))


def _named(keys: _Keys, data: Mapping[str, Any], key: str, n: int | None, required: tuple[str, ...]
           ) -> dict[str, np.ndarray]:
    """A mapping of names to ``n`` numbers each, with the ``required`` names."""
    raw = keys.require(data, key)
    if raw is _MISSING:
        return {}
    if not isinstance(raw, Mapping):
        keys.problem(data, key, f"key '{key}' must be a mapping of name to numbers, got {brief_repr(raw)}")
        return {}
    named = {}
    for name in raw:
        value = keys.floats(raw, name, n, f"{key}.{short(name)}")
        if value is not None:
            named[str(name)] = value
    for name in required:
        if name not in raw:
            keys.problem(data, key, f"missing key '{key}.{name}'")
    return named


PACKAGE_URL = "package://"
"""A URDF named ``package://PACKAGE/PATH`` is the file PATH inside the installed Python package PACKAGE (e.g.
``package://pybullet_data/kuka_iiwa/model.urdf``): found without importing it."""


_READ_KEYS = ("name", "urdf", "tool_frame", "tool_offset", "suction", "joints", "base_joints", "arm_joints",
              "configurations", "locations", "braking")


def _package_file(url: str) -> Path | None:
    """The file a ``package://`` URL names, or None when the package is not installed."""
    import importlib.util

    package, _, inner = url[len(PACKAGE_URL):].partition("/")
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0]) / inner


def resolve(name_or_path: str | Path) -> Path:
    """Path of the YAML for a registered robot name (package data under `robot_models/<name>/robot.yaml`) or a path."""
    return datafiles.resolve(name_or_path, package="robot_models", pattern="{name}/robot.yaml",
                             what="robot model", error=RobotModelError)


def load(name_or_path: str | Path, *, stop_scale: float | None = None, check_braking: bool = True) -> RobotModel:
    """Load a robot model by registered name (e.g. "mobile_manipulator") or from a YAML path; validates every key
    and raises :class:`RobotModelError` listing every problem at its line.

    With a ``braking:`` section, a stop_acceleration above a braking bound (:mod:`robot_models.braking`, worked out
    once per process per robot) is a problem at its line, unless ``check_braking`` is False (``wrc robot check``
    reads the limits as they are to print them beside their bounds). ``stop_scale``: the model with every stop limit
    that multiple of its motion limit (:meth:`RobotModel.with_stop_scale`, checked against the bounds likewise)."""
    path = resolve(name_or_path)
    data = load_mapping(path, RobotModelError, "top level must be a mapping, got {found}")
    problems = Problems(path)
    keys = _Keys(problems)
    name = keys.require(data, "name")
    if name is not _MISSING and (not isinstance(name, str) or not name):
        keys.problem(data, "name", f"key 'name' must be a non-empty string, got {brief_repr(name)}")
    urdf_name = keys.require(data, "urdf")
    urdf = path.parent
    if isinstance(urdf_name, str) and urdf_name.startswith(PACKAGE_URL):
        found = _package_file(urdf_name)
        if found is None or not is_file(found):
            keys.problem(data, "urdf", f"key 'urdf' names {short(urdf_name, 200)}, which is not installed")
        else:
            urdf = found
    elif isinstance(urdf_name, str) and urdf_name:
        urdf = path.parent / urdf_name
        if not is_file(urdf):
            keys.problem(data, "urdf", f"key 'urdf' names {short(str(urdf), 200)}, which does not exist")
    elif urdf_name is not _MISSING:
        keys.problem(data, "urdf", f"key 'urdf' must be a file name, got {brief_repr(urdf_name)}")
    joints = keys.require(data, "joints")
    if joints is not _MISSING and (not isinstance(joints, Mapping) or not joints):
        keys.problem(data, "joints", "key 'joints' must be a non-empty mapping of joint name to limits")
    joints = joints if isinstance(joints, Mapping) else {}
    names = tuple(str(j) for j in joints)
    limits = _joint_limits(keys, joints)
    base = keys.joint_list(data, "base_joints", names)
    arm = keys.joint_list(data, "arm_joints", names)
    if base is not None and len(base) not in (0, 3):
        keys.problem(data, "base_joints", f"key 'base_joints' must name 3 joints (x, y, yaw), or none for a fixed "
                                          f"base, got {brief_repr(base)}")
    suction = data.get("suction", _MISSING) if not arm else keys.require(data, "suction")
    force = 0.0
    if isinstance(suction, Mapping):
        for key in suction:
            if key != "holding_force":
                keys.problem(suction, key, unknown_key(key, ("holding_force",), "in 'suction'", given=suction))
    if suction is not _MISSING and keys.require(suction, "holding_force", "suction.") is not _MISSING:
        value = keys.floats(suction, "holding_force", 1, "suction.holding_force")
        if value is not None and value[0] <= 0:
            keys.problem(suction, "holding_force", f"key 'suction.holding_force' must be > 0, got {float(value[0])}")
        force = float(value[0]) if value is not None else 0.0
    # What the panel skills (grasp, position, reposition) need of a mobile manipulator; a fixed-base arm needs a
    # home configuration, a vehicle nothing (its places are optional).
    mobile_manipulator = bool(arm) and bool(base)
    if arm:
        required = ("home", "receiving", "installation") if mobile_manipulator else ("home",)
        configs = _named(keys, data, "configurations", len(arm), required)
    else:
        configs = _named(keys, data, "configurations", None, ()) if "configurations" in data else {}
    locs = (_named(keys, data, "locations", 3, ("receiving",) if mobile_manipulator else ())
            if mobile_manipulator or "locations" in data else {})
    tool_frame = data.get("tool_frame", "tool0")
    if not isinstance(tool_frame, str) or not tool_frame:
        keys.problem(data, "tool_frame", f"key 'tool_frame' must be a frame name, got {brief_repr(tool_frame)}")
    tool_offset = (0.0, 0.0, 0.0)
    if "tool_offset" in data:
        offset = keys.floats(data, "tool_offset", 3, "tool_offset")
        tool_offset = tuple(float(v) for v in offset) if offset is not None else tool_offset  # type: ignore[assignment]
    spec = None
    if "braking" in data and base is not None and arm is not None:
        spec = braking.read_spec(data["braking"], keys.problem, arm_joints=len(arm), has_base=bool(base))
    problems.raise_if_any(RobotModelError, in_line_order=True)
    assert base is not None and arm is not None  # no problems: both were read
    model = RobotModel(
        name=name, urdf_path=urdf.resolve(), yaml_path=path, joint_names=names, base_joints=base, arm_joints=arm,
        position_lower=np.asarray(limits["lower"]), position_upper=np.asarray(limits["upper"]),
        velocity=np.asarray(limits["velocity"]), acceleration=np.asarray(limits["acceleration"]),
        jerk=np.asarray(limits["jerk"]), effort=np.asarray(limits["effort"]), holding_force=force,
        stop_acceleration=np.asarray(limits["stop_acceleration"]), stop_jerk=np.asarray(limits["stop_jerk"]),
        configurations=configs, locations={k: (float(v[0]), float(v[1]), float(v[2])) for k, v in locs.items()},
        tool_frame=tool_frame, tool_offset=tool_offset,
        extra={str(k): v for k, v in data.items() if k not in _READ_KEYS}, braking=spec,
    )
    arm_idx = model.arm_indices
    for cname, q in configs.items():
        bad = (q < model.position_lower[arm_idx]) | (q > model.position_upper[arm_idx])
        if bad.any():
            j = arm[int(np.argmax(bad))]
            keys.problem(data["configurations"], cname,
                         f"key 'configurations.{short(cname)}' puts joint {j!r} outside its position limits")
    problems.raise_if_any(RobotModelError, in_line_order=True)
    if stop_scale is not None:
        return model.with_stop_scale(stop_scale)
    if spec is not None and check_braking:
        for joint, text in _braking_checks(model):
            where = data["joints"][joint]
            keys.problem(where, "stop_acceleration" if "stop_acceleration" in where else None,
                         f"{braking.source(path)}: {text}")
        problems.raise_if_any(RobotModelError, in_line_order=True)
    return model


def _braking_checks(model: RobotModel) -> list[tuple[str, str]]:
    """(joint, message) for every stop deceleration above a braking bound (each joint once, its tightest bound)."""
    if model.braking is None:
        return []
    try:
        bounds = braking.bounds_of(model)
    except ValueError as err:
        return [(model.joint_names[0], str(err))]
    out: dict[str, str] = {}
    for joint, limit, bound, which in bounds.violations():
        out.setdefault(joint, braking.describe(model, bounds, joint, limit, bound, which))
    return list(out.items())


def braking_problems(model: RobotModel) -> list[str]:
    """The messages of every stop deceleration of ``model`` above a braking bound (none: within them, or no
    ``braking`` section)."""
    return [text for _, text in _braking_checks(model)]
