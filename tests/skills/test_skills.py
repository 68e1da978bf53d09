"""The task skills in PyBullet: grasp, position, release, reposition; stop mid-motion; failures reported honestly."""
from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from scene_helpers import add_box, add_wall, panel_in_tool, present_panel, run

from executive.catalogue import SkillStatus
from robot_models.model import RobotModel
from sim.panel_installation.robot import SimRobot
from sim.physics import Physics
from skills import registry
from skills.kinematics import Kinematics, quat_to_matrix
from skills.skill import Skill, SkillError


def _positioning(physics: Physics, model: RobotModel, slot: int, cycles: int) -> tuple[SimRobot, int, Skill]:
    """The robot holding a panel, ``cycles`` control cycles into ``position`` towards ``slot``."""
    robot, panel = _holding_at_receiving(physics, model)
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": slot})
    for _ in range(cycles):
        assert skill.step() is SkillStatus.RUNNING
        physics.step()
    return robot, panel, skill


def _holding_at_receiving(physics: Physics, model: RobotModel) -> tuple[SimRobot, int]:
    """Robot at receiving, the worker has presented a panel and the robot grasped it; the worker let go."""
    add_wall(physics)
    robot = SimRobot(physics, model, "receiving", "receiving")
    panel, hold = present_panel(physics, robot)
    grasp = registry.make("grasp", model=model)
    grasp.setup(robot)
    grasp.start({})
    assert run(grasp, physics) is SkillStatus.SUCCESS
    p.removeConstraint(hold, physicsClientId=physics.client)
    return robot, panel


def test_grasp_presented_panel(physics: Physics, model: RobotModel) -> None:
    robot, panel = _holding_at_receiving(physics, model)
    assert robot.suction_holding() and robot.held_body == panel


def test_grasp_with_nothing_at_cup_fails_saying_so(physics: Physics, model: RobotModel) -> None:
    robot = SimRobot(physics, model, "receiving", "receiving")
    grasp = registry.make("grasp", model=model)
    grasp.setup(robot)
    grasp.start({})
    assert grasp.step() is SkillStatus.RUNNING
    assert run(grasp, physics) is SkillStatus.FAILURE
    assert "nothing at the cup" in grasp.feedback_message
    assert not robot.suction_active and not robot.suction_holding()


@pytest.mark.parametrize("slot", range(4))
def test_position_carries_panel_to_slot(physics: Physics, model: RobotModel, slot: int) -> None:
    robot, panel = _holding_at_receiving(physics, model)
    before = panel_in_tool(physics, robot, panel)
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": slot})
    assert run(skill, physics) is SkillStatus.SUCCESS, skill.feedback_message
    assert "installation_" + str(slot) in skill.feedback_message
    kin = Kinematics(model.urdf_path, model.joint_names)
    target_pos, target_quat = kin.pose(model.full_configuration("installation", f"installation_{slot}"))
    pos, quat = robot.tool_pose()
    assert np.linalg.norm(pos - target_pos) < 5e-3
    rel = quat_to_matrix(target_quat).T @ quat_to_matrix(quat)
    assert np.degrees(np.arccos(np.clip((np.trace(rel) - 1) / 2, -1, 1))) < 1.0
    assert robot.held_body == panel
    assert np.linalg.norm(panel_in_tool(physics, robot, panel) - before) < 5e-3
    centre = np.asarray(p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)[0])
    assert np.linalg.norm(centre - [2.99, -1.5 + slot, 1.3]) < 5e-3


def test_position_bad_slot(physics: Physics, model: RobotModel) -> None:
    skill = registry.make("position", model=model)
    skill.setup(SimRobot(physics, model))
    with pytest.raises(SkillError, match="bad or missing goal 'slot' 7; known slots: 0, 1, 2, 3"):
        skill.start({"slot": 7})


