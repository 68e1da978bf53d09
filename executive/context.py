"""What the nodes of one compiled tree share: the latest observation, the decision, who owns the robot, the events.

One :class:`ExecutiveContext` per tree, passed to every leaf and guard decorator at construction (no global
blackboard). Who owns the robot is its :class:`~executive.ownership.Ownership`, changed only by that state
machine's transitions, which the acting nodes drive; the conditions only read it. The leaves
(:mod:`executive.leaves`) and the guard decorator (:mod:`executive.guard_decorator`) read and write the context; the
runtime loop (:mod:`executive.runtime`) logs it after every tick.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, Protocol, runtime_checkable

from executive.attempts import Attempts
from executive.decision import Decision
from executive.events import EventName
from executive.guards import GuardContext
from executive.observation import Observation
from executive.ownership import Activity, Ownership

__all__ = ["Activity", "EpisodeNode", "ExecutiveContext"]  # Activity: re-exported from executive.ownership


@runtime_checkable
class EpisodeNode(Protocol):
    """A node that remembers something of the episode besides the context (a grip it saw, when its guards came
    back): :meth:`~executive.compiler.CompiledPolicy.reset` makes it forget before the next one."""

    def reset_episode(self) -> None:
        """Forget the last episode; the configuration stays."""


@dataclass
class ExecutiveContext:
    """State the leaves of one tree share; one per tree, passed at construction."""

    observation: Observation | None = None
    variables: Mapping[str, Any] = field(default_factory=dict)
    decision: Decision | None = None
    keyframe: int = 0
    """Counts key observations (observations that changed)."""
    blocked: dict[str, int] = field(default_factory=dict)
    """Behaviour -> key frame at which it ended; it may not start again before the observation changes."""
    guard_values: dict[str, bool] = field(default_factory=dict)
    wait_reason: str = ""
    """Why nothing may run, as the nodes ticked this tick said (the decide node empties it every tick)."""
    events: list[dict[str, Any]] = field(default_factory=list)
    last_failure: str | None = None
    fault: str | None = None
    """A fault noticed in the observation (a lost grip) that the active behaviour must not run on with."""
    attempts: Attempts = field(default_factory=Attempts)
    """The failures in a row of each behaviour at its goal, and those given up (:mod:`executive.attempts`); its
    limit and retry delay are configuration and outlive :meth:`reset`."""
    operator: str | None = None
    """Who drives the robot instead of the executive during a takeover (None: the executive does). While set no
    behaviour starts, and a grip the robot loses is the operator's doing, not a fault."""

    ownership: Ownership = field(init=False)
    """Who owns the robot and what it is doing (its transitions emit their events here)."""

    def __post_init__(self) -> None:
        self.ownership = Ownership(self.event)

    @property
    def active(self) -> str | None:
        """The behaviour that owns the robot: started, running or halted, until it ends."""
        return self.ownership.active

    @property
    def activity(self) -> Activity:
        return self.ownership.activity

    @property
    def last_behaviour(self) -> str:
        """The behaviour the robot started last ("" before any): the robot knows what it did."""
        return self.ownership.last

    def reset(self) -> None:
        """Forget the episode: every field back to its default, the attempts cleared (their limit and retry delay
        stay), the ownership idle (the context holds nothing else)."""
        for f in fields(self):
            if not f.init:
                continue
            if f.name == "attempts":
                self.attempts.clear()
                continue
            if f.default_factory is not MISSING:
                setattr(self, f.name, f.default_factory())
            else:
                setattr(self, f.name, f.default)
        self.ownership = Ownership(self.event)

    def event(self, kind: EventName, behaviour: str | None, detail: str = "", **extra: Any) -> None:
        """Append an event record (``executive.runlog``) at the time of the latest observation; ``extra`` are
        further JSON-ready fields of the record (a ``gave_up`` event's goal, attempts and message)."""
        t = self.observation.t if self.observation is not None else 0.0
        self.events.append({"kind": "event", "t": round(t, 4), "event": kind.value, "behaviour": behaviour,
                            "detail": detail, **extra})

    def guard_context(self) -> GuardContext:
        obs = self.observation
        if obs is None:
            return GuardContext(dict(self.variables))
        return GuardContext(dict(self.variables), obs.graph, dict(obs.types))
