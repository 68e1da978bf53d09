"""A protective stop: planned from a velocity it matches the closed form of a jerk-limited stop, a skill's stop()
brakes within the STOP limits (harder than the motion limits), and the Cartesian stopping distance bounds how far
any point of the robot really travels."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.skills.robot_yaml import write_robot_yaml as _write
from robot_models.model import RobotModel, RobotModelError, load
from skills.kinematics import REFINE_ABOVE, Kinematics, Load
from skills.trajectory import JointTrajectory, StopPlanner

DT = 1.0 / 240.0


def closed_form(v: float, a: float, j: float) -> tuple[float, float]:
    """Time and distance of the time-optimal stop from speed v at zero acceleration, deceleration <= a, jerk <= j.

    Reaching full deceleration takes a / j and gives up a^2 / j of speed in the two jerk phases: if v > a^2 / j the
    profile is a trapezoid, T = v / a + a / j; else a triangle that never reaches a, T = 2 sqrt(v / j). The velocity
    curve is point-symmetric about (T / 2, v / 2), so the distance is v T / 2 in both cases."""
    t = v / a + a / j if v > a * a / j else 2.0 * math.sqrt(v / j)
    return t, v * t / 2.0


@pytest.fixture(scope="module")
def kin(model: RobotModel) -> Kinematics:
    return Kinematics(model.urdf_path, model.joint_names)


@pytest.mark.parametrize("v", [0.05, 0.2, 0.5, -0.5])  # chassis: a^2 / j = 0.2 m/s, so both profiles
def test_stop_of_one_joint_matches_the_closed_form(model: RobotModel, v: float) -> None:
    a, j = float(model.stop_acceleration[0]), float(model.stop_jerk[0])
    stop = StopPlanner(model.stop_acceleration[:1], model.stop_jerk[:1]).plan(np.array([v]))
    t, d = closed_form(abs(v), a, j)
    assert stop.duration == pytest.approx(t, rel=1e-9)
    assert stop.travel[0] == pytest.approx(d, rel=1e-9)
    assert stop.path[0, 0] == 0.0 and stop.path[-1, 0] == pytest.approx(math.copysign(d, v), rel=1e-9)
    assert np.all(np.diff(stop.path[:, 0]) * np.sign(v) >= 0)  # monotone: the joint never turns back


def test_several_joints_stop_each_as_fast_as_it_can(model: RobotModel) -> None:
    v = np.array([0.4, -0.3, 0.2, 0.5, 0.0, -0.8, 0.1, 0.0, 1.2])
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk).plan(v)
    expected = [closed_form(abs(x), a, j) for x, a, j in zip(v, model.stop_acceleration, model.stop_jerk)]
    assert stop.duration == pytest.approx(max(t for t, _ in expected), rel=1e-9)  # the slowest joint
    assert stop.travel == pytest.approx([d for _, d in expected], rel=1e-9, abs=1e-12)


def test_at_rest_there_is_nothing_to_stop(model: RobotModel) -> None:
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk).plan(np.zeros(9), np.full(9, 0.3))
    assert stop.duration == 0.0 and not np.any(stop.travel) and stop.path.shape == (1, 9)


def test_only_an_acceleration_that_speeds_a_joint_up_lengthens_the_stop(model: RobotModel) -> None:
    planner = StopPlanner(model.stop_acceleration[:1], model.stop_jerk[:1])
    cruise = planner.plan(np.array([0.4]))
    speeding_up = planner.plan(np.array([0.4]), np.array([0.5]))
    braking = planner.plan(np.array([0.4]), np.array([-1.5]))  # a deceleration under way is not counted on
    assert speeding_up.duration > cruise.duration and speeding_up.travel[0] > cruise.travel[0]
    assert braking.duration == cruise.duration and braking.travel[0] == cruise.travel[0]
    # An estimate beyond the stop limit is clipped to it.
    clipped = planner.plan(np.array([0.4]), np.array([50.0]))
    assert clipped.duration == planner.plan(np.array([0.4]), model.stop_acceleration[:1]).duration


def test_planner_rejects_bad_input(model: RobotModel) -> None:
    with pytest.raises(ValueError, match="same shape"):
        StopPlanner(model.stop_acceleration, model.stop_jerk[:3])
    with pytest.raises(ValueError, match="> 0"):
        StopPlanner(np.array([1.0, 0.0]), np.array([1.0, 1.0]))
    planner = StopPlanner(model.stop_acceleration, model.stop_jerk)
    with pytest.raises(ValueError, match="velocity must be 9 finite numbers"):
        planner.plan(np.array([np.nan] * 9))


@pytest.mark.parametrize("group", ["arm", "base"])
def test_brake_decelerates_within_the_stop_limits_not_the_motion_limits(model: RobotModel, group: str) -> None:
    idx = model.arm_indices if group == "arm" else model.base_indices
    traj = JointTrajectory(model.velocity[idx], model.acceleration[idx], model.jerk[idx], DT,
                           model.position_lower[idx], model.position_upper[idx],
                           stop_acceleration=model.stop_acceleration[idx], stop_jerk=model.stop_jerk[idx])
    traj.start(np.zeros(len(idx)), np.full(len(idx), 1.5))
    points = [traj.step() for _ in range(int(1.2 / DT))]  # at cruise speed (or nearly) by now
    v0 = points[-1].velocity
    predicted = StopPlanner(model.stop_acceleration[idx], model.stop_jerk[idx]).plan(v0, points[-1].acceleration)
    traj.brake()
    positions = [points[-1].position]
    steps = 0
    while True:
        pt = traj.step()
        positions.append(pt.position)
        steps += 1
        if pt.finished:
            break
    q = np.asarray(positions)
    vel = np.diff(q, axis=0) / DT
    acc = np.diff(vel, axis=0) / DT
    assert np.all(np.abs(acc) <= model.stop_acceleration[idx] * 1.02 + 1e-6)
    assert np.any(np.abs(acc) > model.acceleration[idx] * 1.1)  # harder than any planned motion may brake (1.15-1.2x)
    assert steps * DT == pytest.approx(predicted.duration, abs=2 * DT)  # as long as the stop the robot reports
    assert np.all(np.abs(q[-1] - q[0]) <= predicted.travel + 1e-6)
    # The next start plans within the motion limits again.
    traj.start(q[-1], q[-1] + 0.3)
    again = np.asarray([traj.step().position for _ in range(400)])
    acc = np.diff(np.diff(again, axis=0) / DT, axis=0) / DT
    assert np.all(np.abs(acc) <= model.acceleration[idx] * 1.02 + 1e-6)


def test_trajectory_without_stop_limits_brakes_at_its_motion_limits(model: RobotModel) -> None:
    idx = model.base_indices
    traj = JointTrajectory(model.velocity[idx], model.acceleration[idx], model.jerk[idx], DT)
    traj.start(np.zeros(3), np.full(3, 2.0))
    last = [traj.step() for _ in range(480)][-1]
    traj.brake()
    q = [last.position]
    while not (pt := traj.step()).finished:
        q.append(pt.position)
    acc = np.diff(np.diff(np.asarray(q), axis=0) / DT, axis=0) / DT
    assert np.all(np.abs(acc) <= model.acceleration[idx] * 1.02 + 1e-6)


# ---------------------------------------------------------------------------------------- stopping distance

def _points(kin: Kinematics, q: np.ndarray) -> np.ndarray:
    """Points on the surface of every bounding sphere of the robot's collision geometry (and its centre) at q."""
    centres, rotations = kin._geometry_poses(q)  # noqa: SLF001 - the geometry the bound is about
    dirs = np.vstack([np.zeros(3), np.eye(3), -np.eye(3), np.array([[1, 1, 1], [1, -1, 1], [-1, 1, -1]]) / math.sqrt(3)])
    radius = kin._sphere_radius  # noqa: SLF001
    return np.concatenate([c + np.einsum("ij,kj->ki", r, dirs) * rad for c, r, rad in zip(centres, rotations, radius)])


