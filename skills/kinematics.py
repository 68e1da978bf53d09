"""Pinocchio kinematics: forward kinematics of named frames, frame Jacobians and damped-least-squares IK."""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pinocchio as pin

from executive.recent import Recent


POSES_KEPT = 8
"""How many configurations' geometry poses `Kinematics._geometry_poses` keeps."""

REFINE_ABOVE = 0.01
"""m: `Kinematics.stopping_distance` refines the lever-arm bound with forward kinematics only above this."""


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


@dataclass(frozen=True)
class Load:
    """Something the robot holds, as far as its motion is concerned: a sphere fixed to one of its frames (the tool
    frame, for a panel on the suction cup) that moves with it and counts as part of it.

    Attributes:
        frame: The robot frame the load is fixed to.
        centre: The sphere's centre in that frame (m), shape (3,).
        radius: The sphere's radius (m): it contains the whole load (for a box, half its diagonal).
    """

    frame: str
    centre: tuple[float, float, float]
    radius: float

    @functools.cached_property
    def reach(self) -> float:
        """How far any point of the load can be from its frame's origin (m)."""
        return float(np.linalg.norm(self.centre)) + self.radius


class Kinematics:
    """Kinematics of a robot built from its URDF; joint vectors follow `joint_names` (mapped by name).

    Args:
        urdf_path: The URDF (must have no continuous joints, so that nq == nv).
        joint_names: The caller's joint order; every name must be a joint of the URDF.
        lower / upper: Position limits used by IK (defaults: the URDF's).
    """

    def __init__(self, urdf_path: str | Path, joint_names: Sequence[str],
                 lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> None:
        self.urdf_path = Path(urdf_path)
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
        self._in_pin_order = bool(np.array_equal(self._to_pin, np.arange(len(idx))))
        self.lower = np.asarray(lower, float) if lower is not None else self.model.lowerPositionLimit[self._to_pin]
        self.upper = np.asarray(upper, float) if upper is not None else self.model.upperPositionLimit[self._to_pin]
        self._frames: dict[str, int] = {}
        self._reach: tuple[np.ndarray, np.ndarray, bool] | None = None
        self._poses: Recent[tuple[bytes, Load | None], tuple[np.ndarray, np.ndarray]] = Recent(POSES_KEPT)
        self._arms: dict[float, np.ndarray] = {}
        self._radii: dict[float, np.ndarray] = {}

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
        """``q`` in Pinocchio's joint order: ``q`` itself where the orders agree (read it, do not write it)."""
        if self._in_pin_order:
            return q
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
        columns = self._to_pin[moving]
        damped = damping * np.eye(6)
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
                jm = jac[:, columns]
                dq = jm.T @ np.linalg.solve(jm @ jm.T + damped, err)
                biggest = float(np.max(np.abs(dq)))
                if biggest > max_step:
                    dq *= max_step / biggest
                q[moving] = np.clip(q[moving] + dq, lo, hi)
        assert best is not None
        raise UnreachablePoseError(
            f"pose of {frame!r} at {np.round(target.translation, 4).tolist()} unreachable: best residual "
            f"{best[0] * 1e3:.1f} mm, {np.degrees(best[1]):.2f} deg after {total} iterations over {seeds} seeds",
            best[0] * 1e3, float(np.degrees(best[1])))

    # -- stopping distance -------------------------------------------------------------------------------------------
    def lever_arms(self) -> np.ndarray:
        """Per joint (in `joint_names` order), how far any point of the robot moved by that joint can be from its
        axis, whatever the configuration: for a revolute joint, a bound from the joint offsets down the chain and the
        collision geometries' bounding spheres; 1 for a prismatic joint (what it moves moves by its own travel).
        Computed once from the URDF (collision geometry through Pinocchio/coal)."""
        return self._reach_bound()[0].copy()

    def sweep_bound(self, travel: np.ndarray, load: Load | None = None) -> float:
        """An upper bound (m) on how far any point of the robot (the tool, the chassis, every link) gets from where it
        is while each joint moves by at most ``travel`` (m or rad, `joint_names` order), in any configuration.

        Moving one joint at a time from the start to any configuration on the way, a point at most R_j from revolute
        joint j's axis moves at most R_j |dq_j| (an arc, longer than its chord), a prismatic joint moves it by |dq_j|;
        by the triangle inequality the point's displacement is at most the sum. Prismatic joints at the root of the
        chain with orthogonal axes (a planar base's x and y) add in quadrature: their translations are orthogonal.
        Exact for a translating base; loose for an arm whose joints' motions cancel at the tool. With a ``load``, its
        points too: one is at most ``load.reach`` farther from a joint's axis than its frame's origin (a point of the
        robot), so each joint that is not a root translation gets that much longer a lever arm."""
        dq = np.abs(np.asarray(travel, float))
        if dq.shape != (self.n,):
            raise ValueError(f"travel must have shape ({self.n},), got {dq.shape}")
        return self._sweep(dq, load)

    def _sweep(self, dq: np.ndarray, load: Load | None) -> float:
        """`sweep_bound` of non-negative travels ``dq`` (n,)."""
        _, _, orthogonal = self._reach_bound()
        translation = dq[self._root_joints]
        base = float(np.sqrt(np.add.reduce(translation * translation))) if orthogonal \
            else float(np.add.reduce(translation))
        return base + float(np.dot(self._arms_with(load), dq[self._other_joints]))

    def _radii_with(self, load: Load | None) -> np.ndarray:
        """The bounding spheres' radii, the load's last."""
        if load is None:
            return self._sphere_radius
        found = self._radii.get(load.radius)
        if found is None:
            found = self._radii[load.radius] = np.append(self._sphere_radius, load.radius)
        return found

    def _arms_with(self, load: Load | None) -> np.ndarray:
        """The lever arms of the joints that are not root translations, each ``load.reach`` longer with a load."""
        extra = load.reach if load is not None else 0.0
        found = self._arms.get(extra)
        if found is None:
            found = self._arms[extra] = self._reach_bound()[0][self._other_joints] + extra
        return found

    def stopping_distance(self, q: np.ndarray, path: np.ndarray, load: Load | None = None) -> float:
        """An upper bound (m) on how far any point of the robot gets from where it is at ``q`` while its joints follow
        ``path``: joint offsets from ``q`` at successive instants (shape (k, n), the first row zeros), each joint
        moving monotonically between two rows (as in a stop: `skills.trajectory.StopEstimate.path`).

        At each row, the exact displacement (forward kinematics) of every collision geometry's bounding sphere: its
        centre's displacement plus the chord its rotation sweeps at its radius (the tool frame lies on the cup's
        geometry). Between two rows, `sweep_bound` of the joints' motion over that interval is added: a point's
        displacement at any instant is at most its displacement at the row before plus how far it can move since.
        So the figure is a bound, yet tight where the arm's joints' motions cancel at the tool, which the lever-arm
        bound alone overstates several times. A ``load`` the robot holds is one more such sphere, fixed to its frame.
        """
        q0 = np.asarray(q, float)
        rows = np.asarray(path, float)
        if q0.shape != (self.n,) or rows.ndim != 2 or rows.shape[1] != self.n or not len(rows):
            raise ValueError(f"q must have shape ({self.n},) and path (k, {self.n}), got {q0.shape} and {rows.shape}")
        self._reach_bound()
        bound = self._sweep(np.maximum.reduce(np.abs(rows), axis=0), load)
        if bound <= REFINE_ABOVE or not rows[:, self._other_joints].any():
            return bound  # small anyway, or a translating base (the bound is then exact)
        c0, r0 = self._geometry_poses(q0, load)
        radius = self._radii_with(load)
        moves = np.abs(rows[1:] - rows[:-1])  # each joint's travel over each interval (monotone within it)
        base = moves[:, self._root_joints]
        ahead = np.empty(len(rows))  # how far a point can move after each row until the next
        ahead[:-1] = (np.sqrt(np.add.reduce(base * base, axis=1)) if self._reach[2] else np.add.reduce(base, axis=1)) \
            + moves[:, self._other_joints] @ self._arms_with(load)
        ahead[-1] = 0.0
        at = q0 + rows
        first: dict[bytes, int] = {}  # a stop's path repeats rows (its first offset is the previous row's)
        which = [first.setdefault(row.tobytes(), k) for k, row in enumerate(at)]  # each row's first occurrence
        distinct = sorted(set(which))
        c1, r1 = self._poses_of(at[distinct], load)
        trace = np.stack([np.einsum("gij,gij->g", r, r0) for r in r1])  # trace(R1 R0^T) per geometry
        cos = np.minimum(np.maximum((trace - 1.0) / 2.0, -1.0), 1.0)
        chord = np.sqrt(np.maximum(0.0, 2.0 - 2.0 * cos))  # 2 sin(angle / 2)
        offset = c1 - c0
        shift = np.maximum.reduce(np.sqrt(np.add.reduce(offset * offset, axis=2)) + radius * chord, axis=1)
        best = max(0.0, float(np.max(shift[[distinct.index(k) for k in which]] + ahead)))
        return min(best, bound)

    def fastest_point_speed(self, q: np.ndarray, qd: np.ndarray, load: Load | None = None) -> float:
        """An upper bound (m/s) on the speed of the fastest point of the robot (and of ``load``) at joint positions
        ``q`` and velocities ``qd``: over the collision geometries' bounding spheres (and the load's), the speed of
        the centre plus the angular speed times the radius (frame Jacobians at ``q``)."""
        self._reach_bound()
        model, data = self.model, self.data
        pq = self._pin_q(np.asarray(q, float))
        v = np.empty(self.model.nv)
        v[self._to_pin] = np.asarray(qd, float)
        pin.computeJointJacobians(model, data, pq)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        twists = np.asarray([pin.getJointJacobian(model, data, j, frame) @ v for j in self._sphere_joints])
        placements = data.oMi.tolist()
        origins = np.asarray([placements[j].translation for j in self._sphere_joints])
        centres, _ = self._geometry_poses(np.asarray(q, float), load)  # after the Jacobians: data stays at q
        per = twists[self._sphere_joint]  # (g, 6): each geometry's joint twist
        lever = centres[:len(per)] - origins[self._sphere_joint]
        radius = self._sphere_radius
        if load is not None:
            fid = self.frame_id(load.frame)
            pin.updateFramePlacement(model, data, fid)  # the frame at q (the poses may come from the cache)
            per = np.vstack([per, pin.getFrameJacobian(model, data, fid, frame) @ v])
            lever = np.vstack([lever, centres[-1] - data.oMf[fid].translation])
            radius = np.append(radius, load.radius)
        w = per[:, 3:]
        linear = per[:, :3] + np.stack([w[:, 1] * lever[:, 2] - w[:, 2] * lever[:, 1],
                                        w[:, 2] * lever[:, 0] - w[:, 0] * lever[:, 2],
                                        w[:, 0] * lever[:, 1] - w[:, 1] * lever[:, 0]], axis=1)
        speeds = np.sqrt(np.add.reduce(linear * linear, axis=1)) + np.sqrt(np.add.reduce(w * w, axis=1)) * radius
        return float(speeds.max()) if len(speeds) else 0.0

    def _geometry_poses(self, q: np.ndarray, load: Load | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Bounding-sphere centres (g, 3) and the rotations of their joints (g, 3, 3) at ``q``: a geometry turns
        exactly as the joint frame it is fixed to. A ``load`` adds its sphere last (turning with its frame).

        The answers for the latest few configurations are kept: a stop bound, its look-ahead and the speed bound of
        one instant all start from the same ``q``. The arrays returned are shared: read them, do not write them."""
        def compute() -> tuple[np.ndarray, np.ndarray]:
            centres, rotations = self._poses_of(q[None], load)
            return centres[0], rotations[0]

        return self._poses.get((q.tobytes(), load), compute)

    def _poses_of(self, qs: np.ndarray, load: Load | None) -> tuple[np.ndarray, np.ndarray]:
        """`_geometry_poses` at each row of ``qs`` (k, n), computed: centres (k, g, 3) and rotations (k, g, 3, 3)
        (forward kinematics at each row; ``self.data`` is left at the last)."""
        self._reach_bound()  # reads the geometry once
        model, data = self.model, self.data
        oMi = data.oMi
        joints = self._sphere_joints
        fid = self.frame_id(load.frame) if load is not None else -1
        load_centre = np.asarray(load.centre, float) if load is not None else None
        homogeneous: list[list[np.ndarray]] = []
        load_centres: list[np.ndarray] = []
        load_rotations: list[np.ndarray] = []
        for q in qs:
            pin.forwardKinematics(model, data, self._pin_q(q))
            placements = oMi.tolist()  # one call; indexing oMi copies an SE3 per access
            homogeneous.append([placements[j].homogeneous for j in joints])
            if load_centre is not None:
                placement = pin.updateFramePlacement(model, data, fid)
                rotation = np.asarray(placement.rotation, float)
                load_centres.append(np.asarray(placement.translation, float) + rotation @ load_centre)
                load_rotations.append(rotation)
        frames = np.asarray(homogeneous)[:, self._sphere_joint]  # (k, g, 4, 4)
        rotations = frames[:, :, :3, :3]
        centres = frames[:, :, :3, 3] + (rotations @ self._sphere_offset[:, :, None])[..., 0]
        if load_centre is None:
            return centres, rotations
        return (np.concatenate([centres, np.asarray(load_centres)[:, None]], axis=1),
                np.concatenate([rotations, np.asarray(load_rotations)[:, None]], axis=1))

    def _reach_bound(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """(lever arm per joint, which joints are prismatic with only prismatic joints above them, whether those
        joints' axes are orthogonal)."""
        if self._reach is not None:
            return self._reach
        model = self.model
        geometry = pin.buildGeomFromUrdf(model, str(self.urdf_path), pin.COLLISION)
        # How far each body's points are from its joint's origin: its geometries' bounding spheres, its frames.
        extent = np.zeros(model.njoints)
        joints, offsets, radii = [], [], []
        for obj in geometry.geometryObjects:
            shape = obj.geometry
            shape.computeLocalAABB()
            centre = np.asarray(shape.aabb_center, float)
            offset = obj.placement.translation + obj.placement.rotation @ centre  # in its joint's frame
            joints.append(int(obj.parentJoint))
            offsets.append(offset)
            radii.append(float(shape.aabb_radius))
            extent[obj.parentJoint] = max(extent[obj.parentJoint], float(np.linalg.norm(offset)) + radii[-1])
        self._sphere_joints = sorted(set(joints))  # the joint frames geometries are fixed to, once each
        self._sphere_joint = np.asarray([self._sphere_joints.index(j) for j in joints], dtype=int)
        self._sphere_offset = np.asarray(offsets, float).reshape(-1, 3)
        self._sphere_radius = np.asarray(radii, float)
        for frame in model.frames:
            extent[frame.parentJoint] = max(extent[frame.parentJoint], float(np.linalg.norm(frame.placement.translation)))
        # Each joint's motion: its axis in its own frame (the LOCAL Jacobian column at its own origin).
        data = model.createData()
        pin.computeJointJacobians(model, data, pin.neutral(model))
        motion = {jid: pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL)[:, model.joints[jid].idx_v]
                  for jid in range(1, model.njoints)}
        prismatic = {jid: bool(np.linalg.norm(m[3:]) < 1e-12) for jid, m in motion.items()}
        arms = np.zeros(self.n)
        root = np.zeros(self.n, dtype=bool)
        axes = []
        for i, name in enumerate(self.joint_names):
            jid = model.getJointId(name)
            if prismatic[jid]:
                arms[i] = 1.0
                root[i] = all(prismatic[k] for k in model.supports[jid][1:])
                if root[i]:
                    world = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)[:3, model.joints[jid].idx_v]
                    axes.append(world / np.linalg.norm(world))
                continue
            axis = motion[jid][3:] / np.linalg.norm(motion[jid][3:])
            below = set(model.subtrees[jid]) - {jid}
            reach = extent[jid]
            for k in below:
                offset = 0.0
                for m in model.supports[k]:
                    if m not in below:
                        continue
                    t = np.asarray(model.jointPlacements[m].translation, float)
                    if model.parents[m] == jid:  # rigid in this joint's frame: only its distance to the axis counts
                        t = t - axis * float(axis @ t)
                    offset += float(np.linalg.norm(t))
                reach = max(reach, offset + extent[k])
            arms[i] = reach
        gram = np.asarray(axes) @ np.asarray(axes).T if axes else np.zeros((0, 0))
        orthogonal = bool(np.allclose(gram, np.eye(len(axes)), atol=1e-9))
        self._root_joints = np.flatnonzero(root)
        self._other_joints = np.flatnonzero(~root)
        self._reach = (arms, root, orthogonal)
        return self._reach
