"""Fixtures shared by the robot, skill and sim tests: the robot model and fresh PyBullet worlds."""
from __future__ import annotations

from typing import Iterator

import pytest

from robot_models.model import RobotModel, load
from sim.physics import Physics


@pytest.fixture(scope="session")
def model() -> RobotModel:
    return load("mobile_manipulator")


@pytest.fixture
def physics() -> Iterator[Physics]:
    world = Physics()
    yield world
    world.close()
