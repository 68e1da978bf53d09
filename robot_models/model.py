"""`RobotModel`: a robot's URDF plus its operating description (limits, suction, named configurations and places)."""
from __future__ import annotations

import importlib.resources
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

LIMIT_KEYS: tuple[str, ...] = ("position", "velocity", "acceleration", "jerk", "effort")


class RobotModelError(ValueError):
    """A robot description file is missing, unreadable or has a missing/bad key (the message names both)."""


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A robot description: joint order, limits per joint (arrays in joint order), suction and named poses.

    Attributes:
        name: The robot's name.
        urdf_path: Absolute path of the URDF.
        yaml_path: Absolute path of the YAML this model was loaded from.
        joint_names: All actuated joints, in order (base joints first, then the arm).
        base_joints / arm_joints: The two joint groups (names).
        position_lower / position_upper / velocity / acceleration / jerk / effort: Limits, shape (n,).
        holding_force: Force (N) the suction cup holds before the held object tears off.
        configurations: Named arm configurations (arm joint positions, shape (6,)).
        locations: Named base locations (x, y, yaw).
        tool_frame: Name of the tool frame (its +z points out of the cup face).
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
    configurations: Mapping[str, np.ndarray] = field(default_factory=dict)
    locations: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    tool_frame: str = "tool0"

    def indices(self, joints: tuple[str, ...] | list[str]) -> np.ndarray:
        """Indices of `joints` in `joint_names`; raises KeyError naming an unknown joint."""
        out = []
        for j in joints:
            if j not in self.joint_names:
                raise KeyError(f"joint {j!r} is not in robot {self.name!r}; joints: {', '.join(self.joint_names)}")
            out.append(self.joint_names.index(j))
        return np.asarray(out, dtype=int)

    @property
    def arm_indices(self) -> np.ndarray:
        """Indices of the arm joints in the full joint vector."""
        return self.indices(list(self.arm_joints))

    @property
    def base_indices(self) -> np.ndarray:
        """Indices of the base joints (x, y, yaw) in the full joint vector."""
        return self.indices(list(self.base_joints))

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


def _require(data: Mapping[str, Any], key: str, path: Path, where: str = "") -> Any:
    if not isinstance(data, Mapping) or key not in data:
        raise RobotModelError(f"{path}: missing key '{where}{key}'")
    return data[key]


def _floats(value: Any, n: int | None, path: Path, key: str) -> np.ndarray:
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise RobotModelError(f"{path}: key '{key}' must be numbers, got {value!r}") from exc
    if arr.ndim > 1 or (n is not None and arr.size != n) or not np.all(np.isfinite(arr)):
        raise RobotModelError(f"{path}: key '{key}' must be {n if n else 'some'} finite numbers, got {value!r}")
    return arr


def resolve(name_or_path: str | Path) -> Path:
    """Path of the YAML for a registered robot name (package data under `robot_models/<name>/robot.yaml`) or a path."""
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")) or Path(text).is_file():
        path = Path(text).expanduser().resolve()
        if not path.is_file():
            raise RobotModelError(f"robot description {path} does not exist")
        return path
    candidate = importlib.resources.files("robot_models") / text / "robot.yaml"
    if not candidate.is_file():
        known = sorted(
            p.name for p in importlib.resources.files("robot_models").iterdir()
            if p.is_dir() and (p / "robot.yaml").is_file()
        )
        raise RobotModelError(f"unknown robot model {text!r}; known: {', '.join(known)} (or pass a path to a YAML)")
    return Path(str(candidate)).resolve()


def load(name_or_path: str | Path) -> RobotModel:
    """Load a robot model by registered name (e.g. "mobile_manipulator") or from a YAML path; validates every key."""
    path = resolve(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise RobotModelError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, Mapping):
        raise RobotModelError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    name = str(_require(data, "name", path))
    urdf = path.parent / str(_require(data, "urdf", path))
    if not urdf.is_file():
        raise RobotModelError(f"{path}: key 'urdf' names {urdf}, which does not exist")
    joints = _require(data, "joints", path)
    if not isinstance(joints, Mapping) or not joints:
        raise RobotModelError(f"{path}: key 'joints' must be a non-empty mapping of joint name to limits")
    names = tuple(str(j) for j in joints)
    limits: dict[str, list[float]] = {k: [] for k in ("lower", "upper", *LIMIT_KEYS[1:])}
    for j in names:
        spec = joints[j]
        pos = _floats(_require(spec, "position", path, f"joints.{j}."), 2, path, f"joints.{j}.position")
        if pos[0] >= pos[1]:
            raise RobotModelError(f"{path}: key 'joints.{j}.position' needs lower < upper, got {pos.tolist()}")
        limits["lower"].append(pos[0])
        limits["upper"].append(pos[1])
        for k in LIMIT_KEYS[1:]:
            v = float(_floats(_require(spec, k, path, f"joints.{j}."), 1, path, f"joints.{j}.{k}")[0])
            if v <= 0:
                raise RobotModelError(f"{path}: key 'joints.{j}.{k}' must be > 0, got {v}")
            limits[k].append(v)
    base = tuple(str(j) for j in _require(data, "base_joints", path))
    arm = tuple(str(j) for j in _require(data, "arm_joints", path))
    for group, key in ((base, "base_joints"), (arm, "arm_joints")):
        for j in group:
            if j not in names:
                raise RobotModelError(f"{path}: key '{key}' names joint {j!r}, which is not under 'joints'")
    if len(base) != 3:
        raise RobotModelError(f"{path}: key 'base_joints' must name 3 joints (x, y, yaw), got {list(base)}")
    suction = _require(data, "suction", path)
    force = float(_floats(_require(suction, "holding_force", path, "suction."), 1, path, "suction.holding_force")[0])
    if force <= 0:
        raise RobotModelError(f"{path}: key 'suction.holding_force' must be > 0, got {force}")
    configs_raw = _require(data, "configurations", path)
    configs = {str(k): _floats(v, len(arm), path, f"configurations.{k}") for k, v in dict(configs_raw).items()}
    for required in ("home", "receiving", "installation"):
        if required not in configs:
            raise RobotModelError(f"{path}: missing key 'configurations.{required}'")
    locs_raw = _require(data, "locations", path)
    locs = {str(k): tuple(float(x) for x in _floats(v, 3, path, f"locations.{k}")) for k, v in dict(locs_raw).items()}
    if "receiving" not in locs:
        raise RobotModelError(f"{path}: missing key 'locations.receiving'")
    model = RobotModel(
        name=name, urdf_path=urdf.resolve(), yaml_path=path, joint_names=names, base_joints=base, arm_joints=arm,
        position_lower=np.asarray(limits["lower"]), position_upper=np.asarray(limits["upper"]),
        velocity=np.asarray(limits["velocity"]), acceleration=np.asarray(limits["acceleration"]),
        jerk=np.asarray(limits["jerk"]), effort=np.asarray(limits["effort"]), holding_force=force,
        configurations=configs, locations=locs,  # type: ignore[arg-type]
        tool_frame=str(data.get("tool_frame", "tool0")),
    )
    arm_idx = model.arm_indices
    for cname, q in configs.items():
        bad = (q < model.position_lower[arm_idx]) | (q > model.position_upper[arm_idx])
        if bad.any():
            j = arm[int(np.argmax(bad))]
            raise RobotModelError(f"{path}: key 'configurations.{cname}' puts joint {j!r} outside its position limits")
    return model
