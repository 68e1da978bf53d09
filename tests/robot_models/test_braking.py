"""Braking bounds from physics (robot_models.braking): the closed forms they reduce to, the loader's rejection of a
stop limit above one, the stop-limits scale, and `wrc robot check`."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pytest

from robot_models import braking
from robot_models.commands import check_main
from robot_models.model import RobotModel, RobotModelError, load
from skills.kinematics import Kinematics
from tests.skills.robot_yaml import write_robot_yaml

G = braking.GRAVITY


@pytest.fixture(scope="module")
def ugv() -> RobotModel:
    return load("ugv")


@pytest.fixture(scope="module")
def iiwa() -> RobotModel:
    return load("kuka_iiwa")


def only(model: RobotModel, joints: dict[str, float]) -> np.ndarray:
    """Stop decelerations with only ``joints`` braking (the others at ~0)."""
    limits = np.full(len(model.joint_names), 1e-12)
    for joint, value in joints.items():
        limits[model.joint_names.index(joint)] = value
    return limits


def test_masses_come_from_the_urdf(model: RobotModel, ugv: RobotModel, iiwa: RobotModel) -> None:
    # robot.urdf: chassis 150, shoulder 7, upper arm 12, forearm 6, wrists 2 + 2 + 1, cup 0.5, tool0, virtual base
    # (Pinocchio does not count the root link, world)
    assert braking.braking_model(model).robot_mass == pytest.approx(180.0 + 0.001 + 0.02 + 0.5, abs=1e-6)
    assert braking.braking_model(model).total_mass == pytest.approx(180.521 + 8.0, abs=1e-6)  # + the panel
    assert braking.braking_model(ugv).robot_mass == pytest.approx(44.02, abs=1e-6)  # 40 + 4 wheels + virtual base (not world)
    assert braking.braking_model(iiwa).total_mass == pytest.approx(braking.braking_model(iiwa).robot_mass + 2.0)


@pytest.mark.parametrize("criterion", ["tipping", "skidding"])
def test_a_translating_chassis_obeys_the_closed_forms(ugv: RobotModel, criterion: str) -> None:
    # The UGV's COM lies on its yaw axis: a chassis deceleration a (a planar vector: x and y brake together, |a| =
    # sqrt(2) a_axis) tips it when a z_c / g exceeds the nearest edge (the wheels at y = +-0.34), skids it beyond mu g.
    bm = braking.braking_model(ugv)
    z_c = float(bm.postures[0].com[2])
    assert z_c == pytest.approx((40 * 0.2 + 4 * 0.101 + 2.0 * 0.315) / 46.021, abs=1e-3)
    bounds = bm.bounds(only(ugv, {"base_x": 1.0, "base_y": 1.0}))
    expected = {"tipping": G * 0.34 / z_c, "skidding": 0.5 * G}[criterion]
    assert bounds.bound(criterion, "base_x") * math.sqrt(2) == pytest.approx(expected, rel=1e-6)


def test_the_zmp_shift_of_a_braking_chassis_is_a_z_over_g(model: RobotModel) -> None:
    # Chassis translation only, arm at rest: per posture the bound is g * (the COM's smallest edge margin) / z_c.
    bm = braking.braking_model(model)
    polygon = np.asarray(bm.spec.support_polygon)
    expected = min(G * min(min(0.35 - p.com[0], 0.35 + p.com[0]), min(0.25 - p.com[1], 0.25 + p.com[1])) / p.com[2]
                   for p in bm.postures)
    assert polygon.max(axis=0) == pytest.approx([0.35, 0.25])
    bounds = bm.bounds(only(model, {"base_x": 1.0, "base_y": 1.0}))
    assert bounds.bound("tipping", "base_x") * math.sqrt(2) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("joint,axis", [("lbr_iiwa_joint_1", "z"), ("lbr_iiwa_joint_7", "flange")])
def test_the_cup_bound_of_one_joint_is_the_holding_force_over_the_lever_arm(iiwa: RobotModel, joint: str,
                                                                               axis: str) -> None:
    # One revolute joint braking at alpha moves the load's centre at alpha * r (r: its distance from the joint's
    # axis, from forward kinematics here); the cup holds while 2 m (alpha r + g) <= 200 N.
    bm = braking.braking_model(iiwa)
    kin = Kinematics(iiwa.urdf_path, iiwa.joint_names)
    j = iiwa.joint_names.index(joint)
    frame = f"lbr_iiwa_link_{j + 1}"
    worst = 0.0
    for p in bm.postures:
        tool = kin.fk(p.q, iiwa.tool_frame)
        centre = tool.act(np.array([0.0, 0.0, 0.06 + 0.015]))
        joint_frame = kin.fk(p.q, frame)
        z = joint_frame.rotation[:, 2]
        d = centre - joint_frame.translation
        worst = max(worst, float(np.linalg.norm(d - (d @ z) * z)))
    if axis == "flange":
        assert worst == pytest.approx(0.0, abs=1e-6)  # the load is centred on joint 7's axis: no lever arm
        assert bm.bounds(only(iiwa, {joint: 1.0})).bound("cup", joint) > 1e6
        return
    capacity = 200.0 / (2.0 * 2.0) - G
    assert bm.bounds(only(iiwa, {joint: 1.0})).bound("cup", joint) == pytest.approx(capacity / worst, rel=1e-6)


def test_tipping_and_skidding_do_not_apply_to_a_fixed_base_nor_the_cup_to_a_vehicle(iiwa: RobotModel,
                                                                                      ugv: RobotModel) -> None:
    a, b = braking.bounds_of(iiwa), braking.bounds_of(ugv)
    assert set(a.not_applicable) == {"tipping", "skidding"} and a.bound("tipping", "lbr_iiwa_joint_1") is None
    assert set(b.not_applicable) == {"cup"} and b.bound("cup", "base_x") is None


@pytest.mark.parametrize("robot,scale", [("mobile_manipulator", 1.248), ("ugv", 5.781), ("kuka_iiwa", 6.449)])
def test_the_largest_scale_of_the_motion_limits(robot: str, scale: float) -> None:
    model = load(robot)
    assert braking.braking_model(model).bounds(model.acceleration).scale == pytest.approx(scale, abs=1e-3)


def test_the_bounds_are_worked_out_once_per_robot() -> None:
    assert braking.braking_model(load("mobile_manipulator")) is braking.braking_model(load("mobile_manipulator"))


def test_the_loader_rejects_a_stop_limit_above_a_bound_naming_joint_limit_and_bound(tmp_path: Path,
                                                                                      model: RobotModel) -> None:
    path = write_robot_yaml(tmp_path, model, {"joints.base_x.stop_acceleration": 2.0})
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "stop_acceleration: 2.0" in text)
    with pytest.raises(RobotModelError, match=rf"robot.yaml:{line}: .*base_x stop_acceleration 2 m/s\^2 exceeds the "
                                              r"tipping bound [\d.]+ m/s\^2 \(ZMP outside the support polygon with "
                                              r"the panel \(8 kg\), in .*, the arm braking at its stop limits"):
        load(path)
    assert load(path, check_braking=False).stop_acceleration[0] == 2.0  # for `wrc robot check` to print


@pytest.mark.parametrize("edit,message", [
    ({"braking.friction": 0.0}, r"key 'braking.friction' must be a number in \(0, 2\], got 0.0"),
    ({"braking.support_polygon": [[0.35, 0.25], [0.35, -0.25], [-0.35, -0.25]]},
     r"key 'braking.support_polygon' must be a convex polygon, its points counter-clockwise"),
    ({"braking.fixed_base": True}, r"key 'braking.fixed_base' is true but the robot has base joints"),
    ({"braking.load.mass": -8}, r"key 'braking.load.mass' must be a number > 0 \(kg\), got -8"),
    ({"braking.load.held": "hand"}, r"key 'braking.load.held' must be cup or chassis, got 'hand'"),
    ({"braking.sample.random": 1000}, r"key 'braking.sample.random' must be an integer in 0..200, got 1000"),
    ({"braking.postures.reach_left": [1.0, 2.0]}, r"key 'braking.postures.reach_left' must be 6 finite numbers"),
    ({"braking.support_polygon": None}, r"missing key 'braking.support_polygon' \(a robot with a moving base\)"),
    ({"braking.wheels": 4}, r"unknown key 'wheels' in 'braking'; expected one of "),
])
def test_a_bad_braking_section_is_a_problem_at_its_line(tmp_path: Path, model: RobotModel, edit: dict,
                                                        message: str) -> None:
    with pytest.raises(RobotModelError, match=r"robot.yaml:\d+: " + message):
        load(write_robot_yaml(tmp_path, model, edit))


@pytest.mark.parametrize("scale", [1.0, 1.2])
def test_stop_limits_as_a_multiple_of_the_motion_limits(model: RobotModel, scale: float) -> None:
    scaled = model.with_stop_scale(scale)
    assert scaled.stop_scale == scale and scaled.stop_acceleration == pytest.approx(model.acceleration * scale)
    assert scaled.stop_jerk == pytest.approx(model.jerk * scale) and model.stop_scale is None
    assert load("mobile_manipulator", stop_scale=scale).stop_acceleration == pytest.approx(scaled.stop_acceleration)


@pytest.mark.parametrize("scale,message", [
    (2.0, r"stop limits at 2x the motion limits: base_x stop_acceleration 1 m/s\^2 exceeds the tipping bound 0 m/s\^2"),
    (4.0, r"stop limits at 4x the motion limits: base_x stop_acceleration 2 m/s\^2 exceeds the (cup|tipping) bound"),
    (0.5, r"stop limits scale must be a number >= 1 \(1: the motion limits\), got 0.5"),
])
def test_a_stop_limits_scale_beyond_the_bounds_is_refused(model: RobotModel, scale: float, message: str) -> None:
    with pytest.raises(RobotModelError, match=message):
        model.with_stop_scale(scale)


def test_wrc_robot_check_prints_the_bounds_and_fails_on_a_limit_above_one(tmp_path: Path, model: RobotModel,
                                                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert check_main(argparse.Namespace(robots=[])) == 0
    out = capsys.readouterr().out
    assert "base  base_x                   0.6 m/s^2    0.741      2.3      1.7  ok" in out
    assert "arm   lbr_iiwa_joint_1        10 rad/s^2        -        -     19.5  ok" in out
    assert "tipping: n/a (fixed base" in out and out.count("ok: every stop limit is within its bounds") == 3
    path = write_robot_yaml(tmp_path, model, {"joints.shoulder_pan.stop_acceleration": 8.0})
    assert check_main(argparse.Namespace(robots=[str(path)])) == 1
    out = capsys.readouterr().out
    assert "EXCEEDS tipping, cup" in out and "NOT OK" in out
