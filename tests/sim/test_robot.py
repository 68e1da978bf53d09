"""SimRobot: agrees with Pinocchio on tool0, tracks set-points, and its suction lifts and carries a panel."""
from __future__ import annotations


import numpy as np
import pybullet as p
import pytest

from executive.catalogue import SkillStatus
from robot_models.model import RobotModel
from sim.panel_installation.robot import SimRobot
from sim.physics import Physics
from skills.interface import RobotInterface
from skills.kinematics import Kinematics
from skills.primitives import ArmToPose, Attach, ChassisToPose
from skills.skill import Skill
from tests.skills.scene_helpers import panel_in_tool, run

TABLE = {"half": (0.6, 0.4, 0.375), "centre": (0.5, -2.6, 0.375)}  # worktable x∈[-0.1,1.1], y∈[-3,-2.2], top 0.75
FLAT_PANEL_HALF = (0.45, 0.30, 0.01)
DOWN = (1.0, 0.0, 0.0, 0.0)  # tool +z = world -z


def _box(world: Physics, half: tuple[float, ...], centre: tuple[float, ...], mass: float) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=world.client)
    return p.createMultiBody(mass, shape, -1, basePosition=list(centre), physicsClientId=world.client)


def _run(skill: Skill, robot: SimRobot, world: Physics, goal: dict, steps: int = 3000) -> SkillStatus:
    skill.setup(robot)
    skill.start(goal)
    return run(skill, world, steps)


def test_implements_robot_interface(physics: Physics, model: RobotModel) -> None:
    assert isinstance(SimRobot(physics, model), RobotInterface)


@pytest.mark.parametrize("seed", range(20))
def test_pybullet_and_pinocchio_agree_on_tool0(physics: Physics, model: RobotModel, seed: int) -> None:
    robot = SimRobot(physics, model)
    kin = Kinematics(model.urdf_path, model.joint_names)
    q = np.random.default_rng(seed).uniform(model.position_lower, model.position_upper)
    robot.reset(q)
    pos, quat = robot.tool_pose()
    ref = kin.fk(q, model.tool_frame)
    assert np.allclose(pos, ref.translation, atol=1e-6)
    rot = np.asarray(p.getMatrixFromQuaternion(quat.tolist())).reshape(3, 3)
    assert np.allclose(rot, ref.rotation, atol=1e-6)


@pytest.mark.parametrize("location,arm", [("receiving", "receiving"), ("installation_1", "installation")])
def test_holds_named_configuration(physics: Physics, model: RobotModel, location: str, arm: str) -> None:
    robot = SimRobot(physics, model, location, arm)
    physics.step(240)
    assert np.max(np.abs(robot.joint_positions() - model.full_configuration(arm, location))) < 1e-3


def test_suction_attaches_only_when_touching(physics: Physics, model: RobotModel) -> None:
    robot = SimRobot(physics, model, "receiving", "receiving")
    pos, _ = robot.tool_pose()
    panel = _box(physics, (0.01, 0.45, 0.3), tuple(pos + [0.05, 0, 0]), 8.0)  # 4 cm gap: not at the cup
    p.createConstraint(panel, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], (pos + [0.05, 0, 0]).tolist(),
                       physicsClientId=physics.client)
    robot.suction_on()
    physics.step(24)
    assert robot.suction_active and not robot.suction_holding() and robot.held_body is None


@pytest.mark.parametrize("holding_force,expect_held", [(None, True), (20.0, False)])
def test_suction_lifts_and_carries_panel_from_table(physics: Physics, model: RobotModel,
                                                    holding_force: float | None, expect_held: bool) -> None:
    _box(physics, TABLE["half"], TABLE["centre"], 0.0)
    panel = _box(physics, FLAT_PANEL_HALF, (0.5, -2.6, 0.76 + 1e-4), 8.0)
    robot = SimRobot(physics, model, (0.5, -1.45, -np.pi / 2), "home", holding_force=holding_force)
    assert _run(ArmToPose(model), robot, physics, {"position": (0.5, -2.6, 0.82), "quaternion": DOWN}) \
        is SkillStatus.SUCCESS
    assert _run(ArmToPose(model), robot, physics, {"position": (0.5, -2.6, 0.7725), "quaternion": DOWN}) \
        is SkillStatus.SUCCESS
    assert _run(Attach(model), robot, physics, {}) is SkillStatus.SUCCESS
    assert robot.held_body == panel
    before = panel_in_tool(physics, robot, panel)
    lift = _run(ArmToPose(model), robot, physics, {"position": (0.5, -2.5, 1.1), "quaternion": DOWN})
    drive = _run(ChassisToPose(model), robot, physics, {"pose": (0.8, -1.0, -np.pi / 2)})
    assert lift is SkillStatus.SUCCESS and drive is SkillStatus.SUCCESS
    if expect_held:
        assert robot.suction_holding()
        assert np.linalg.norm(panel_in_tool(physics, robot, panel) - before) < 5e-3
        assert p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)[0][2] > 1.0
    else:  # overloaded: 20 N cannot hold 78 N, the panel tears off and drops
        assert not robot.suction_holding() and robot.held_body is None
        assert p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)[0][2] < 0.8
    robot.suction_off()
    assert robot.held_body is None and not robot.suction_active


def test_commanded_motion_is_the_robots_own_not_a_push(physics: Physics, model: RobotModel) -> None:
    """The world scores a contact with a robot that holds still apart from a collision: pushed is not moving."""
    robot = SimRobot(physics, model, "receiving", "receiving")
    hold = robot.joint_positions()
    robot.set_joint_targets(hold)
    robot.set_joint_targets(hold)
    assert robot.commanded_motion is False
    p.applyExternalForce(robot.body_id, -1, [800.0, 0.0, 0.0], [0.0, 0.0, 0.5], p.WORLD_FRAME,
                         physicsClientId=physics.client)
    physics.step()
    robot.set_joint_targets(hold)  # the skill keeps holding the same set-point
    assert robot.commanded_motion is False
    moving = hold.copy()
    moving[0] += 0.001
    robot.set_joint_targets(moving)
    assert robot.commanded_motion is True
    robot.set_joint_targets(moving, np.full(len(moving), 0.0))
    assert robot.commanded_motion is False
    robot.set_joint_targets(moving, np.eye(len(moving))[0] * 0.2)
    assert robot.commanded_motion is True
    # The last set-point of a protective stop, 2e-8 rad from the one before (seen in a run: the flag then stayed up
    # while the robot stood still, and a later jolt counted as the robot moving): holding still.
    robot.set_joint_targets(moving)
    tail = moving.copy()
    tail[4] += 2e-8
    robot.set_joint_targets(tail, np.full(len(tail), 4e-17))
    assert robot.commanded_motion is False
