"""Trajectories stay within velocity, acceleration and jerk limits, reach their targets, and brake within limits."""
from __future__ import annotations

import numpy as np
import pytest

from robot_models.model import RobotModel
from skills.trajectory import JointTrajectory, TrajectoryError

DT = 1.0 / 240.0
TOL = 1.02  # finite differences of a discretised trajectory: small tolerance


def _traj(model: RobotModel, group: str) -> tuple[JointTrajectory, np.ndarray]:
    idx = model.arm_indices if group == "arm" else model.base_indices
    t = JointTrajectory(model.velocity[idx], model.acceleration[idx], model.jerk[idx], DT,
                        model.position_lower[idx], model.position_upper[idx])
    return t, idx


def _check_limits(model: RobotModel, idx: np.ndarray, positions: np.ndarray) -> None:
    v = np.diff(positions, axis=0) / DT
    a = np.diff(v, axis=0) / DT
    j = np.diff(a, axis=0) / DT
    assert np.all(np.abs(v) <= model.velocity[idx] * TOL + 1e-9)
    assert np.all(np.abs(a) <= model.acceleration[idx] * TOL + 1e-6)
    assert np.all(np.abs(j) <= model.jerk[idx] * TOL + 1e-3)


@pytest.mark.parametrize("group", ["arm", "base"])
@pytest.mark.parametrize("seed", range(5))
def test_within_limits_and_reaches_target(model: RobotModel, group: str, seed: int) -> None:
    t, idx = _traj(model, group)
    rng = np.random.default_rng(seed)
    start = rng.uniform(-1.5, 1.5, len(idx))
    target = rng.uniform(-1.5, 1.5, len(idx))
    t.start(start, target)
    points = [start]
    for _ in range(20000):
        pt = t.step()
        points.append(pt.position)
        if pt.finished:
            break
    assert t.finished
    assert np.allclose(points[-1], target, atol=1e-9)
    assert t.duration > 0
    _check_limits(model, idx, np.asarray(points))


@pytest.mark.parametrize("group", ["arm", "base"])
def test_brake_mid_way_stops_within_limits_and_holds(model: RobotModel, group: str) -> None:
    t, idx = _traj(model, group)
    start = np.zeros(len(idx))
    t.start(start, np.full(len(idx), 1.0))
    points = [start]
    for _ in range(240):  # one second in: moving fast
        points.append(t.step().position)
    assert np.max(np.abs(points[-1] - points[-2])) > 0
    t.brake()
    assert t.braking
    for _ in range(5000):
        pt = t.step()
        points.append(pt.position)
        if pt.finished:
            break
    assert t.finished and np.allclose(pt.velocity, 0)
    held = t.step()
    assert held.finished and np.allclose(held.position, points[-1])
    assert np.all(np.abs(held.position) < 1.0)  # stopped short of the target
    _check_limits(model, idx, np.asarray(points + [held.position]))


def test_target_outside_limits(model: RobotModel) -> None:
    t, idx = _traj(model, "arm")
    with pytest.raises(TrajectoryError, match="outside"):
        t.start(np.zeros(6), np.array([0, 0, 3.5, 0, 0, 0]))
