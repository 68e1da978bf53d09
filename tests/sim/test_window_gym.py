"""The window world's Gymnasium environments (the ``rl`` extra): the paper's spaces, and Gymnasium's own checker."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from sim.window_installation.gym_env import ArmEnv, UGVEnv  # noqa: E402


@pytest.fixture(params=[UGVEnv, ArmEnv], ids=["ugv", "arm"])
def env(request: pytest.FixtureRequest) -> Any:
    e = request.param(max_steps=20)
    yield e
    e.close()


@pytest.mark.parametrize("kind, observation, action", [(UGVEnv, 8, 2), (ArmEnv, 21, 7)])
def test_the_spaces_are_the_paper_s(kind: type, observation: int, action: int) -> None:
    e = kind(max_steps=5)
    try:
        assert e.observation_space.shape == (observation,) and e.action_space.shape == (action,)
        obs, info = e.reset(seed=3)
        assert obs.shape == (observation,) and info["seed"] == 3
    finally:
        e.close()


def test_gymnasium_s_checker_passes(env: Any) -> None:
    check_env(env, skip_render_check=True)


def test_the_same_seed_gives_the_same_episode(env: Any) -> None:
    first, _ = env.reset(seed=11)
    action = np.full(env.action_space.shape, 0.5, np.float32) * env.action_space.high
    after = [env.step(action)[0] for _ in range(3)]
    again, _ = env.reset(seed=11)
    assert np.array_equal(first, again)
    # (PyBullet's solver warm start is not part of a saved state: steps agree to float noise, not bit for bit)
    assert all(np.allclose(a, env.step(action)[0], atol=1e-5) for a in after)


def test_the_ugv_is_rewarded_for_closing_on_the_goal() -> None:
    e = UGVEnv(max_steps=50)
    try:
        obs, _ = e.reset(seed=0)
        x, y, yaw, *_, gx, gy = obs
        toward = float(np.arctan2(gy - y, gx - x))
        assert abs((toward - yaw + np.pi) % (2 * np.pi) - np.pi) > 0  # (a random start heading)
        _, reward_back, *_ = e.step(np.array([0.0, -0.5], np.float32) if np.cos(toward - yaw) > 0
                                    else np.array([0.0, 0.5], np.float32))
        _, reward, *_ = e.step(np.array([0.0, 0.5], np.float32) if np.cos(toward - yaw) > 0
                               else np.array([0.0, -0.5], np.float32))
        assert reward_back == 0.0
        assert reward >= 0.0
    finally:
        e.close()


@pytest.mark.parametrize("kind, kwargs, message", [
    (UGVEnv, {"distance_scale": 0.0}, "distance_scale must be > 0, got 0.0"),
    (UGVEnv, {"max_steps": 0}, "max_steps must be >= 1, got 0"),
    (ArmEnv, {"max_increment": -0.1}, "max_increment must be > 0, got -0.1"),
])
def test_a_bad_parameter_is_refused_naming_it(kind: type, kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        kind(**kwargs)