def test_release_then_reposition(physics: Physics, model: RobotModel) -> None:
    add_wall(physics)
    robot = SimRobot(physics, model, "installation_1", "installation")
    panel, hold = present_panel(physics, robot)  # stands in for a panel held against the wall
    robot.suction_on()
    physics.step(2)
    assert robot.held_body == panel
    release = registry.make("release", model=model)
    release.setup(robot)
    release.start({})
    assert run(release, physics) is SkillStatus.SUCCESS and not robot.suction_holding()
    reposition = registry.make("reposition", model=model)
    reposition.setup(robot)
    reposition.start({})
    assert run(reposition, physics) is SkillStatus.SUCCESS, reposition.feedback_message
    error = robot.joint_positions() - model.full_configuration("receiving", "receiving")
    assert np.max(np.abs(error)) < 2e-3
    assert np.allclose(p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)[0],
                       [2.99, -0.5, 1.3], atol=5e-3)  # the panel stayed (the worker holds it)


@pytest.mark.parametrize("stop_after", [150, 900])  # early (arm and chassis moving) / late (the chassis alone)
def test_stop_mid_motion_comes_to_rest_within_limits(physics: Physics, model: RobotModel, stop_after: int) -> None:
    robot, panel, skill = _positioning(physics, model, 3, stop_after)
    assert np.max(np.abs(robot.joint_velocities())) > 0.05  # really moving
    skill.stop()
    peak = np.zeros(len(model.joint_names))
    steps = 0
    while skill.step() is SkillStatus.RUNNING:
        physics.step()
        peak = np.maximum(peak, np.abs(robot.joint_velocities()))
        steps += 1
        assert steps < 2000
    assert skill.status is SkillStatus.FAILURE and skill.at_rest
    assert "stopped" in skill.feedback_message
    assert np.all(peak <= model.velocity * 1.05)
    assert np.max(np.abs(robot.joint_velocities())) < 0.01
    assert robot.held_body == panel
    resting = robot.joint_positions()
    physics.step(120)  # holds
    assert np.max(np.abs(robot.joint_positions() - resting)) < 2e-3


def test_position_moves_the_arm_while_the_chassis_drives(physics: Physics, model: RobotModel) -> None:
    robot, _panel = _holding_at_receiving(physics, model)
    start = robot.joint_positions()
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": 2})
    both = 0
    for _ in range(600):
        assert skill.step() is SkillStatus.RUNNING
        physics.step()
        speed = np.abs(robot.joint_velocities())
        if np.max(speed[model.arm_indices]) > 0.05 and np.max(speed[model.base_indices]) > 0.05:
            both += 1
    assert both > 60, both  # at least a quarter of a second with both groups moving at once
    moved = np.abs(robot.joint_positions() - start)
    assert np.max(moved[model.arm_indices]) > 0.1 and np.max(moved[model.base_indices]) > 0.1
    assert skill.feedback_message.startswith("arm_to_configuration: ") and "; chassis_to_location: " in \
        skill.feedback_message


def test_position_whose_arm_fails_brakes_the_chassis_and_says_which(physics: Physics, model: RobotModel) -> None:
    robot, _panel = _holding_at_receiving(physics, model)
    robot.set_effort_limit("shoulder_lift", 5.0)  # the arm cannot follow its set-points
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": 1})
    assert run(skill, physics) is SkillStatus.FAILURE
    assert skill.feedback_message.startswith("arm_to_configuration: joint 'shoulder_lift'"), skill.feedback_message
    assert skill.at_rest and np.max(np.abs(robot.joint_velocities()[model.base_indices])) < 0.01


def test_weak_joint_makes_skill_fail_naming_it(physics: Physics, model: RobotModel) -> None:
    robot = SimRobot(physics, model, "receiving", "receiving")
    robot.set_effort_limit("shoulder_lift", 5.0)  # cannot hold the arm up
    skill = registry.make("arm_to_configuration", model=model)
    skill.setup(robot)
    skill.start({"configuration": "installation"})
    assert run(skill, physics) is SkillStatus.FAILURE
    assert "'shoulder_lift'" in skill.feedback_message and "error" in skill.feedback_message


def test_blocked_chassis_makes_skill_fail(physics: Physics, model: RobotModel) -> None:
    robot = SimRobot(physics, model, "receiving", "home")
    add_box(physics, (0.05, 0.5, 0.2), (1.85, -1.0, 0.25))  # a static block in front of the chassis
    skill = registry.make("chassis_to_location", model=model)
    skill.setup(robot)
    skill.start({"location": "installation_1"})
    assert run(skill, physics) is SkillStatus.FAILURE
    assert "'base_x'" in skill.feedback_message
    assert skill.status is not SkillStatus.SUCCESS


