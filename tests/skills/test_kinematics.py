"""Kinematics (IK reach, unreachable poses, frames) and the robot model loader's errors."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.skills.robot_yaml import write_robot_yaml as _write
from robot_models.model import RobotModel, RobotModelError, load
from skills.kinematics import Kinematics, UnreachablePoseError, matrix_to_quat, quat_to_matrix


@pytest.fixture(scope="module")
def kin(model: RobotModel) -> Kinematics:
    return Kinematics(model.urdf_path, model.joint_names, model.position_lower, model.position_upper)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1))))


def _random_q(model: RobotModel, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = model.full_configuration("home", "receiving")
    q[:3] = rng.uniform([-2, -2, -np.pi], [2, 2, np.pi])
    q[model.arm_indices] = rng.uniform([-np.pi, -1.5, -2.6, -np.pi, -np.pi, -np.pi],
                                       [np.pi, 1.5, 2.6, np.pi, np.pi, np.pi])
    return q


@pytest.mark.parametrize("whole_body", [False, True])
@pytest.mark.parametrize("seed", range(20))
def test_ik_reaches_sampled_poses(model: RobotModel, kin: Kinematics, seed: int, whole_body: bool) -> None:
    q_goal = _random_q(model, seed)
    goal = kin.fk(q_goal)
    start = model.full_configuration("home", "receiving")
    start[:3] = q_goal[:3] if not whole_body else q_goal[:3] + [0.2, -0.1, 0.1]
    sol = kin.ik(goal.translation, goal.rotation, start, joints=None if whole_body else model.arm_indices)
    reached = kin.fk(sol.q)
    assert np.linalg.norm(reached.translation - goal.translation) < 1e-3
    assert _angle(reached.rotation, goal.rotation) < 0.5
    assert np.all(sol.q >= model.position_lower - 1e-9) and np.all(sol.q <= model.position_upper + 1e-9)
    if not whole_body:
        assert np.array_equal(sol.q[:3], start[:3])  # the base did not move


def test_unreachable_pose_raises_with_residual(model: RobotModel, kin: Kinematics) -> None:
    start = model.full_configuration("installation", "receiving")
    with pytest.raises(UnreachablePoseError, match=r"unreachable: best residual [0-9.]+ mm, [0-9.]+ deg") as info:
        kin.ik([5.0, -1.0, 1.3], np.eye(3), start, joints=model.arm_indices)
    assert info.value.position_mm > 1000


def test_frames(model: RobotModel, kin: Kinematics) -> None:
    with pytest.raises(KeyError, match="frame 'nope' not found"):
        kin.fk(np.zeros(9), "nope")
    q = model.full_configuration("installation", "installation_1")
    pos, quat = kin.pose(q)
    assert np.allclose(pos, [2.98, -0.5, 1.3], atol=1e-3)  # slot 1 face centre
    rot = quat_to_matrix(quat)
    assert np.allclose(rot[:, 2], [1, 0, 0], atol=1e-6)  # cup faces the wall
    assert abs(rot[2, 0]) < 1e-6  # tool x (the panel's long edge) is horizontal
    assert np.allclose(quat_to_matrix(matrix_to_quat(rot)), rot)
    assert kin.jacobian(q).shape == (6, 9)


@pytest.mark.parametrize("slot", range(4))
def test_installation_locations_put_the_cup_on_the_slot(model: RobotModel, kin: Kinematics, slot: int) -> None:
    pos, _ = kin.pose(model.full_configuration("installation", f"installation_{slot}"))
    assert np.linalg.norm(pos - [2.98, -1.5 + slot, 1.3]) < 1e-3


def test_receiving_holds_cup_forward_at_1_1_m(model: RobotModel, kin: Kinematics) -> None:
    pos, quat = kin.pose(model.full_configuration("receiving", "receiving"))
    assert pos[2] == pytest.approx(1.1, abs=1e-3)
    assert np.allclose(quat_to_matrix(quat)[:, 2], [1, 0, 0], atol=1e-6)




@pytest.mark.parametrize("edit,message", [
    ({"suction": None}, "missing key 'suction'"),
    ({"joints.elbow.jerk": None}, "missing key 'joints.elbow.jerk'"),
    ({"joints.elbow.velocity": -1.0}, "'joints.elbow.velocity' must be > 0"),
    ({"configurations.installation": None}, "missing key 'configurations.installation'"),
    ({"locations.receiving": [1.0, 2.0]}, "'locations.receiving' must be 3"),
    ({"arm_joints": ["shoulder_pan", "knee"]}, "names joint 'knee'"),
])
def test_loader_names_file_and_bad_key(tmp_path: Path, model: RobotModel, edit: dict, message: str) -> None:
    path = _write(tmp_path, model, edit)
    with pytest.raises(RobotModelError, match=message) as info:
        load(path)
    assert str(path) in str(info.value)


def test_loader_by_name_and_path(model: RobotModel, tmp_path: Path) -> None:
    again = load(model.yaml_path)
    assert again.yaml_path == model.yaml_path and again.joint_names == model.joint_names
    assert model.holding_force > 0 and model.tool_frame == "tool0"
    assert set(model.locations) >= {"receiving", *(f"installation_{i}" for i in range(4))}
    with pytest.raises(RobotModelError, match="unknown robot model 'r2d2'; known: kuka_iiwa, mobile_manipulator, ugv"):
        load("r2d2")
