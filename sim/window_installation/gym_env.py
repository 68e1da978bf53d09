"""Gymnasium environments of the window-installation world, with the DRL paper's observation and action spaces, so
RL agents train in the same world (the same scene, randomness and stage criteria) the executives are measured in,
and can be compared with them on identical episodes (the same seeds give the same draws).

* :class:`UGVEnv` — the UGV's task: drive the window from a random start into the goal area. Observation (8-D, the
  X-Y plane): the chassis's x, y and yaw, its velocity (vx, vy, yaw rate) and the goal's x, y. Action (2-D): the
  front wheels' steering angle (rad) and the driving speed (m/s), within the UGV's limits. Reward (the paper's
  eq. 1): 2 on arriving, else the decrease of the window's distance to the goal over ``distance_scale``, when it
  decreased, else 0.
* :class:`ArmEnv` — the arm's task: the UGV is parked at the goal with the window on its deck at the randomised
  offset; pick it and install it in the opening. Observation (21-D): the seven joint angles, the window's position
  and quaternion (x, y, z, w) and the target's. Action (7-D): joint increments (rad per step), each within
  ``max_increment``. The cup's vacuum is on throughout (it holds what it touches face on). Reward (eq. 2): 1 on the
  pick, 2 on the install, -1 on a collision, else -1/3000.

An episode ends (``terminated``) at the stage the task is for, a collision or a dropped window; it is ``truncated``
after ``max_steps`` steps or at the task's timeout. One step is one tick of the task's tick rate. Needs the ``rl``
extra (``pip install -e '.[rl]'``: gymnasium)::

    from sim.window_installation.gym_env import UGVEnv
    env = UGVEnv()
    obs, info = env.reset(seed=3)          # seed 3: the UGV start of `wrc run --task window_installation --seed 3`
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim.physics import pybullet as p
from sim.window_installation.world import DECK, WindowWorld

ARM_STEP_PENALTY = 1.0 / 3000.0
"""The arm's reward per step that reaches nothing (the paper: a trial is at most 3000 steps)."""


def _check_positive(name: str, value: float) -> None:
    """Refuse an environment parameter that must be a positive number, naming it and the value."""
    if not value > 0:
        raise ValueError(f"{name} must be > 0, got {value}")


class _WindowEnv(gym.Env[np.ndarray, np.ndarray]):
    """What both environments share: one world, stepped a tick at a time, episodes drawn from seeds."""

    metadata = {"render_modes": []}

    def __init__(self, task: str = "window_installation", *, max_steps: int) -> None:
        super().__init__()
        if max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps}")
        self.world = WindowWorld(task)
        self.max_steps = max_steps
        self._period = max(1, int(round(self.world.task.physics_hz / self.world.task.tick_hz)))
        self._steps = 0
        self.seed_drawn: int | None = None

    def _warm_up(self) -> None:
        """A step of a throwaway episode, so the first episode starts from a solver that has run, as every later one
        does (PyBullet's warm start is not part of a saved state: the same seed gives the same reset observation and
        steps that agree to float noise, ~1e-6)."""
        self.reset(seed=0)
        self.step(np.zeros(self.action_space.shape, np.float32))
        self._np_random = None  # the environment's own randomness stays unseeded until a caller seeds it

    def _draw(self, seed: int | None) -> int:
        super().reset(seed=seed)
        episode = int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        self.world.reset(episode)
        self.seed_drawn = episode
        self._steps = 0
        return episode

    def _advance(self, hook: Any) -> None:
        """One tick of physics, ``hook(world)`` before each physics step."""
        self.world.pre_step_hooks[:] = [hook]
        self.world.step(self._period)

    def _info(self) -> dict[str, Any]:
        return {"seed": self.seed_drawn, "t": round(self.world.time, 4),
                "stages": {k: v is not None for k, v in self.world.stages.items()},
                "failure": self.world.outcome().reason if self.world.finished else None}

    def close(self) -> None:
        self.world.close()


