"""Who owns the robot: the state machine of the active behaviour, each transition with its run-log event.

One behaviour at a time owns the robot. :class:`Ownership` is that owner and what it is doing (:class:`Activity`),
changed only by its transitions, each of which emits its event (:class:`~executive.runlog.EventName`)::

    transition   from              to        event
    start        IDLE              RUNNING   skill_started     a behaviour takes the robot
    halt         RUNNING           HALTED    guard_false       one of its guards turned false
    resume       HALTED            RUNNING   skill_resumed     its guards hold again and the decision still selects it
    succeed      RUNNING           IDLE      skill_succeeded   its skills reported SUCCESS
    fail         RUNNING           IDLE      skill_failed      one of its skills reported FAILURE
    abandon      RUNNING, HALTED   IDLE      skill_abandoned   a fault stopped it, or the decision left it while halted

The nodes that act drive it (the skill leaf starts, resumes, succeeds and fails; the guard decorator halts; the
decide node abandons, right after the decision, by :func:`abandon_reason`); conditions only read it. A transition
from a state that does not allow it, or naming a behaviour that does not own the robot, is an
:class:`IllegalTransition` naming the state, the owner and the transition.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping

from executive.decision import Decision
from executive.events import EventName

__all__ = ["TRANSITIONS", "Activity", "IllegalTransition", "Ownership", "Transition", "abandon_reason"]


class Activity(str, enum.Enum):
    """What the robot is doing, as the executive sees it."""

    IDLE = "idle"
    """No behaviour owns the robot."""
    RUNNING = "running"
    """A behaviour's skills are executing."""
    HALTED = "halted"
    """A behaviour was interrupted (guard false) and resumes when its guards hold again."""


class Transition(str, enum.Enum):
    """A change of the owner or of what it is doing."""

    START = "start"
    """A behaviour takes the idle robot."""
    HALT = "halt"
    """The running behaviour is interrupted by a guard turning false; it keeps the robot."""
    RESUME = "resume"
    """The halted behaviour runs again."""
    SUCCEED = "succeed"
    """The running behaviour ended in SUCCESS; the robot is free."""
    FAIL = "fail"
    """The running behaviour ended in FAILURE; the robot is free."""
    ABANDON = "abandon"
    """The running or halted behaviour is ended without finishing; the robot is free."""


TRANSITIONS: Mapping[tuple[Activity, Transition], tuple[Activity, EventName]] = {
    (Activity.IDLE, Transition.START): (Activity.RUNNING, EventName.SKILL_STARTED),
    (Activity.RUNNING, Transition.HALT): (Activity.HALTED, EventName.GUARD_FALSE),
    (Activity.HALTED, Transition.RESUME): (Activity.RUNNING, EventName.SKILL_RESUMED),
    (Activity.RUNNING, Transition.SUCCEED): (Activity.IDLE, EventName.SKILL_SUCCEEDED),
    (Activity.RUNNING, Transition.FAIL): (Activity.IDLE, EventName.SKILL_FAILED),
    (Activity.RUNNING, Transition.ABANDON): (Activity.IDLE, EventName.SKILL_ABANDONED),
    (Activity.HALTED, Transition.ABANDON): (Activity.IDLE, EventName.SKILL_ABANDONED),
}
"""(state, transition) -> (next state, the event it emits); any other pair is illegal."""

Emit = Callable[[EventName, "str | None", str], None]
"""Told of every transition's event: (event, behaviour, detail)."""


class IllegalTransition(RuntimeError):
    """A transition the ownership's state does not allow, or of a behaviour that does not own the robot."""


class Ownership:
    """The behaviour that owns the robot and what it is doing; changed only by the transitions (module doc)."""

    def __init__(self, emit: Emit) -> None:
        self._emit = emit
        self._active: str | None = None
        self._activity = Activity.IDLE
        self._last = ""

    @property
    def active(self) -> str | None:
        """The behaviour that owns the robot: started, running or halted, until it ends (None: nobody)."""
        return self._active

    @property
    def activity(self) -> Activity:
        return self._activity

    @property
    def last(self) -> str:
        """The behaviour that started or resumed last ("" before any): the robot knows what it did."""
        return self._last

    def __eq__(self, other: object) -> bool:
        """Two ownerships are equal in the same state (the owner, what it does, the last behaviour)."""
        if not isinstance(other, Ownership):
            return NotImplemented
        return (self._active, self._activity, self._last) == (other._active, other._activity, other._last)

    __hash__ = None  # type: ignore[assignment]  # mutable

    def __repr__(self) -> str:
        return f"Ownership(active={self._active!r}, activity={self._activity.value}, last={self._last!r})"

    def running(self, behaviour: str) -> bool:
        """Whether ``behaviour`` owns the robot and runs."""
        return self._active == behaviour and self._activity is Activity.RUNNING

    def halted(self, behaviour: str) -> bool:
        """Whether ``behaviour`` owns the robot and is halted."""
        return self._active == behaviour and self._activity is Activity.HALTED

    def start(self, behaviour: str) -> None:
        """``behaviour`` takes the idle robot (``skill_started``)."""
        self._move(Transition.START, behaviour, "")
        self._active = self._last = behaviour

    def halt(self, behaviour: str, why: str) -> None:
        """The running ``behaviour`` is interrupted because ``why`` (``guard_false``); it keeps the robot."""
        self._move(Transition.HALT, behaviour, why)

    def resume(self, behaviour: str) -> None:
        """The halted ``behaviour`` runs again (``skill_resumed``)."""
        self._move(Transition.RESUME, behaviour, "")
        self._last = behaviour

    def succeed(self, behaviour: str, detail: str) -> None:
        """The running ``behaviour`` ended in SUCCESS (``skill_succeeded``); the robot is free."""
        self._move(Transition.SUCCEED, behaviour, detail)

    def fail(self, behaviour: str, detail: str) -> None:
        """The running ``behaviour`` ended in FAILURE (``skill_failed``); the robot is free."""
        self._move(Transition.FAIL, behaviour, detail)

    def abandon(self, behaviour: str, why: str) -> None:
        """The running or halted ``behaviour`` is ended because ``why`` (``skill_abandoned``); the robot is free."""
        self._move(Transition.ABANDON, behaviour, why)

    def _move(self, transition: Transition, behaviour: str, detail: str) -> None:
        state = self._activity
        step = TRANSITIONS.get((state, transition))
        if step is None:
            allowed = ", ".join(t.value for (s, t) in TRANSITIONS if s is state)
            raise IllegalTransition(
                f"ownership: cannot {transition.value} {behaviour!r} in state {state.value}"
                f"{f' (owned by {self._active!r})' if self._active is not None else ''}; "
                f"expected one of: {allowed}")
        if transition is not Transition.START and behaviour != self._active:
            raise IllegalTransition(f"ownership: cannot {transition.value} {behaviour!r} in state {state.value}: "
                                    f"{self._active!r} owns the robot")
        self._activity, event = step
        if self._activity is Activity.IDLE:
            self._active = None
        self._emit(event, behaviour, detail)


def abandon_reason(ownership: Ownership, decision: Decision | None, fault: str | None) -> str:
    """Why the owner must be abandoned now ("" when it goes on): a fault stops it; a halted behaviour goes on only
    while the decision still selects it or the candidates are what it brings about (its own progress: reposition
    has left the panel)."""
    active = ownership.active
    if active is None:
        return ""
    if fault:
        return fault
    if ownership.activity is Activity.HALTED and (
            decision is None or (decision.behaviour != active and active not in decision.reached)):
        return f"halted, and the decision is now {decision.behaviour if decision else 'none'}"
    return ""
