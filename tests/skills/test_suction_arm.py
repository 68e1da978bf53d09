"""The suction arm's straight-line helpers: rotation fractions (the cup's orientation along a straight path)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.suction_arm import _fraction


def _rotation(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    km = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * km + (1.0 - math.cos(angle)) * (km @ km)


@pytest.mark.parametrize("axis, angle", [((0, 0, 1), 0.0), ((0, 0, 1), 1e-8), ((1, 0, 0), 0.3),
                                         ((1, 2, 3), 2.0), ((0, 1, 0), math.pi), ((1, 1, 0), math.pi)])
def test_a_rotation_fraction_goes_the_way_along_the_rotation(axis: tuple[float, float, float], angle: float) -> None:
    r = _rotation(axis, angle)
    assert np.allclose(_fraction(r, 0.0), np.eye(3), atol=1e-9)
    assert np.allclose(_fraction(r, 1.0), r, atol=1e-6)
    half = _fraction(r, 0.5)
    assert np.all(np.isfinite(half))
    assert np.allclose(half @ half, r, atol=1e-6)
