"""Physics: clock, hooks, floor at z=0, save/restore, independent clients."""
from __future__ import annotations

import pybullet as p
import pytest

from sim.physics import Physics, connect


def _box(world: Physics, z: float) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1], physicsClientId=world.client)
    return p.createMultiBody(1.0, shape, -1, basePosition=[0, 0, z], physicsClientId=world.client)


def test_clock_and_hooks() -> None:
    with Physics() as world:
        calls: list[float] = []
        hook = lambda w: calls.append(w.time)  # noqa: E731
        world.add_post_step_hook(hook)
        world.step(240)
        assert world.steps == 240
        assert world.time == pytest.approx(1.0)
        assert len(calls) == 240 and calls[0] == pytest.approx(1 / 240)
        world.remove_post_step_hook(hook)
        world.step()
        assert len(calls) == 240


def test_floor_top_is_z0_and_save_restore() -> None:
    with Physics() as world:
        box = _box(world, 0.5)
        state = world.save()
        world.step(480)
        z = p.getBasePositionAndOrientation(box, physicsClientId=world.client)[0][2]
        assert z == pytest.approx(0.1, abs=2e-3)  # resting on the floor
        world.restore(state)
        assert world.steps == 0
        assert p.getBasePositionAndOrientation(box, physicsClientId=world.client)[0][2] == pytest.approx(0.5)
        with pytest.raises(KeyError, match="unknown saved state 999"):
            world.restore(999)


def test_two_worlds_are_independent() -> None:
    with Physics() as a, Physics(floor=False) as b:
        assert a.client != b.client
        box = _box(b, 1.0)
        b.step(240)
        assert p.getBasePositionAndOrientation(box, physicsClientId=b.client)[0][2] < 0  # no floor: falls
        assert p.getNumBodies(physicsClientId=a.client) == 1  # only the floor


def test_connect_direct() -> None:
    client = connect()
    assert p.isConnected(client)
    p.disconnect(client)