class UGVEnv(_WindowEnv):
    """The UGV's environment (see the module doc)."""

    def __init__(self, task: str = "window_installation", *, max_steps: int = 600,
                 distance_scale: float = 2.0) -> None:
        _check_positive("distance_scale", distance_scale)  # before the world is built
        super().__init__(task, max_steps=max_steps)
        vehicle = dict(self.world.models["ugv"].extra.get("vehicle") or {})
        self.wheelbase = float(vehicle["wheelbase"])
        self.reference = float(vehicle["reference"])
        self.track = float(vehicle["track"])
        self.max_steering = float(vehicle["max_steering"])
        self.max_speed = float(vehicle["max_speed"])
        self.distance_scale = distance_scale
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(8,), dtype=np.float32)
        self.action_space = spaces.Box(np.array([-self.max_steering, -self.max_speed], np.float32),
                                       np.array([self.max_steering, self.max_speed], np.float32), dtype=np.float32)
        model = self.world.models["ugv"]
        self._base = list(model.base_indices)
        self._steer = [i for i, j in enumerate(model.joint_names) if j not in model.base_joints]
        self._distance = 0.0
        self._warm_up()

    def _observe(self) -> np.ndarray:
        ugv = self.world.ugv
        x, y, yaw = ugv.pose()
        vx, vy, wz = ugv.joint_velocities()[self._base]
        gx, gy = self.world.task.goal_centre
        return np.array([x, y, yaw, vx, vy, wz, gx, gy], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        self._draw(seed)
        self._distance = self.world.variables()["window_goal_distance"]
        return self._observe(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        steering, speed = np.clip(np.asarray(action, float), self.action_space.low, self.action_space.high)
        ugv = self.world.ugv
        n = len(ugv.joint_names)
        dt = self.world.physics.timestep
        curvature = math.tan(float(steering)) / self.wheelbase
        left, right = (0.0, 0.0) if abs(curvature) < 1e-12 else (
            math.atan(self.wheelbase / (1 / curvature - self.track / 2)),
            math.atan(self.wheelbase / (1 / curvature + self.track / 2)))
        state = {"pose": ugv.pose().astype(float)}

        def drive(world: WindowWorld) -> None:  # the bicycle model about the rear axle, one physics step
            x, y, th = state["pose"]
            yaw_rate = float(speed) * curvature
            vx = float(speed) * math.cos(th) + self.reference * math.sin(th) * yaw_rate
            vy = float(speed) * math.sin(th) - self.reference * math.cos(th) * yaw_rate
            state["pose"] = np.array([x + vx * dt, y + vy * dt, th + yaw_rate * dt])
            q, qd = np.zeros(n), np.zeros(n)
            q[self._base], qd[self._base] = state["pose"], (vx, vy, yaw_rate)
            q[self._steer] = (left, right)
            world.ugv.set_joint_targets(q, qd)

        self._advance(drive)
        self._steps += 1
        distance = self.world.variables()["window_goal_distance"]
        arrived = self.world.stages["arrive"] is not None
        reward = 2.0 if arrived else max(0.0, (self._distance - distance) / self.distance_scale)
        self._distance = distance
        failed = self.world.finished and self.world.outcome().reason in ("collision", "window_dropped")
        terminated = arrived or failed
        truncated = not terminated and (self._steps >= self.max_steps or self.world.finished)
        return self._observe(), reward, terminated, truncated, self._info()


class ArmEnv(_WindowEnv):
    """The arm's environment (see the module doc)."""

    def __init__(self, task: str = "window_installation", *, max_steps: int = 3000,
                 max_increment: float = 0.05) -> None:
        _check_positive("max_increment", max_increment)  # before the world is built
        super().__init__(task, max_steps=max_steps)
        self.max_increment = max_increment
        model = self.world.models["arm"]
        self._arm = list(model.arm_indices)
        lo, hi = model.position_lower[self._arm], model.position_upper[self._arm]
        low = np.concatenate([lo, [-10, -10, -10, -1, -1, -1, -1], [-10, -10, -10, -1, -1, -1, -1]])
        high = np.concatenate([hi, [10, 10, 10, 1, 1, 1, 1], [10, 10, 10, 1, 1, 1, 1]])
        self.observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self.action_space = spaces.Box(-max_increment, max_increment, shape=(len(self._arm),), dtype=np.float32)
        self._lo, self._hi = lo, hi
        self._targets = np.zeros(len(model.joint_names))
        self._rewarded: set[str] = set()
        self._warm_up()

    def _observe(self) -> np.ndarray:
        q = self.world.arm.joint_positions()[self._arm]
        pos, orn = self.world.window_pose()
        tpos, torn = self.world.target_pose()
        obs = np.concatenate([np.clip(q, self._lo, self._hi), pos, orn, tpos, torn])
        return np.clip(obs, self.observation_space.low, self.observation_space.high).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        self._draw(seed)
        self._park()
        self.world.arm.suction_on()
        self._targets = self.world.arm.joint_positions()
        self._rewarded = set()
        return self._observe(), self._info()

    def _park(self) -> None:
        """The UGV at the goal, the window on its deck at the episode's offset, both at rest (the arm's task begins
        where the UGV's ends)."""
        w = self.world
        x, y, yaw = w.models["ugv"].location(w.task.ugv_place)
        q = np.zeros(len(w.ugv.joint_names))
        q[w.models["ugv"].base_indices] = (x, y, yaw)
        w.ugv.reset(q)
        dx, dy, dyaw = w.offset
        wx = x + dx * math.cos(yaw) - dy * math.sin(yaw)
        wy = y + dx * math.sin(yaw) + dy * math.cos(yaw)
        half = np.asarray(w.task.window_size) / 2
        p.resetBasePositionAndOrientation(w.window_id, [wx, wy, DECK + half[2] + 0.0005],
                                          p.getQuaternionFromEuler([0, 0, yaw + dyaw]), physicsClientId=w.physics.client)
        p.resetBaseVelocity(w.window_id, [0, 0, 0], [0, 0, 0], physicsClientId=w.physics.client)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        increment = np.clip(np.asarray(action, float), -self.max_increment, self.max_increment)
        self._targets = self._targets.copy()
        self._targets[self._arm] = np.clip(self._targets[self._arm] + increment, self._lo, self._hi)
        targets = self._targets

        def hold(world: WindowWorld) -> None:
            world.arm.set_joint_targets(targets)

        self._advance(hold)
        self._steps += 1
        reward = -ARM_STEP_PENALTY
        for stage, value in (("pick", 1.0), ("install", 2.0)):
            if self.world.stages[stage] is not None and stage not in self._rewarded:
                self._rewarded.add(stage)
                reward = value
        failure = self.world.outcome().reason if self.world.finished else None
        if failure == "collision":
            reward = -1.0
        installed = self.world.stages["install"] is not None
        terminated = installed or failure in ("collision", "window_dropped")
        truncated = not terminated and (self._steps >= self.max_steps or self.world.finished)
        return self._observe(), reward, terminated, truncated, self._info()
