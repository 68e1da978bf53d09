"""A held panel positioned at its wall slot stays put while the robot holds still (until the worker nails it).

The worker presents a panel a few mm off the cup face (anything within the cup's 5 mm contact distance is taken).
If the suction weld kept that gap, the panel's back face stood that far beyond where the tool frame says it is, so
at the slot (tool on the wall face) the robot pressed it into the wall against the saturated weld and the panel
crept round the cup axis: 0.47° → 1.1° in 10 s in a four-panel episode, beyond the task's 1° tolerance.
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from executive.catalogue import SkillStatus
from robot_models.model import RobotModel
from sim.panel_installation.robot import SimRobot
from sim.physics import Physics
from skills import registry
from skills.skill import Skill

PANEL_HALF = (0.01, 0.45, 0.30)  # 2 cm thick (x), 0.9 m wide (y), 0.6 m tall (z) when standing at the wall
PANEL_MASS = 8.0
WALL_FRONT_X = 3.0


def _box(world: Physics, half: tuple[float, ...], centre: list[float], mass: float) -> int:
    c = world.client
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=c)
    return p.createMultiBody(mass, shape, -1, basePosition=centre, physicsClientId=c)


def _run(skill: Skill, world: Physics, max_steps: int = 6000) -> SkillStatus:
    for _ in range(max_steps):
        if skill.step() is not SkillStatus.RUNNING:
            break
        world.step()
    return skill.step()


def _grasp_presented(world: Physics, model: RobotModel, gap: float) -> tuple[SimRobot, int]:
    """The robot at receiving grasps an 8 kg panel presented `gap` m off its cup face; the worker then lets go."""
    _box(world, (0.1, 3.0, 1.5), [WALL_FRONT_X + 0.1, 0.0, 1.5], 0.0)
    robot = SimRobot(world, model, "receiving", "receiving")
    pos, _ = robot.tool_pose()
    centre = (np.asarray(pos) + [PANEL_HALF[0] + gap, 0, 0]).tolist()
    panel = _box(world, PANEL_HALF, centre, PANEL_MASS)
    p.changeDynamics(panel, -1, lateralFriction=0.8, physicsClientId=world.client)  # as in the scene
    hold = p.createConstraint(panel, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], centre,
                              physicsClientId=world.client)
    grasp = registry.make("grasp", model=model)
    grasp.setup(robot)
    grasp.start({})
    assert _run(grasp, world) is SkillStatus.SUCCESS, grasp.feedback_message
    p.removeConstraint(hold, physicsClientId=world.client)
    return robot, panel


def _in_tool(world: Physics, robot: SimRobot, body: int) -> np.ndarray:
    pos, orn = robot.tool_pose()
    inv = p.invertTransform(pos.tolist(), orn.tolist())
    return np.asarray(p.multiplyTransforms(inv[0], inv[1], *p.getBasePositionAndOrientation(
        body, physicsClientId=world.client))[0])


def _angle(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    d = p.getDifferenceQuaternion(a, b)
    return 2 * math.degrees(math.acos(min(1.0, abs(d[3]))))


@pytest.mark.parametrize("gap", [0.0, 0.0036])
def test_suction_seats_the_panel_flush_on_the_cup(physics: Physics, model: RobotModel, gap: float) -> None:
    robot, panel = _grasp_presented(physics, model, gap)
    physics.step(120)
    assert robot.held_body == panel
    assert abs(_in_tool(physics, robot, panel)[2] - PANEL_HALF[0]) < 2e-4  # its face on the cup face


@pytest.mark.parametrize("slot", [0, 3])
def test_panel_held_at_slot_does_not_creep(physics: Physics, model: RobotModel, slot: int) -> None:
    robot, panel = _grasp_presented(physics, model, gap=0.0036)  # the gap a worker's hand-over left
    position = registry.make("position", model=model)
    position.setup(robot)
    position.start({"slot": slot})
    assert _run(position, physics) is SkillStatus.SUCCESS, position.feedback_message
    pos0, orn0 = p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)
    assert abs(pos0[0] - (WALL_FRONT_X - PANEL_HALF[0])) < 1e-3  # flush at the wall face
    worst_angle = worst_shift = 0.0
    for _ in range(40):  # hold still for 10 s
        physics.step(60)
        pos, orn = p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)
        worst_angle = max(worst_angle, _angle(orn0, orn))
        worst_shift = max(worst_shift, float(np.linalg.norm(np.subtract(pos, pos0))))
    assert robot.held_body == panel
    assert worst_angle < 0.3 and worst_shift < 2e-3, (worst_angle, worst_shift)
    wall_push = sum(c[9] for c in p.getContactPoints(panel, physicsClientId=physics.client))
    assert wall_push < 0.5 * robot.holding_force  # not pressed into the wall against the saturated weld
