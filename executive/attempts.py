"""How often a behaviour failed at its goal, and when the executive stops trying.

A behaviour's attempt is keyed by its goal: the behaviour and the goal its skill calls take when it starts
(:func:`resolve_goal`, ``position(slot=0)``: :func:`attempt_label`). A failure counts towards that key; a success of
it sets the count back to nothing; another goal counts apart. A failed behaviour may try again at the same
observation once ``retry_delay`` seconds have passed (a new key observation lets it try at once, as any behaviour
that ended). Failures count in a row while the world stands still: a failure at another key observation than the
last one at that goal starts the count again (the worker who walked off with the panel has come back: the grasp
is a new attempt, not a third try at an unreachable goal). After ``limit`` failures in a row at one goal the
executive gives up on it: every later decision for
that behaviour at that goal waits, with a note that says so (:meth:`Attempts.given_up`), and the world is told
(event ``gave_up``, ``World.give_up``: :mod:`executive.runtime`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from executive.esec import SkillCall

__all__ = ["DEFAULT_MAX_ATTEMPTS", "DEFAULT_RETRY_DELAY", "Attempts", "GaveUp", "attempt_label", "behaviour_goal",
           "resolve_goal"]

DEFAULT_MAX_ATTEMPTS = 3
"""Failures in a row at one goal after which the executive gives up on it."""
DEFAULT_RETRY_DELAY = 1.0
"""s: how long a failed behaviour waits before it tries again at an unchanged observation."""

_PLACE_INDEX = re.compile(r"\{(\w+)\}")


def _index(variables: Mapping[str, Any], name: str, value: str) -> str:
    if name not in variables:
        raise ValueError(f"parameter {value!r} names monitored variable {name!r}, which is not monitored; "
                         f"known: {', '.join(sorted(variables))}")
    return str(int(variables[name]))


def resolve_goal(call: SkillCall, variables: Mapping[str, Any]) -> dict[str, Any]:
    """The call's goal now: a parameter named like a monitored variable takes its value; a place learned as
    ``name_{variable}`` (``executive.learning.generalise_params``) is filled in with the variable's value. A place
    naming a variable that is not monitored is a ``ValueError`` naming it and the monitored ones."""
    goal = dict(call.params)
    for key, value in goal.items():
        if key in variables:
            goal[key] = variables[key]
        elif isinstance(value, str) and "{" in value:
            goal[key] = _PLACE_INDEX.sub(lambda m: _index(variables, m.group(1), value), value)
    return goal


def behaviour_goal(calls: Sequence[SkillCall], variables: Mapping[str, Any]) -> dict[str, Any]:
    """The goal of a behaviour's calls now, merged (a later call's key wins); a call whose goal cannot be resolved
    contributes its learned parameters."""
    goal: dict[str, Any] = {}
    for call in calls:
        try:
            goal.update(resolve_goal(call, variables))
        except ValueError:
            goal.update(call.params)
    return goal


def attempt_label(behaviour: str, goal: Mapping[str, Any]) -> str:
    """``behaviour(key=value, ...)``, the keys sorted: how notes and events name an attempt."""
    return f"{behaviour}({', '.join(f'{k}={goal[k]}' for k in sorted(goal))})"


@dataclass(frozen=True)
class GaveUp:
    """The executive gave up on ``behaviour`` at ``goal`` after ``attempts`` failures, the last saying
    ``message``."""

    behaviour: str
    goal: Mapping[str, Any]
    attempts: int
    message: str

    @property
    def note(self) -> str:
        """What a decision for it says: ``gave up on position(slot=0) after 3 failed attempts: <message>``."""
        return (f"gave up on {attempt_label(self.behaviour, self.goal)} after {self.attempts} failed "
                f"attempt{'s' if self.attempts != 1 else ''}: {self.message}")


@dataclass
class Attempts:
    """The failures in a row of every (behaviour, goal) of one episode, and those given up.

    ``limit``: failures in a row at one goal after which it is given up (>= 1); ``retry_delay``: seconds a failed
    behaviour waits before it may start again at the same observation (>= 0)."""

    limit: int = DEFAULT_MAX_ATTEMPTS
    retry_delay: float = DEFAULT_RETRY_DELAY
    _failures: dict[str, int] = field(default_factory=dict)
    """attempt label -> failures in a row."""
    _retry_at: dict[str, float] = field(default_factory=dict)
    """behaviour -> the time from which it may start again at the observation it failed at."""
    _given_up: dict[str, GaveUp] = field(default_factory=dict)
    """attempt label -> the give-up."""
    _at: dict[str, int] = field(default_factory=dict)
    """attempt label -> the key observation of its last failure."""

    def __post_init__(self) -> None:
        if isinstance(self.limit, bool) or not isinstance(self.limit, int) or self.limit < 1:
            raise ValueError(f"max attempts must be an integer >= 1, got {self.limit!r}")
        if not self.retry_delay >= 0:
            raise ValueError(f"retry delay must be >= 0 s, got {self.retry_delay!r}")

    def clear(self) -> None:
        """Forget the episode's attempts; the limit and the delay stay."""
        self._failures.clear()
        self._retry_at.clear()
        self._given_up.clear()
        self._at.clear()

    def failures(self, behaviour: str, goal: Mapping[str, Any]) -> int:
        """Failures in a row of ``behaviour`` at ``goal``."""
        return self._failures.get(attempt_label(behaviour, goal), 0)

    def started(self, behaviour: str) -> None:
        """``behaviour`` started (again): its wait to retry is over."""
        self._retry_at.pop(behaviour, None)

    def failed(self, behaviour: str, goal: Mapping[str, Any], message: str, t: float,
               keyframe: int | None = None) -> GaveUp | None:
        """``behaviour`` failed at ``goal`` at time ``t`` saying ``message``: one more failure in a row. Returns the
        give-up when this failure reaches the limit (None while it may try again). Either way the behaviour may
        start again at this observation from ``t + retry_delay`` (at a goal not given up)."""
        label = attempt_label(behaviour, goal)
        if keyframe is not None:
            if self._at.get(label, keyframe) != keyframe:
                self._failures.pop(label, None)  # the world changed since the last failure: a new first attempt
            self._at[label] = keyframe
        count = self._failures.get(label, 0) + 1
        self._failures[label] = count
        self._retry_at[behaviour] = t + self.retry_delay  # at another goal, given up at this one or not
        if count >= self.limit:
            gave_up = GaveUp(behaviour, dict(goal), count, message)
            self._given_up[label] = gave_up
            return gave_up
        return None

    def succeeded(self, behaviour: str, goal: Mapping[str, Any]) -> None:
        """``behaviour`` succeeded at ``goal``: its failures in a row there are forgotten."""
        self._failures.pop(attempt_label(behaviour, goal), None)
        self._retry_at.pop(behaviour, None)

    def may_retry(self, behaviour: str, t: float) -> bool:
        """Whether ``behaviour``, which failed at the current observation, may start again at time ``t``."""
        at = self._retry_at.get(behaviour)
        return at is not None and t >= at

    def retry_at(self, behaviour: str) -> float | None:
        """When a failed ``behaviour`` may start again at the observation it failed at (None: it did not fail)."""
        return self._retry_at.get(behaviour)

    def given_up(self, behaviour: str, goal: Mapping[str, Any]) -> GaveUp | None:
        """The give-up of ``behaviour`` at ``goal``, None while the executive still tries it."""
        return self._given_up.get(attempt_label(behaviour, goal))
