"""`SuctionCup`: the one suction cup of every simulated robot in PyBullet, and `SuctionRobot`, the suction part of
`skills.interface.RobotInterface` a robot with a cup gets from it.

The cup is on a robot body's ``tool_link``. While the vacuum is on (and not failed), every physics step either seeks
a body (the robot's ``seek``: how a body comes onto its cup face, which calls :meth:`SuctionCup.weld`) or, holding
one, asks the robot's ``torn`` whether it was pulled off (then it drops). A weld is a fixed constraint at the
holding force, with the cup's links not colliding with the held body; :meth:`SuctionCup.release` undoes both.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from sim.physics import pybullet as p
from sim.physics import Physics

Frame = tuple[Sequence[float], Sequence[float]]
"""A position and a quaternion (xyzw)."""


class SuctionCup:
    """The vacuum and the weld of a cup on ``tool_link`` of ``body``.

    Args:
        cup_links: The robot's links that stop colliding with a held body.
        seek: Called on a step with the vacuum on and nothing held; welds a body it finds on the cup.
        torn: Called on a step with a body held; True when the body was pulled off the weld.
    Attributes:
        held_body / held_link: The held body and link (None / -1: nothing held). frames: the weld's (parent,
        child) frames while one holds. failed: a vacuum fault (the cup holds nothing while it is set).
    """

    def __init__(self, physics: Physics, body: int, tool_link: int, cup_links: Sequence[int], holding_force: float,
                 *, seek: Callable[[], None], torn: Callable[[], bool]) -> None:
        self._c = physics.client
        self.body_id = body
        self.tool_link = tool_link
        self.cup_links = tuple(cup_links)
        self.holding_force = holding_force
        self._seek, self._torn = seek, torn
        self.active = False
        self.failed = False
        self.held_body: int | None = None
        self.held_link = -1
        self.frames: tuple[Frame, Frame] | None = None
        self._constraint: int | None = None

    def after_step(self, physics: Physics) -> None:
        """The physics post-step hook: drop the body on a vacuum fault; seek, or check the weld."""
        if self.failed and self.held_body is not None:
            self.release()  # an injected fault: the vacuum is lost, the cup lets go
        if not self.active or self.failed:
            return
        if self.held_body is None:
            self._seek()
        elif self._torn():
            self.release()

    def weld(self, body: int, link: int, parent: Frame, child: Frame) -> None:
        """Hold ``body``'s ``link``: a fixed constraint from ``parent`` (in the tool link's frame) to ``child`` (in
        the held link's), at the holding force."""
        self._constraint = p.createConstraint(
            self.body_id, self.tool_link, body, link, p.JOINT_FIXED, [0, 0, 0], parentFramePosition=parent[0],
            childFramePosition=child[0], parentFrameOrientation=parent[1], childFrameOrientation=child[1],
            physicsClientId=self._c)
        p.changeConstraint(self._constraint, maxForce=self.holding_force, physicsClientId=self._c)
        for cup_link in self.cup_links:
            p.setCollisionFilterPair(self.body_id, body, cup_link, link, 0, physicsClientId=self._c)
        self.held_body, self.held_link, self.frames = body, link, (parent, child)

    def release(self) -> None:
        """Let go of the held body (if any): the weld goes, the cup collides with it again."""
        if self._constraint is not None:
            p.removeConstraint(self._constraint, physicsClientId=self._c)
            self._constraint = None
        if self.held_body is not None:
            for cup_link in self.cup_links:
                p.setCollisionFilterPair(self.body_id, self.held_body, cup_link, self.held_link, 1,
                                         physicsClientId=self._c)
        self.held_body, self.held_link, self.frames = None, -1, None


class SuctionRobot:
    """The suction calls of ``skills.interface.RobotInterface`` for a robot with a :class:`SuctionCup` (``cup``)."""

    cup: SuctionCup

    @property
    def suction_active(self) -> bool:
        """True while the vacuum is on."""
        return self.cup.active

    def suction_on(self) -> None:
        """Vacuum on: the next step welds a body on the cup."""
        self.cup.active = True

    def suction_off(self) -> None:
        """Vacuum off: releases the held body at once."""
        self.cup.active = False
        self.cup.release()

    def suction_holding(self) -> bool:
        """True while a body is held."""
        return self.cup.held_body is not None

    @property
    def held_body(self) -> int | None:
        """The id of the body the cup holds, or None."""
        return self.cup.held_body

    @property
    def holding_force(self) -> float:
        """The cup's holding force (N): the weld's maximum force."""
        return self.cup.holding_force
