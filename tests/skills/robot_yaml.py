"""Writing an edited copy of the robot YAML for loader tests (shared by the kinematics and stopping tests)."""

from __future__ import annotations

from pathlib import Path

import yaml

from robot_models.model import RobotModel


def write_robot_yaml(tmp_path: Path, model: RobotModel, edit: dict) -> Path:
    """``robot.yaml`` of ``model`` with dotted keys of ``edit`` set (None deletes), its URDF path absolute."""
    data = yaml.safe_load(model.yaml_path.read_text())
    data["urdf"] = str(model.urdf_path)
    for key, value in edit.items():
        *parents, last = key.split(".")
        node = data
        for k in parents:
            node = node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path
