"""`SimRobot`: the mobile manipulator in PyBullet, implementing `skills.interface.RobotInterface`.

Joints are position-controlled (POSITION_CONTROL, motor force = the YAML `effort`). The suction cup (`sim.suction`) is
modelled as a fixed constraint welded at the tool frame: while the vacuum is on and a dynamic body touches the cup face
(within `contact_distance`), it is welded seated flush on the cup face (the vacuum draws it in by the gap) with
maxForce = holding force, and cup↔body collisions are filtered.
If the held body is pulled more than `tear_distance` off the weld (overload), it drops.

`stopping()` is the robot's current stopping time and distance, from the measured joint velocities (and their rate
of change since the previous call) and the model's stop limits: what a real driver would report from its encoders
and its safety configuration.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from robot_models.model import RobotModel
from sim.arm import Joints
from sim.physics import pybullet as p
from sim.physics import Physics
from sim.suction import SuctionCup, SuctionRobot
from skills.kinematics import Kinematics


COMMANDED_REST = 1e-4
"""Set-points that move slower than this (m/s or rad/s, per joint), with feed-forward velocities below it too, ask
for no motion: the tail of a protective stop moves its last set-points by some 1e-8 per cycle."""

ACCELERATION_WINDOW = 0.1
"""Seconds over which `SimRobot.stopping()` differentiates the measured velocities (longer: taken as unknown, 0)."""


class SimRobot(Joints, SuctionRobot):
    """The robot of `model` loaded into `physics`, its chassis at `base_location`, its arm at `arm_configuration`.

    Args:
        physics: The world.
        model: The robot description.
        base_location: A named location of the model or (x, y, yaw).
        arm_configuration: A named configuration of the model or 6 joint positions.
        holding_force: Override of the model's suction holding force (N).
        control_period: Seconds per set-point; default: the physics timestep (one skill step per physics step).
        position_gain / velocity_gain: PyBullet motor gains.
    Attributes:
        body_id: PyBullet body id.  held_body: id of the body the cup holds, or None.
    """

    def __init__(self, physics: Physics, model: RobotModel, base_location: str | Sequence[float] = "receiving",
                 arm_configuration: str | Sequence[float] = "home", *, holding_force: float | None = None,
                 control_period: float | None = None, position_gain: float = 0.3, velocity_gain: float = 1.0,
                 contact_distance: float = 0.005, tear_distance: float = 0.02) -> None:
        body = p.loadURDF(str(model.urdf_path), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                          physicsClientId=physics.client)
        super().__init__(physics, model, body, position_gain=position_gain, velocity_gain=velocity_gain)
        links = self.links
        if model.tool_frame not in links or "suction_cup" not in links:
            raise ValueError(f"{model.urdf_path}: needs links {model.tool_frame!r} and 'suction_cup'")
        self.tool_link = links[model.tool_frame]
        self.cup_link = links["suction_cup"]
        self._period = physics.timestep if control_period is None else float(control_period)
        self._contact_distance = contact_distance
        self._tear_distance = tear_distance
        self.cup = SuctionCup(physics, self.body_id, self.tool_link, (self.cup_link, self.tool_link),
                              float(model.holding_force if holding_force is None else holding_force),
                              seek=self._seek, torn=self._torn)
        self._last_target: np.ndarray | None = None
        self.speed_override = 1.0
        """The safety-rated speed override (``skills.interface.SpeedOverride``): the fraction of the velocity limits
        every motion may use now; the safety layer's governor sets it (``executive.safety``)."""
        self.commanded_motion = False
        """The last set-points asked for motion (set-points or feed-forward velocities moving faster than
        :data:`COMMANDED_REST`): False while the robot holds still, even when something pushes it (the world scores a
        contact with a robot holding still apart from a collision)."""
        self._kinematics = Kinematics(model.urdf_path, model.joint_names)
        self._last_velocity: tuple[float, np.ndarray] | None = None
        """(time, joint velocities) at the last `stopping()`, to estimate the joints' accelerations."""
        self._stopping: tuple[int, tuple[float, float]] | None = None
        q = np.zeros(len(self._joints))
        base = model.location(base_location) if isinstance(base_location, str) else tuple(base_location)
        arm = (model.configuration(arm_configuration) if isinstance(arm_configuration, str)
               else np.asarray(arm_configuration, float))
        q[model.base_indices] = base
        q[model.arm_indices] = arm
        self.reset(q)
        physics.add_post_step_hook(self.cup.after_step)

    # -- RobotInterface (joint names, time, measured joints: Joints; the suction calls: SuctionRobot) -----------
    @property
    def control_period(self) -> float:
        """Seconds per set-point."""
        return self._period

    def set_joint_targets(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Position set-points (and optional feed-forward velocities) for all joints; notes whether they ask for
        motion (:attr:`commanded_motion`)."""
        super().set_joint_targets(positions, velocities)
        q = np.asarray(positions, float)
        qd = np.zeros_like(q) if velocities is None else np.asarray(velocities, float)
        last, self._last_target = self._last_target, q.copy()
        self.commanded_motion = bool(np.any(np.abs(qd) > COMMANDED_REST)) or last is None or bool(
            np.any(np.abs(q - last) > COMMANDED_REST * self._period))

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tool frame (URDF link frame, not the COM) position and quaternion xyzw."""
        s = p.getLinkState(self.body_id, self.tool_link, computeForwardKinematics=True, physicsClientId=self._c)
        return np.asarray(s[4]), np.asarray(s[5])

    def stopping(self) -> tuple[float, float]:
        """(T_s, S_s) of a protective stop begun now: seconds until every joint is at rest and an upper bound (m) on
        how far any point of the robot travels meanwhile. The time-optimal stop within the model's stop limits
        (`skills.trajectory.StopPlanner`) from the measured velocities and accelerations (the velocity change over
        the previous call, if at most `ACCELERATION_WINDOW` ago), its joint path mapped to Cartesian distance by
        `skills.kinematics.Kinematics.stopping_distance` (forward kinematics along the stop, bounded in between).
        (0, 0) at rest. Computed once per physics step."""
        steps, now = self.physics.steps, self.physics.time
        if self._stopping is not None and self._stopping[0] == steps:
            return self._stopping[1]
        velocity = self.joint_velocities()
        acceleration = np.zeros_like(velocity)
        if self._last_velocity is not None and 0.0 < now - self._last_velocity[0] <= ACCELERATION_WINDOW:
            acceleration = (velocity - self._last_velocity[1]) / (now - self._last_velocity[0])
        self._last_velocity = (now, velocity)
        stop = self._stop_planner.plan(velocity, acceleration)
        distance = self._kinematics.stopping_distance(self.joint_positions(), stop.path) if stop.duration else 0.0
        self._stopping = (steps, (stop.duration, distance))
        return stop.duration, distance

    # -- simulation extras ------------------------------------------------------------------------------------
    def reset(self, q: np.ndarray) -> None:
        """Teleport the joints to `q` at rest and hold there (drops anything held)."""
        self.cup.release()
        super().reset(q)
        self.speed_override = 1.0
        self._last_velocity = None
        self._stopping = None

    def set_effort_limit(self, joint: str, effort: float) -> None:
        """Change one joint's motor force limit (fault injection: a weak or blocked joint)."""
        self._forces[self.model.indices([joint])[0]] = float(effort)

    def _frame_of(self, body: int, link: int) -> tuple[Sequence[float], Sequence[float]]:
        if link < 0:
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self._c)
            return pos, orn
        s = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=self._c)
        return s[0], s[1]

    @property
    def vacuum_failed(self) -> bool:
        """Simulation extra: a vacuum fault (the suction cup holds nothing while it is set; sim.faults)."""
        return self.cup.failed

    @vacuum_failed.setter
    def vacuum_failed(self, failed: bool) -> None:
        self.cup.failed = failed

    def _seek(self) -> None:
        tool_pos, tool_orn = self.tool_pose()
        inv_pos, inv_orn = p.invertTransform(tool_pos.tolist(), tool_orn.tolist())
        for i in range(p.getNumBodies(physicsClientId=self._c)):
            body = p.getBodyUniqueId(i, physicsClientId=self._c)
            if body == self.body_id:
                continue
            for pt in p.getClosestPoints(self.body_id, body, self._contact_distance, linkIndexA=self.cup_link,
                                         physicsClientId=self._c):
                link = pt[4]
                if p.getDynamicsInfo(body, link, physicsClientId=self._c)[0] <= 0:
                    continue  # static or kinematic: nothing to lift
                on_cup = p.multiplyTransforms(inv_pos, inv_orn, pt[5], [0, 0, 0, 1])[0]
                if on_cup[2] >= -self._contact_distance:  # the contact is on the cup face, not its side
                    # How far the body's nearest point stands off the cup face (along tool +z): the vacuum
                    # draws the body in by that much, so the weld holds it seated on the face.
                    gap = p.multiplyTransforms(inv_pos, inv_orn, pt[6], [0, 0, 0, 1])[0][2]
                    self._attach(body, link, tool_pos.tolist(), tool_orn.tolist(), gap)
                    return

    def _attach(self, body: int, link: int, tool_pos: list[float], tool_orn: list[float], gap: float = 0.0) -> None:
        """Weld `body` to the tool frame, seated on the cup face: a body touching the cup `gap` m off its face
        (at most `contact_distance`) is held `gap` nearer, flush on the face, as a real cup draws it in. Welding
        it where it happened to be would leave it up to 5 mm proud of where the tool frame says it is, so at the
        wall slot the robot would press it into the wall against the weld (saturated at the holding force), and
        the held panel crept round the cup axis until it was nailed."""
        com_pos, com_orn = self._frame_of(self.body_id, self.tool_link)
        inv = p.invertTransform(com_pos, com_orn)
        parent = p.multiplyTransforms(inv[0], inv[1], tool_pos, tool_orn)
        c_pos, c_orn = self._frame_of(body, link)
        inv_c = p.invertTransform(c_pos, c_orn)
        gap = min(max(float(gap), -self._contact_distance), self._contact_distance)
        seat = p.multiplyTransforms(tool_pos, tool_orn, [0.0, 0.0, gap], [0, 0, 0, 1])[0]  # the body's face point
        child = p.multiplyTransforms(inv_c[0], inv_c[1], seat, tool_orn)
        self.cup.weld(body, link, parent, child)

    def _torn(self) -> bool:
        """Whether the held body is more than the tear distance off its weld."""
        assert self.cup.held_body is not None and self.cup.frames is not None
        child = self.cup.frames[1]
        c_pos, c_orn = self._frame_of(self.cup.held_body, self.cup.held_link)
        weld = p.multiplyTransforms(c_pos, c_orn, child[0], child[1])[0]
        return bool(np.linalg.norm(np.asarray(weld) - self.tool_pose()[0]) > self._tear_distance)
