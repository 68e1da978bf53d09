"""Jerk-limited, time-optimal, synchronised joint trajectories (Ruckig), advanced one control cycle per call."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Result, Ruckig, Synchronization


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
    so the joints decelerate within their acceleration/jerk limits and `step()` then holds them still.

    Args:
        max_velocity / max_acceleration / max_jerk: Limits per joint, shape (n,).
        control_period: Cycle time (s).
        lower / upper: Optional position limits; targets outside them raise TrajectoryError.
    """

    def __init__(self, max_velocity: np.ndarray, max_acceleration: np.ndarray, max_jerk: np.ndarray,
                 control_period: float, lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> None:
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
        self._inp.max_acceleration = list(map(float, max_acceleration))
        self._inp.max_jerk = list(map(float, max_jerk))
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
        self._inp.target_velocity = zeros
        self._inp.target_acceleration = zeros
        self._otg.reset()
        self._finished = False
        self._braking = False
        self._last = None
        self.duration = 0.0

    def brake(self) -> None:
        """Decelerate to rest from the current commanded state within the limits, then hold."""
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
