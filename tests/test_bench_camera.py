"""bench/bench_camera.py: the view-pyramid test it culls by, and that hiding shapes leaves a render it should not
change unchanged and restores every colour."""

from __future__ import annotations

import math
from collections.abc import Iterator
from types import ModuleType

import numpy as np
import pytest

from sim.physics import Physics
from sim.physics import pybullet as p
from tests.bench_script import load

EYE = np.array([0.0, 0.0, 1.0])
FORWARD = np.array([1.0, 0.0, 0.0])
UP = np.array([0.0, 0.0, 1.0])
TAN = math.tan(math.radians(30.0))      # a 60° field of view both ways


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    return load("bench_camera")


@pytest.mark.parametrize(("lo", "hi", "out"), [
    ((2.0, -0.1, 0.9), (2.2, 0.1, 1.1), False),      # straight ahead
    ((2.0, -5.0, 0.9), (2.2, -4.0, 1.1), True),      # far to the right (right = forward x up = -y)
    ((2.0, 4.0, 0.9), (2.2, 5.0, 1.1), True),        # far to the left
    ((2.0, 0.5, 0.9), (2.2, 2.0, 1.1), False),       # across the left plane (tan 30° x 2 m = 1.15 m)
    ((2.0, -0.1, 3.0), (2.2, 0.1, 3.5), True),       # above the top plane
    ((-2.0, -0.1, 0.9), (-1.0, 0.1, 1.1), True),     # behind the eye
    ((-1.0, -0.1, 0.9), (2.0, 0.1, 1.1), False),     # around the eye
])
def test_a_box_is_outside_only_beyond_a_side_plane(bench: ModuleType, lo: tuple[float, ...], hi: tuple[float, ...],
                                                   out: bool) -> None:
    assert bench.outside(lo, hi, EYE, FORWARD, UP, TAN, TAN) is out


@pytest.fixture()
def world() -> Iterator[tuple[Physics, list[int]]]:
    with Physics() as physics:
        c = physics.client
        bodies = []
        for pos, rgba in (((2.0, 0.0, 1.0), (1.0, 0.0, 0.0, 1.0)), ((2.5, 0.3, 0.8), (0.0, 0.5, 0.25, 1.0)),
                          ((2.0, -6.0, 1.0), (0.2, 0.2, 0.9, 1.0)), ((-3.0, 0.0, 1.0), (0.7, 0.7, 0.1, 1.0))):
            visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.2, 0.2, 0.2], rgbaColor=list(rgba),
                                         physicsClientId=c)
            bodies.append(p.createMultiBody(0, -1, visual, basePosition=list(pos), physicsClientId=c))
        yield physics, bodies


def _render(c: int) -> tuple[np.ndarray, np.ndarray]:
    view = p.computeViewMatrix(EYE.tolist(), (EYE + FORWARD).tolist(), UP.tolist(), physicsClientId=c)
    projection = p.computeProjectionMatrixFOV(60.0, 1.0, 0.1, 10.0, physicsClientId=c)
    _, _, _, depth, seg = p.getCameraImage(32, 32, view, projection, shadow=0, renderer=p.ER_TINY_RENDERER,
                                           physicsClientId=c)
    return np.asarray(seg).reshape(32, 32), np.asarray(depth).reshape(32, 32)


def test_hiding_the_shapes_outside_leaves_the_render_and_restores_the_colours(
        bench: ModuleType, world: tuple[Physics, list[int]]) -> None:
    physics, bodies = world
    c = physics.client
    every = bench.shapes(p, c)
    colours = [s[3] for s in every]
    mask, depth = _render(c)
    assert set(np.unique(mask)) == {physics.floor_id, bodies[0], bodies[1], -1}
    tan = TAN * 34 / 32
    out = [s for s in every if bench.outside(*p.getAABB(s[0], s[1], physicsClientId=c), EYE, FORWARD, UP, tan, tan)]
    assert {s[0] for s in out} == {bodies[2], bodies[3]}
    with bench.hidden(p, c, out):
        culled_mask, culled_depth = _render(c)
        assert [s[3][3] for s in bench.shapes(p, c) if s[0] in (bodies[2], bodies[3])] == [0.0, 0.0]
    assert np.array_equal(mask, culled_mask) and np.array_equal(depth, culled_depth)
    with bench.hidden(p, c, every):
        assert set(np.unique(_render(c)[0])) == {-1}
    assert [s[3] for s in bench.shapes(p, c)] == colours
    assert np.array_equal(_render(c)[0], mask)