def _true_travel(kin: Kinematics, q: np.ndarray, path: np.ndarray, dense: int = 8) -> float:
    """How far the points of `_points` get from where they are at q along a path (refined between its rows)."""
    start = _points(kin, q)
    rows = np.concatenate([np.linspace(a, b, dense, endpoint=False) for a, b in zip(path[:-1], path[1:])] + [path[-1:]])
    return max(float(np.max(np.linalg.norm(_points(kin, q + row) - start, axis=1))) for row in rows)


def test_lever_arms_come_from_the_urdf(model: RobotModel, kin: Kinematics) -> None:
    arms = dict(zip(model.joint_names, kin.lever_arms()))
    assert arms["base_x"] == arms["base_y"] == 1.0  # prismatic: points move by the joint's own travel
    # The arm: 0.61 m upper arm + 0.57 m forearm + wrist offsets + the cup; the shoulder more than the elbow.
    assert 1.4 < arms["shoulder_lift"] < 1.8 and 0.9 < arms["elbow"] < arms["shoulder_lift"]
    assert arms["base_yaw"] > arms["shoulder_pan"] > arms["wrist_1"] > arms["wrist_3"] > 0


def test_a_translating_base_stops_within_exactly_its_own_travel(model: RobotModel, kin: Kinematics) -> None:
    q = model.full_configuration("installation", "receiving")
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk).plan(np.array([0.3, -0.4, 0, 0, 0, 0, 0, 0, 0]))
    distance = kin.stopping_distance(q, stop.path)
    assert distance == pytest.approx(math.hypot(stop.travel[0], stop.travel[1]), rel=1e-9)  # x and y in quadrature
    assert distance == pytest.approx(_true_travel(kin, q, stop.path), rel=1e-6)


