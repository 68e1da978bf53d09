"""The vehicle's steering kinematics: Dubins paths and the vehicle section of a robot YAML."""

from __future__ import annotations

import math

import pytest

from robot_models.model import load
from skills.skill import SkillError
from skills.vehicle import Vehicle, dubins


@pytest.mark.parametrize("start, goal", [
    ((0.0, 0.0, 0.0), (5.0, 0.0, 0.0)),            # straight
    ((0.0, 0.0, 0.0), (0.0, 0.5, math.pi)),         # a U-turn tighter than the radius: RLR / LRL
    ((-4.0, 1.8, -2.2), (-1.85, -0.62, 0.0)),       # a start of the window task to its pre-approach pose
    ((1.0, -2.0, 3.0), (-3.0, 2.0, -1.0)),
])
def test_a_dubins_path_ends_at_the_goal_within_the_curvature(start: tuple[float, float, float],
                                                               goal: tuple[float, float, float]) -> None:
    path = dubins(start, goal, 1.3)
    x, y, th, _ = path.at(path.length)
    assert math.hypot(x - goal[0], y - goal[1]) < 1e-9
    assert abs(math.remainder(th - goal[2], 2 * math.pi)) < 1e-9
    assert all(abs(s.curvature) <= 1 / 1.3 + 1e-12 for s in path.segments)
    assert path.length >= math.hypot(goal[0] - start[0], goal[1] - start[1]) - 1e-9


@pytest.mark.parametrize("change, message", [
    ({"max_speed": 0}, "'vehicle.max_speed' must be > 0"),
    ({"wheelbase": "long"}, "'vehicle.wheelbase' must be a number"),
    ({"max_steering": 2.0}, "'vehicle.max_steering' must be < pi/2"),
])
def test_a_bad_vehicle_section_names_the_key(change: dict[str, object], message: str) -> None:
    section = {**load("ugv").extra["vehicle"], **change}
    with pytest.raises(SkillError, match=message):
        Vehicle.of(section, "ugv.yaml")


def test_the_ugv_turns_no_tighter_than_its_steering_allows() -> None:
    v = Vehicle.of(load("ugv").extra["vehicle"], "ugv.yaml")
    assert math.isclose(v.min_radius, 0.70 / math.tan(0.5))
    left, right = v.steering(1 / v.min_radius)
    assert left > right > 0  # Ackermann: the inner wheel turns more
