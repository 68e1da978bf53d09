"""Helpers for the skill tests: a tiny test scene (not the real scene) and a run loop."""
from __future__ import annotations

from typing import Sequence

import numpy as np
import pybullet as p

from executive.catalogue import SkillStatus
from sim.panel_installation.robot import SimRobot
from sim.physics import Physics
from skills.skill import Skill

PANEL_HALF = (0.01, 0.45, 0.30)  # 0.02 thick (x), 0.9 wide (y), 0.6 tall (z) when standing against the wall


def add_box(physics: Physics, half: Sequence[float], position: Sequence[float], mass: float = 0.0,
            orientation: Sequence[float] = (0, 0, 0, 1)) -> int:
    """A box body (static when mass is 0)."""
    c = physics.client
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=c)
    return p.createMultiBody(mass, shape, -1, basePosition=list(position), baseOrientation=list(orientation),
                             physicsClientId=c)


def present_panel(physics: Physics, robot: SimRobot) -> tuple[int, int]:
    """An 8 kg panel standing against the cup face, held in place by a 'worker' constraint; returns (panel, hold)."""
    pos, _ = robot.tool_pose()
    centre = (np.asarray(pos) + [PANEL_HALF[0] + 1e-4, 0, 0]).tolist()
    panel = add_box(physics, PANEL_HALF, centre, mass=8.0)
    hold = p.createConstraint(panel, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], centre,
                              physicsClientId=physics.client)
    return panel, hold


def add_wall(physics: Physics) -> int:
    """The wall: front face x = 3.0."""
    return add_box(physics, (0.1, 3.0, 1.5), (3.1, 0.0, 1.5))


def run(skill: Skill, physics: Physics, max_steps: int = 4000) -> SkillStatus:
    """Step skill and physics until the skill stops RUNNING (or max_steps)."""
    for _ in range(max_steps):
        status = skill.step()
        if status is not SkillStatus.RUNNING:
            return status
        physics.step()
    return skill.step()


def panel_in_tool(physics: Physics, robot: SimRobot, panel: int) -> np.ndarray:
    """Panel position expressed in the tool frame."""
    pos, orn = robot.tool_pose()
    inv = p.invertTransform(pos.tolist(), orn.tolist())
    ppos, porn = p.getBasePositionAndOrientation(panel, physicsClientId=physics.client)
    return np.asarray(p.multiplyTransforms(inv[0], inv[1], ppos, porn)[0])