@pytest.mark.parametrize("seed", range(12))
def test_stopping_distance_bounds_how_far_any_point_travels(model: RobotModel, kin: Kinematics, seed: int) -> None:
    rng = np.random.default_rng(seed)
    q = rng.uniform(np.maximum(model.position_lower, -2.5), np.minimum(model.position_upper, 2.5))
    v = rng.uniform(-1.0, 1.0, 9) * model.velocity * (rng.random(9) < 0.7)
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk).plan(v)
    true = _true_travel(kin, q, stop.path)
    distance = kin.stopping_distance(q, stop.path)
    bound = kin.sweep_bound(stop.travel)
    assert true <= distance + 1e-9 and distance <= bound + 1e-9
    assert distance < 2.5 * true + 0.02  # and not far off it


def test_the_arm_s_joints_cancelling_at_the_tool_is_not_counted_twice(model: RobotModel, kin: Kinematics) -> None:
    """From home towards installation the elbow and the wrist turn against the shoulder: the lever-arm bound alone
    adds their effects, forward kinematics along the stop sees the tool move much less."""
    q = model.full_configuration("home", "receiving")
    v = np.zeros(9)
    v[model.arm_indices] = [0.0, 0.536, -0.804, 0.268, 0.0, 0.0]
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk).plan(v)
    distance = kin.stopping_distance(q, stop.path)
    assert _true_travel(kin, q, stop.path) <= distance < 0.6 * kin.sweep_bound(stop.travel)


