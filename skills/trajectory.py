"""Jerk-limited, time-optimal, synchronised joint trajectories (Ruckig), advanced one control cycle per call, and
the time-optimal protective stop from a measured state (`StopPlanner`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ruckig import (ControlInterface, InputParameter, OutputParameter, Result, Ruckig, RuckigError, Synchronization,
                    Trajectory)


class TrajectoryError(RuntimeError):
    """Ruckig rejected the input (e.g. a target outside the position limits); the message names the Ruckig result."""


@dataclass(frozen=True)
class TrajectoryPoint:
    """The state commanded for one control cycle."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    finished: bool


class JointTrajectory:
    """Online Ruckig trajectory for a group of joints (e.g. the 6 arm joints or the 3 base joints).

    `start()` plans from the current state to a target at rest; each `step()` advances one control period
    (Ruckig's `update`, no waypoints); `brake()` switches to the velocity interface with target velocity 0
    so the joints decelerate within their STOP acceleration/jerk limits (a protective stop) and `step()` then
    holds them still.

    Args:
        max_velocity / max_acceleration / max_jerk: Motion limits per joint, shape (n,).
        control_period: Cycle time (s).
        lower / upper: Optional position limits; targets outside them raise TrajectoryError.
        stop_acceleration / stop_jerk: Limits of `brake()`, shape (n,) (default: the motion limits).
    """

    def __init__(self, max_velocity: np.ndarray, max_acceleration: np.ndarray, max_jerk: np.ndarray,
                 control_period: float, lower: np.ndarray | None = None, upper: np.ndarray | None = None, *,
                 stop_acceleration: np.ndarray | None = None, stop_jerk: np.ndarray | None = None) -> None:
        self.n = len(max_velocity)
        if control_period <= 0:
            raise ValueError(f"control_period must be > 0, got {control_period}")
        self.control_period = control_period
        self.lower = None if lower is None else np.asarray(lower, float)
        self.upper = None if upper is None else np.asarray(upper, float)
        self._otg = Ruckig(self.n, control_period)
        self._inp = InputParameter(self.n)
        self._out = OutputParameter(self.n)
        self._inp.max_velocity = list(map(float, max_velocity))
        self._max_velocity = np.asarray(max_velocity, float)
        self._speed_scale = 1.0
        self._motion_limits = (list(map(float, max_acceleration)), list(map(float, max_jerk)))
        self._stop_limits = (list(map(float, max_acceleration if stop_acceleration is None else stop_acceleration)),
                             list(map(float, max_jerk if stop_jerk is None else stop_jerk)))
        self._inp.max_acceleration, self._inp.max_jerk = self._motion_limits
        self._inp.synchronization = Synchronization.Phase  # straight lines in joint space where possible
        self._finished = True
        self._braking = False
        self._last: TrajectoryPoint | None = None
        self.duration = 0.0

    @property
    def finished(self) -> bool:
        """True once the target (or rest, after `brake()`) has been reached."""
        return self._finished

    @property
    def braking(self) -> bool:
        """True after `brake()`."""
        return self._braking

    def start(self, position: np.ndarray, target: np.ndarray, velocity: np.ndarray | None = None,
              acceleration: np.ndarray | None = None) -> None:
        """Plan from the current state to `target` at rest (position interface)."""
        target = np.asarray(target, float)
        if target.shape != (self.n,):
            raise ValueError(f"target must have shape ({self.n},), got {target.shape}")
        if self.lower is not None and self.upper is not None:
            bad = (target < self.lower) | (target > self.upper)
            if bad.any():
                i = int(np.argmax(bad))
                raise TrajectoryError(f"target {target[i]:.4f} of joint {i} outside [{self.lower[i]}, {self.upper[i]}]")
        zeros = [0.0] * self.n
        self._inp.control_interface = ControlInterface.Position
        self._inp.synchronization = Synchronization.Phase
        self._inp.current_position = list(map(float, position))
        self._inp.current_velocity = zeros if velocity is None else list(map(float, velocity))
        self._inp.current_acceleration = zeros if acceleration is None else list(map(float, acceleration))
        self._inp.target_position = list(map(float, target))
        self._apply_motion_limits()
        self._inp.target_velocity = zeros
        self._inp.target_acceleration = zeros
        self._otg.reset()
        self._finished = False
        self._braking = False
        self._last = None
        self.duration = 0.0

    def limit_speed(self, scale: float) -> None:
        """From the next step on, move at most ``scale`` (0, 1] times the velocity limits, and speed up at most
        ``scale`` times the acceleration limits (a speed override: slower, and gentler to start); slowing down keeps
        the full acceleration limits, so a joint slowed near its target still stops there, and a joint faster than
        the new limit slows within the motion limits first (Ruckig's brake pre-profile). A protective stop under way
        is not affected."""
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"speed scale must be in (0, 1], got {scale}")
        if scale == self._speed_scale:
            return
        self._speed_scale = scale
        if not self._braking:
            self._apply_motion_limits()

    def _apply_motion_limits(self) -> None:
        """The motion limits under the speed override: per joint, the acceleration towards its target scaled, the
        one away from it (braking) whole."""
        scale = self._speed_scale
        acceleration = np.asarray(self._motion_limits[0], float)
        self._inp.max_velocity = (self._max_velocity * scale).tolist()
        self._inp.max_jerk = self._motion_limits[1]
        if scale == 1.0:
            self._inp.max_acceleration = acceleration.tolist()
            self._inp.min_acceleration = None
            return
        towards = np.sign(np.asarray(self._inp.target_position, float) - np.asarray(self._inp.current_position, float))
        self._inp.max_acceleration = np.where(towards > 0, acceleration * scale, acceleration).tolist()
        self._inp.min_acceleration = (-np.where(towards < 0, acceleration * scale, acceleration)).tolist()

    def brake(self) -> None:
        """Protective stop: decelerate to rest from the current commanded state within the stop limits, then hold."""
        self._inp.max_acceleration, self._inp.max_jerk = self._stop_limits
        self._inp.min_acceleration = None
        self._inp.control_interface = ControlInterface.Velocity
        self._inp.target_velocity = [0.0] * self.n
        self._inp.target_acceleration = [0.0] * self.n
        self._inp.synchronization = Synchronization.No  # each joint stops as soon as it can
        self._otg.reset()
        self._braking = True
        self._finished = False

    def step(self) -> TrajectoryPoint:
        """Advance one control period; once finished, keeps returning the final state at rest."""
        if self._finished:
            pos = np.asarray(self._inp.current_position, float)
            return TrajectoryPoint(pos, np.zeros(self.n), np.zeros(self.n), True)
        try:
            result = self._otg.update(self._inp, self._out)
        except RuckigError:
            if self._inp.min_acceleration is None:
                raise
            # Ruckig could not synchronise the joints under the override's one-sided acceleration limits: go on with
            # the whole limits both ways (the start is no longer gentle; the speed limit stays).
            self._inp.max_acceleration = self._motion_limits[0]
            self._inp.min_acceleration = None
            result = self._otg.update(self._inp, self._out)
        if result not in (Result.Working, Result.Finished):
            raise TrajectoryError(f"Ruckig update failed with {result} for input {self._inp}")
        if self._out.new_calculation:
            self.duration = float(self._out.trajectory.duration)
        point = TrajectoryPoint(np.asarray(self._out.new_position, float), np.asarray(self._out.new_velocity, float),
                                np.asarray(self._out.new_acceleration, float), result == Result.Finished)
        self._out.pass_to_input(self._inp)
        if result == Result.Finished:
            self._finished = True
        return point