def test_life_cycle_errors(physics: Physics, model: RobotModel) -> None:
    skill = registry.make("arm_to_configuration", model=model)
    with pytest.raises(SkillError, match="before setup"):
        skill.start({"configuration": "home"})
    skill.setup(SimRobot(physics, model))
    with pytest.raises(SkillError, match="step\\(\\) before start"):
        skill.step()
    with pytest.raises(SkillError, match="unknown arm configuration 'dance'"):
        skill.start({"configuration": "dance"})


# -- post-conditions: no task skill reports SUCCESS when what it promises does not hold -------------------------------

@pytest.mark.parametrize("lose_after", [100, 700])  # during the arm motion / during the chassis motion
def test_position_that_loses_the_panel_stops_and_fails_saying_so(physics: Physics, model: RobotModel,
                                                                lose_after: int) -> None:
    robot, _panel, skill = _positioning(physics, model, 2, lose_after)
    robot.suction_off()  # the vacuum fails
    physics.step()
    status = run(skill, physics)
    assert status is SkillStatus.FAILURE
    assert skill.feedback_message == "lost the panel: the cup no longer holds it"
    assert skill.at_rest and np.max(np.abs(robot.joint_velocities())) < 0.02


def test_position_reports_success_only_with_the_panel_at_the_cup(physics: Physics, model: RobotModel) -> None:
    robot, panel = _holding_at_receiving(physics, model)
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": 0})
    assert run(skill, physics) is SkillStatus.SUCCESS
    assert robot.suction_holding() and robot.held_body == panel


def test_release_that_cannot_let_go_fails(physics: Physics, model: RobotModel,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    robot, panel = _holding_at_receiving(physics, model)
    monkeypatch.setattr(robot, "suction_off", lambda: None)  # a stuck valve: the vacuum stays on
    release = registry.make("release", model=model)
    release.setup(robot)
    release.start({})
    assert run(release, physics) is SkillStatus.FAILURE
    assert release.feedback_message == "still holding 0.50 s after suction off"
    assert robot.held_body == panel


def test_reposition_that_cannot_reach_fails_naming_the_joint(physics: Physics, model: RobotModel) -> None:
    add_wall(physics)
    robot = SimRobot(physics, model, "installation_1", "installation")
    add_box(physics, (0.1, 0.5, 0.5), (float(robot.joint_positions()[0]) - 0.9, -0.5, 0.5))  # behind the chassis
    reposition = registry.make("reposition", model=model)
    reposition.setup(robot)
    reposition.start({})
    assert run(reposition, physics, max_steps=8000) is SkillStatus.FAILURE
    assert "chassis_to_location" in reposition.feedback_message


@pytest.mark.parametrize("name, parts", [("grasp", {"tool"}), ("release", {"tool"}), ("attach", {"tool"}),
                                         ("detach", {"tool"}), ("position", {"arm", "chassis"}),
                                         ("reposition", {"arm", "chassis"}), ("arm_to_configuration", {"arm"}),
                                         ("arm_to_pose", {"arm"}), ("chassis_to_location", {"chassis"}),
                                         ("chassis_to_pose", {"chassis"})])
def test_every_skill_declares_what_it_moves(name: str, parts: set[str]) -> None:
    assert registry.moves(name) == parts


def test_position_that_regrips_at_once_has_not_lost_the_panel(physics: Physics, model: RobotModel,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    robot, panel, skill = _positioning(physics, model, 1, 300)
    real = type(robot).suction_holding
    glitch = {"left": 5}  # the cup reports nothing for 5 control cycles (< grip_grace), then holds again

    def holding(self: SimRobot) -> bool:
        if glitch["left"] > 0:
            glitch["left"] -= 1
            return False
        return real(self)

    monkeypatch.setattr(type(robot), "suction_holding", holding)
    assert run(skill, physics) is SkillStatus.SUCCESS, skill.feedback_message
    assert robot.held_body == panel