def _reference_distance(kin: Kinematics, q: np.ndarray, path: np.ndarray, load: Load | None) -> float:
    """`Kinematics.stopping_distance` as its docstring defines it, row by row, with Pinocchio directly."""
    import pinocchio as pin

    bound = kin.sweep_bound(np.max(np.abs(path), axis=0), load)
    if bound <= REFINE_ABOVE:
        return bound

    def spheres(at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pq = np.empty(kin.model.nq)
        pq[kin._to_pin] = at
        pin.forwardKinematics(kin.model, kin.data, pq)
        frames = [kin.data.oMi[j] for j in kin._sphere_joints]
        centres = [frames[k].translation + frames[k].rotation @ kin._sphere_offset[g]
                   for g, k in enumerate(kin._sphere_joint)]
        rotations = [frames[k].rotation for k in kin._sphere_joint]
        if load is not None:
            tool = pin.updateFramePlacement(kin.model, kin.data, kin.frame_id(load.frame))
            centres.append(tool.translation + tool.rotation @ np.asarray(load.centre))
            rotations.append(tool.rotation)
        return np.asarray(centres), np.asarray(rotations)

    radius = np.append(kin._sphere_radius, load.radius) if load is not None else kin._sphere_radius
    c0, r0 = spheres(q)
    best = 0.0
    for k, row in enumerate(path):
        c1, r1 = spheres(q + row)
        angle = np.array([np.arccos(np.clip((np.trace(a @ b.T) - 1.0) / 2.0, -1.0, 1.0)) for a, b in zip(r1, r0)])
        shift = float(np.max(np.linalg.norm(c1 - c0, axis=1) + radius * 2.0 * np.sin(angle / 2.0)))
        after = kin.sweep_bound(np.abs(path[k + 1] - row), load) if k + 1 < len(path) else 0.0
        best = max(best, shift + after)
    return min(best, bound)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("held", [False, True])
def test_stopping_distance_is_its_definition_row_by_row(model: RobotModel, kin: Kinematics, seed: int,
                                                        held: bool) -> None:
    """The fast path (forward kinematics once per distinct row, the rows' poses together, the start's poses kept)
    computes the bound its docstring defines, with repeated rows as a look-ahead path has them, and with a load."""
    rng = np.random.default_rng(100 + seed)
    load = Load("tool0", (0.0, 0.05, 0.3), 0.55) if held else None
    q = rng.uniform(np.maximum(model.position_lower, -2.5), np.minimum(model.position_upper, 2.5))
    v = rng.uniform(-1.0, 1.0, 9) * model.velocity * (rng.random(9) < 0.7)
    stop = StopPlanner(model.stop_acceleration, model.stop_jerk, samples=4).plan(v)
    travel = v * 0.1
    path = np.vstack([np.zeros((1, 9)), travel[None], travel[None] + stop.path])  # rows 1 and 2 are the same
    first = kin.stopping_distance(q, path, load)
    assert first == pytest.approx(_reference_distance(kin, q, path, load), rel=1e-9, abs=1e-7)
    assert kin.stopping_distance(q, path, load) == first  # again, from the kept poses: the same figure
    assert kin.stopping_distance(q, path, None if held else Load("tool0", (0.0, 0.0, 0.2), 0.4)) != first


def test_stopping_distance_rejects_bad_shapes(kin: Kinematics) -> None:
    with pytest.raises(ValueError, match="travel must have shape"):
        kin.sweep_bound(np.zeros(3))
    with pytest.raises(ValueError, match="path"):
        kin.stopping_distance(np.zeros(9), np.zeros(9))


# ------------------------------------------------------------------------------------------ robot.yaml



def test_stop_limits_are_read_and_higher_than_the_motion_limits(model: RobotModel) -> None:
    assert np.all(model.stop_acceleration > model.acceleration) and np.all(model.stop_jerk > model.jerk)
    assert model.stop_acceleration[0] == 0.6 and model.stop_jerk[0] == 20.0  # within the braking bounds


def test_stop_limits_default_to_the_motion_limits(tmp_path: Path, model: RobotModel) -> None:
    loaded = load(_write(tmp_path, model, {"joints.elbow.stop_acceleration": None, "joints.elbow.stop_jerk": None}))
    i = loaded.joint_names.index("elbow")
    assert loaded.stop_acceleration[i] == loaded.acceleration[i] and loaded.stop_jerk[i] == loaded.jerk[i]
    assert loaded.stop_acceleration[0] == model.stop_acceleration[0]


@pytest.mark.parametrize("edit,message", [
    ({"joints.elbow.stop_acceleration": 1.0},
     r"robot.yaml:\d+: key 'joints.elbow.stop_acceleration' must be >= 'joints.elbow.acceleration' \(2.0\)"),
    ({"joints.base_x.stop_jerk": -3.0}, r"robot.yaml:\d+: key 'joints.base_x.stop_jerk' must be > 0"),
    ({"joints.wrist_1.stop_jerk": "fast"}, r"robot.yaml:\d+: key 'joints.wrist_1.stop_jerk' must be a finite number"),
])
def test_bad_stop_limits_are_problems_at_their_line(tmp_path: Path, model: RobotModel, edit: dict, message: str) -> None:
    path = _write(tmp_path, model, edit)
    with pytest.raises(RobotModelError, match=message):
        load(path)
