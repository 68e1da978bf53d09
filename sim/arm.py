"""A simulated fixed-base arm with a suction cup in PyBullet (`SimArm`, a `skills.interface.RobotInterface` and
`skills.interface.Locator`), and the position control of a URDF's joints it is built on (`Joints`).

Joints are position-controlled (POSITION_CONTROL, motor force = the YAML `effort`), one set-point per physics step.
The cup is the model's `tool_offset` on its `tool_frame` (the flange): while the vacuum is on and a graspable
box's face lies within `contact_distance` of the cup face (and under it), the box is welded seated on the cup face
with maxForce = the holding force; pulled more than `tear_distance` off the weld, it drops.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from robot_models.model import RobotModel
from sim.physics import pybullet as p
from sim.physics import Physics, joint_states
from sim.suction import SuctionCup, SuctionRobot
from skills.kinematics import Kinematics
from skills.trajectory import StopPlanner

Locate = Callable[[str], tuple[np.ndarray, np.ndarray, np.ndarray]]


class Joints:
    """Position control of a URDF's joints named by a robot model."""

    def __init__(self, physics: Physics, model: RobotModel, body: int, *, position_gain: float,
                 velocity_gain: float) -> None:
        self.physics = physics
        self.model = model
        self._c = physics.client
        self.body_id = body
        self.links: dict[str, int] = {}
        by_name: dict[str, int] = {}
        for j in range(p.getNumJoints(body, physicsClientId=self._c)):
            info = p.getJointInfo(body, j, physicsClientId=self._c)
            by_name[info[1].decode()] = j
            self.links[info[12].decode()] = j
        missing = [n for n in model.joint_names if n not in by_name]
        if missing:
            raise ValueError(f"{model.urdf_path}: joints {missing} of {model.yaml_path} not found")
        self._joints = [by_name[n] for n in model.joint_names]
        self._forces = model.effort.astype(float).tolist()
        n = len(self._joints)
        self._kp, self._kd = [position_gain] * n, [velocity_gain] * n
        self._stop_planner = StopPlanner(model.stop_acceleration, model.stop_jerk)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.model.joint_names

    @property
    def control_period(self) -> float:
        return self.physics.timestep

    def time(self) -> float:
        return self.physics.time

    def joint_positions(self) -> np.ndarray:
        return joint_states(self.body_id, self._joints, 0, self._c)

    def joint_velocities(self) -> np.ndarray:
        return joint_states(self.body_id, self._joints, 1, self._c)

    def set_joint_targets(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        q = np.asarray(positions, float)
        if q.shape != (len(self._joints),):
            raise ValueError(f"positions must have shape ({len(self._joints)},), got {q.shape}")
        qd = np.zeros_like(q) if velocities is None else np.asarray(velocities, float)
        p.setJointMotorControlArray(self.body_id, self._joints, p.POSITION_CONTROL, targetPositions=q.tolist(),
                                    targetVelocities=qd.tolist(), forces=self._forces, positionGains=self._kp,
                                    velocityGains=self._kd, physicsClientId=self._c)

    def reset(self, q: Sequence[float]) -> None:
        """Teleport the joints to ``q`` at rest and hold there."""
        for j, v in zip(self._joints, q):
            p.resetJointState(self.body_id, j, float(v), 0.0, physicsClientId=self._c)
        self.set_joint_targets(np.asarray(q, float))


class SimArm(Joints, SuctionRobot):
    """A fixed-base arm with a suction cup (the model's ``tool_offset`` on its ``tool_frame``).

    Args:
        graspable: Body id -> half extents of the boxes the cup can hold.
        locate: What ``locate(name)`` answers (the site's pose estimates).
    """

    def __init__(self, physics: Physics, model: RobotModel, base: Sequence[float], *,
                 graspable: Mapping[int, np.ndarray] | None = None, locate: Locate | None = None,
                 contact_distance: float = 0.005, tear_distance: float = 0.02, position_gain: float = 0.6, integral_gain: float = 0.0) -> None:
        body = p.loadURDF(str(model.urdf_path), basePosition=list(base), useFixedBase=True,
                          physicsClientId=physics.client)
        super().__init__(physics, model, body, position_gain=position_gain, velocity_gain=1.0)
        if model.tool_frame not in self.links:
            raise ValueError(f"{model.urdf_path}: no link {model.tool_frame!r} (tool_frame of {model.yaml_path})")
        self.tool_link = self.links[model.tool_frame]
        self.graspable = dict(graspable or {})
        self._locate = locate
        self._contact_distance = contact_distance
        self._tear_distance = tear_distance
        self.cup = SuctionCup(physics, body, self.tool_link, (self.tool_link, self.tool_link - 1),
                              model.holding_force, seek=self._seek, torn=self._torn)
        self._kinematics = Kinematics(model.urdf_path, model.joint_names)
        self.integral_gain, self.integral_limit = integral_gain, 0.05
        self._integral = np.zeros(len(model.joint_names))
        physics.add_post_step_hook(self.cup.after_step)

    def set_joint_targets(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Set-points, through the servo's integral term (``integral_gain`` per s on the measured error, bounded to
        ``integral_limit`` rad): what a real joint controller does against gravity, so a held load does not make
        the arm sag off its set-point."""
        q = np.asarray(positions, float)
        if not self.integral_gain:  # no integral term: the set-points as given (nothing to measure)
            super().set_joint_targets(q, velocities)
            return
        error = q - self.joint_positions()
        self._integral = np.clip(self._integral + error * self.control_period * self.integral_gain,
                                 -self.integral_limit, self.integral_limit)
        super().set_joint_targets(q + self._integral, velocities)

    # -- RobotInterface + Locator (the suction calls: SuctionRobot) ---------------------------------------------
    def flange_pose(self) -> tuple[np.ndarray, np.ndarray]:
        s = p.getLinkState(self.body_id, self.tool_link, computeForwardKinematics=True, physicsClientId=self._c)
        return np.asarray(s[4]), np.asarray(s[5])

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The cup face's pose (the tool frame moved by the model's ``tool_offset``)."""
        pos, orn = self.flange_pose()
        face = p.multiplyTransforms(pos.tolist(), orn.tolist(), list(self.model.tool_offset), [0, 0, 0, 1],
                                    physicsClientId=self._c)[0]
        return np.asarray(face), orn

    def stopping(self) -> tuple[float, float]:
        velocity = self.joint_velocities()
        stop = self._stop_planner.plan(velocity)
        if not stop.duration:
            return 0.0, 0.0
        return stop.duration, self._kinematics.stopping_distance(self.joint_positions(), stop.path)

    def locate(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._locate is None:
            raise KeyError(f"this arm locates nothing (asked for {name!r})")
        return self._locate(name)

    # -- the cup --------------------------------------------------------------------------------------------------
    def _on_face(self, body: int) -> float | None:
        """How far the cup face stands off a face of ``body`` it is over (None: not over one, or too far)."""
        half = self.graspable[body]
        face, orn = self.tool_pose()
        pos, born = p.getBasePositionAndOrientation(body, physicsClientId=self._c)
        inv = p.invertTransform(pos, born)
        local = np.asarray(p.multiplyTransforms(inv[0], inv[1], face.tolist(), [0, 0, 0, 1])[0])
        axis = np.asarray(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        body_rot = np.asarray(p.getMatrixFromQuaternion(born)).reshape(3, 3)
        k = int(np.argmax(np.abs(body_rot.T @ axis)))  # the box axis along the cup's
        others = [i for i in range(3) if i != k]
        if any(abs(local[i]) > half[i] for i in others):
            return None
        gap = abs(local[k]) - half[k]
        return gap if -self._contact_distance <= gap <= self._contact_distance else None

    def touching(self, body: int) -> bool:
        """Whether the cup face is on ``body`` (within the contact distance): for the contact relation."""
        return body in self.graspable and self._on_face(body) is not None

    def _seek(self) -> None:
        for body in self.graspable:
            gap = self._on_face(body)
            if gap is not None:
                self._attach(body, gap)
                return

    def _attach(self, body: int, gap: float) -> None:
        """Weld ``body`` to the flange, drawn in by ``gap`` so it sits on the cup face."""
        flange_pos, flange_orn = self.flange_pose()
        com = p.getLinkState(self.body_id, self.tool_link, physicsClientId=self._c)
        inv_com = p.invertTransform(com[0], com[1])
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self._c)
        axis = np.asarray(p.getMatrixFromQuaternion(flange_orn.tolist())).reshape(3, 3)[:, 2]
        seated = (np.asarray(pos) - axis * gap).tolist()
        weld = p.multiplyTransforms(inv_com[0], inv_com[1], seated, orn)
        self.cup.weld(body, -1, weld, ([0, 0, 0], [0, 0, 0, 1]))

    def _torn(self) -> bool:
        """Whether the held box is more than the tear distance off its weld."""
        assert self.cup.held_body is not None and self.cup.frames is not None
        parent = self.cup.frames[0]
        com = p.getLinkState(self.body_id, self.tool_link, physicsClientId=self._c)
        weld = p.multiplyTransforms(com[0], com[1], parent[0], parent[1])[0]
        pos, _ = p.getBasePositionAndOrientation(self.cup.held_body, physicsClientId=self._c)
        return math.dist(weld, pos) > self._tear_distance

    def reset(self, q: Sequence[float]) -> None:
        self.cup.active = False
        self.cup.release()
        self._integral = np.zeros(len(self.model.joint_names))
        super().reset(q)