@dataclass(frozen=True)
class StopEstimate:
    """A protective stop begun now, as planned by `StopPlanner.plan`."""

    duration: float
    """Seconds until every joint is at rest (the slowest joint's stop)."""
    travel: np.ndarray
    """Per joint, the largest |q(t) - q(0)| while stopping (m or rad), shape (n,)."""
    path: np.ndarray
    """Joint offsets q(t) - q(0) at ``samples + 1`` evenly spaced instants from the start to rest, shape (k, n)
    (one zero row at rest). Each joint's velocity keeps its sign, so it moves monotonically between two rows."""


class StopPlanner:
    """The time-optimal stop of `JointTrajectory.brake()` planned from a measured state without running it: Ruckig's
    velocity interface to zero velocity and acceleration, each joint as fast as it can (no synchronisation), within
    the stop limits. One plan (Ruckig's ``calculate``, about a microsecond, and the sampled path) takes some 25 µs.

    The measured acceleration is used only where it speeds a joint up (the worst case: the stop must first take it
    out); a deceleration already under way is taken as none, so the figure is an upper bound for the travel ahead and
    a noisy acceleration estimate cannot shorten it.

    Args:
        stop_acceleration / stop_jerk: Limits of the stop per joint, shape (n,) (`RobotModel.stop_acceleration`, ...).
        samples: Intervals of `StopEstimate.path`.
    """

    def __init__(self, stop_acceleration: np.ndarray, stop_jerk: np.ndarray, samples: int = 8) -> None:
        if samples < 1:
            raise ValueError(f"samples must be >= 1, got {samples}")
        self.samples = samples
        self._acc = np.asarray(stop_acceleration, float)
        jerk = np.asarray(stop_jerk, float)
        if self._acc.ndim != 1 or jerk.shape != self._acc.shape or not len(jerk):
            raise ValueError(f"stop_acceleration and stop_jerk must have the same shape (n,), got "
                             f"{self._acc.shape} and {jerk.shape}")
        if not (np.all(self._acc > 0) and np.all(jerk > 0)):
            raise ValueError("stop_acceleration and stop_jerk must be > 0")
        self.n = len(self._acc)
        self._otg = Ruckig(self.n)
        self._inp = InputParameter(self.n)
        self._trajectory = Trajectory(self.n)
        self._inp.control_interface = ControlInterface.Velocity
        self._inp.synchronization = Synchronization.No
        self._inp.current_position = [0.0] * self.n
        self._inp.target_velocity = [0.0] * self.n
        self._inp.target_acceleration = [0.0] * self.n
        self._inp.max_acceleration = self._acc.tolist()
        self._inp.max_jerk = jerk.tolist()

    def plan(self, velocity: np.ndarray, acceleration: np.ndarray | None = None) -> StopEstimate:
        """The stop from joint velocities (and accelerations), shape (n,)."""
        v = np.asarray(velocity, float)
        if v.shape != (self.n,) or not np.isfinite(v).all():
            raise ValueError(f"velocity must be {self.n} finite numbers, got {velocity!r}")
        a = np.zeros(self.n) if acceleration is None else np.asarray(acceleration, float)
        if a.shape != (self.n,) or not np.isfinite(a).all():
            raise ValueError(f"acceleration must be {self.n} finite numbers, got {acceleration!r}")
        if not v.any():  # at rest: an acceleration alone (starting to move) has no travel to stop yet
            return StopEstimate(0.0, np.zeros(self.n), np.zeros((1, self.n)))
        sign = np.sign(v)
        # the part of a that speeds each joint up, within the stop limits (+ 0.0: a -0.0 becomes 0.0, as clipping)
        speeding_up = sign * np.minimum(np.maximum(sign * a, 0.0) + 0.0, self._acc)
        inp = self._inp
        inp.current_velocity = v.tolist()
        inp.current_acceleration = speeding_up.tolist()
        inp.max_velocity = (np.abs(v) + 1.0).tolist()  # not a limit of the velocity interface; must hold |v|
        result = self._otg.calculate(inp, self._trajectory)
        if result not in (Result.Working, Result.Finished):
            raise TrajectoryError(f"Ruckig could not plan a stop ({result}) from velocity {v.tolist()}")
        trajectory = self._trajectory
        duration = float(trajectory.duration)
        travel = np.asarray([max(e.max, -e.min) for e in trajectory.position_extrema], float)
        path = np.asarray([trajectory.at_time(duration * k / self.samples)[0] for k in range(self.samples + 1)], float)
        return StopEstimate(duration, travel, path)
