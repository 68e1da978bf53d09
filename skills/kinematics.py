"""Pinocchio kinematics: forward kinematics of named frames, frame Jacobians and damped-least-squares IK."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pinocchio as pin


class UnreachablePoseError(RuntimeError):
    """IK found no configuration within tolerance; carries the best residual (position mm, angle deg)."""

    def __init__(self, message: str, position_mm: float, angle_deg: float) -> None:
        super().__init__(message)
        self.position_mm = position_mm
        self.angle_deg = angle_deg


@dataclass(frozen=True)
class IKResult:
    """An IK solution: the full joint vector and its residual."""

    q: np.ndarray
    position_error: float  # m
    angle_error: float  # rad
    iterations: int


def quat_to_matrix(quaternion_xyzw: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a unit quaternion given as (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quaternion_xyzw)
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation matrix."""
    return np.asarray(pin.Quaternion(rotation).coeffs())  # Eigen's coeffs() order is x, y, z, w


class Kinematics:
    """Kinematics of a robot built from its URDF; joint vectors follow `joint_names` (mapped by name).

    Args:
        urdf_path: The URDF (must have no continuous joints, so that nq == nv).
        joint_names: The caller's joint order; every name must be a joint of the URDF.
        lower / upper: Position limits used by IK (defaults: the URDF's).
    """

    def __init__(self, urdf_path: str | Path, joint_names: Sequence[str],
                 lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf_path))
        self.data = self.model.createData()
        if self.model.nq != self.model.nv:
            raise ValueError(f"{urdf_path}: nq={self.model.nq} != nv={self.model.nv}; continuous joints are not supported")
        self.joint_names = tuple(joint_names)
        idx = []
        for name in self.joint_names:
            if not self.model.existJointName(name):
                raise KeyError(f"joint {name!r} is not in {urdf_path}")
            idx.append(self.model.joints[self.model.getJointId(name)].idx_q)
        if sorted(idx) != list(range(self.model.nq)):
            raise ValueError(f"joint_names {list(joint_names)} must name each of the {self.model.nq} URDF joints once")
        self._to_pin = np.asarray(idx, dtype=int)  # pin_q[_to_pin[i]] = q[i]
        self.lower = np.asarray(lower, float) if lower is not None else self.model.lowerPositionLimit[self._to_pin]
        self.upper = np.asarray(upper, float) if upper is not None else self.model.upperPositionLimit[self._to_pin]
        self._frames: dict[str, int] = {}

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    def frame_id(self, frame: str) -> int:
        """Pinocchio id of a frame; raises KeyError naming it (getFrameId returns nframes for a missing name)."""
        fid = self._frames.get(frame)
        if fid is None:
            fid = self.model.getFrameId(frame)
            if fid >= self.model.nframes:
                raise KeyError(f"frame {frame!r} not found; frames: {', '.join(f.name for f in self.model.frames)}")
            self._frames[frame] = fid
        return fid

    def _pin_q(self, q: np.ndarray) -> np.ndarray:
        pq = np.empty(self.model.nq)
        pq[self._to_pin] = q
        return pq

    def fk(self, q: np.ndarray, frame: str = "tool0") -> pin.SE3:
        """World placement of `frame` at joint vector `q`."""
        fid = self.frame_id(frame)
        pq = self._pin_q(np.asarray(q, float))
        pin.forwardKinematics(self.model, self.data, pq)
        return pin.updateFramePlacement(self.model, self.data, fid).copy()

    def pose(self, q: np.ndarray, frame: str = "tool0") -> tuple[np.ndarray, np.ndarray]:
        """World pose of `frame` as (position (3,), quaternion xyzw (4,))."""
        m = self.fk(q, frame)
        return m.translation.copy(), matrix_to_quat(m.rotation)

    def jacobian(self, q: np.ndarray, frame: str = "tool0",
                 reference: pin.ReferenceFrame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED) -> np.ndarray:
        """Frame Jacobian (6 x n, linear rows first), columns in `joint_names` order."""
        fid = self.frame_id(frame)
        pq = self._pin_q(np.asarray(q, float))
        j = pin.computeFrameJacobian(self.model, self.data, pq, fid, reference)
        return j[:, self._to_pin]

    def ik(self, position: Sequence[float], rotation: np.ndarray, seed: np.ndarray, *,
           joints: Sequence[int] | None = None, frame: str = "tool0", seeds: int = 12,
           position_tolerance: float = 2e-4, angle_tolerance: float = 2e-3, max_iterations: int = 100,
           max_step: float = 0.2, damping: float = 1e-6, rng_seed: int = 0) -> IKResult:
        """Damped-least-squares IK for a frame pose.

        Args:
            position: Target position (3,) in the world.
            rotation: Target rotation matrix (3, 3) (see `quat_to_matrix`).
            seed: Full joint vector to start from; joints not in `joints` stay at its values.
            joints: Indices of the joints IK may move (e.g. the arm only); all joints if None.
            seeds: Attempts: `seed` first, then random configurations of the moving joints (deterministic).
            max_step: Clamp of the largest joint step per iteration (rad or m).
        Raises:
            UnreachablePoseError: No attempt got within tolerance; the message gives the best residual.
        """
        target = pin.SE3(np.asarray(rotation, float), np.asarray(position, float))
        fid = self.frame_id(frame)
        moving = np.arange(self.n) if joints is None else np.asarray(joints, dtype=int)
        lo, hi = self.lower[moving], self.upper[moving]
        rng = np.random.default_rng(rng_seed)
        base = np.clip(np.asarray(seed, float), self.lower, self.upper)
        best: tuple[float, float, np.ndarray] | None = None
        total = 0
        for attempt in range(max(1, seeds)):
            q = base.copy()
            if attempt > 0:
                q[moving] = rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))
            for _ in range(max_iterations):
                total += 1
                pq = self._pin_q(q)
                pin.forwardKinematics(self.model, self.data, pq)
                current = pin.updateFramePlacement(self.model, self.data, fid)
                err = pin.log6(current.actInv(target)).vector  # in the frame's local axes
                pos_err = float(np.linalg.norm(target.translation - current.translation))
                ang_err = float(np.linalg.norm(err[3:]))
                if best is None or pos_err + ang_err < best[0] + best[1]:
                    best = (pos_err, ang_err, q.copy())
                if pos_err < position_tolerance and ang_err < angle_tolerance:
                    return IKResult(q, pos_err, ang_err, total)
                jac = pin.computeFrameJacobian(self.model, self.data, pq, fid, pin.ReferenceFrame.LOCAL)
                jm = jac[:, self._to_pin[moving]]
                dq = jm.T @ np.linalg.solve(jm @ jm.T + damping * np.eye(6), err)
                biggest = float(np.max(np.abs(dq)))
                if biggest > max_step:
                    dq *= max_step / biggest
                q[moving] = np.clip(q[moving] + dq, lo, hi)
        assert best is not None
        raise UnreachablePoseError(
            f"pose of {frame!r} at {np.round(target.translation, 4).tolist()} unreachable: best residual "
            f"{best[0] * 1e3:.1f} mm, {np.degrees(best[1]):.2f} deg after {total} iterations over {seeds} seeds",
            best[0] * 1e3, float(np.degrees(best[1])))
