"""The names of the run log's events (``{"kind": "event", "event": NAME, ...}``, :mod:`executive.runlog`): what
happened to a behaviour, a guard or the safety layer. Everything that emits or reads an event names it with
:class:`EventName`.
"""

from __future__ import annotations

import enum

__all__ = ["EventName"]


class EventName(str, enum.Enum):
    """The ``event`` of an event record: what happened to a behaviour or a guard at that tick.

    A member is a ``str`` and equals its value (``EventName.SKILL_STARTED == "skill_started"``), so records read
    from JSON compare with the members directly.
    """

    SKILL_STARTED = "skill_started"
    """A behaviour's skill took the robot."""
    SKILL_RESUMED = "skill_resumed"
    """A halted behaviour started again once its guards held again."""
    SKILL_SUCCEEDED = "skill_succeeded"
    """The skill reported SUCCESS."""
    SKILL_FAILED = "skill_failed"
    """The skill reported FAILURE."""
    SKILL_HALTED = "skill_halted"
    """The running skill was stopped (its node was interrupted) and brakes to rest."""
    GUARD_FALSE = "guard_false"
    """A guard of the running behaviour turned false (the detail says which and why); the behaviour is halted."""
    SKILL_ABANDONED = "skill_abandoned"
    """A halted behaviour the decision no longer selects, or one a fault interrupted, was ended; the tree decides
    afresh."""
    FAULT = "fault"
    """Something the active behaviour must not run on with (a lost grip: the robot's attachment vanished)."""
    UNGUARDED = "unguarded"
    """The run has no guards (``--no-guards``): written once at the start, so no log hides it."""
    SAFETY_HOLD = "safety_hold"
    """The safety layer held the robot: a motion guard turned false while a skill moved (whoever commanded it)."""
    SAFETY_RESUME = "safety_resume"
    """The safety layer let a held skill go on: its motion guards held again."""
    SAFETY_ABANDON = "safety_abandon"
    """The safety layer ended a held skill instead: the robot's sphere changed while it was held."""
    SAFETY_SPEED = "safety_speed"
    """The safety layer changed the robot's speed override (slower near a person, faster again as they leave)."""
    GAVE_UP = "gave_up"
    """The behaviour failed at its goal as often as the executive tries (:mod:`executive.attempts`): the detail
    names the behaviour, its goal and the last failure; the record's ``goal``, ``attempts`` and ``message`` say them
    apart. Later decisions for that behaviour at that goal wait."""
    TAKEOVER = "takeover"
    """An operator took the robot from the executive, which was stuck (the detail says why and which operator);
    no behaviour starts until the hand-back."""
    HANDBACK = "handback"
    """The operator gave the robot back: it was idle and the executive's observation matched a learned state again
    (the detail says which)."""
