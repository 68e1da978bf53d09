"""The hardest protective stop with a held panel keeps the panel on the cup (braking bounded by physics): the
chassis and the arm at their velocity limits, a skill's stop() within the stop limits, in PyBullet."""
from __future__ import annotations

from typing import Any

import numpy as np
import pybullet as p
import pytest

from executive.catalogue import SkillStatus
from sim.panel_installation.episode import Episode
from skills.primitives import MotionSkill
from tests.skills.scene_helpers import present_panel


class AllJoints(MotionSkill):
    """Every joint (chassis and arm) to a full joint vector at once, each at its motion limits."""

    name = "all_joints"

    def _group_indices(self) -> np.ndarray:
        return np.arange(len(self.model.joint_names))

    def _target(self, goal: dict[str, Any]) -> tuple[np.ndarray, str]:
        return np.asarray(goal["q"], float), "the test's target"


@pytest.mark.parametrize("stop_scale", [None, 1.2])  # the shipped stop limits; the highest scale allowed
def test_the_hardest_stop_keeps_the_panel_on_the_cup(stop_scale: float | None) -> None:
    with Episode("panel_installation", stop_scale=stop_scale) as ep:
        model, robot, physics = ep.model, ep.robot, ep.physics
        assert model.stop_scale == stop_scale and robot.model is model
        panel, hold = present_panel(physics, robot)
        robot.suction_on()
        physics.step(10)
        p.removeConstraint(hold, physicsClientId=physics.client)
        physics.step(60)
        assert robot.held_body == panel
        q0 = robot.joint_positions()
        # Away from the wall and the table, each joint 2 s at its velocity limit (the trajectory is synchronised),
        # but the shoulder lift and the elbow, which go half as far (at half their limit) to keep the panel clear of
        # the floor and the chassis.
        travel = model.velocity * 2.0 * np.array([-1, 1, 1, 1, -0.5, -0.5, 1, 1, 1])
        fast = np.array([True, True, True, True, False, False, True, True, True])
        skill = AllJoints(model, tracking_tolerance=0.2)
        skill.setup(robot)
        skill.start({"q": q0 + travel})
        for _ in range(int(1.5 * 240)):  # step() once per physics step, as the runtime does
            assert skill.step() is SkillStatus.RUNNING, skill.feedback_message
            physics.step()
        speed = np.abs(robot.joint_velocities())
        assert np.all(speed[fast] >= 0.95 * model.velocity[fast]), speed / model.velocity  # at the limits now
        assert np.all(speed[~fast] >= 0.45 * model.velocity[~fast]), speed / model.velocity
        skill.stop()
        steps = 0
        while skill.step() is SkillStatus.RUNNING:
            physics.step()
            steps += 1
            assert steps < 2000
        assert skill.at_rest and "stopped" in skill.feedback_message
        physics.step(120)
        assert robot.held_body == panel and robot.suction_holding()


@pytest.mark.parametrize("stop_scale", [None, 1.1])
def test_the_skills_get_the_episode_s_robot_model(stop_scale: float | None) -> None:
    # sim.panel_installation.run's skill factory: the skills of an episode brake within the limits the simulated
    # robot has.
    from sim.faults import FaultInjector
    from sim.panel_installation.run import _skill_factory

    with Episode("panel_installation", stop_scale=stop_scale) as ep:
        skill = _skill_factory(FaultInjector(), ep.model)("position", "mobile_manipulator")
        assert skill.model is ep.model and skill.model.stop_scale == stop_scale
        if stop_scale is not None:
            assert skill.model.stop_acceleration == pytest.approx(skill.model.acceleration * stop_scale)


def test_a_job_s_robot_override_is_itsstop_scale() -> None:
    from sim.experiment.jobs import stop_scale

    assert stop_scale({"robot": {"stop_limits_scale": 1.2}}) == 1.2 and stop_scale({}) is None
