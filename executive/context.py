"""What the nodes of one compiled tree share: the latest observation, the decision, who owns the robot, the events.

One :class:`ExecutiveContext` per tree, passed to every leaf and guard decorator at construction (no global
blackboard). The leaves (:mod:`executive.leaves`) and the guard decorator (:mod:`executive.guard_decorator`) read
and write it; the runtime loop (:mod:`executive.runtime`) logs it after every tick.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, Protocol, runtime_checkable

from executive.decision import Decision
from executive.guards import GuardContext
from executive.observation import Observation


class Activity(str, enum.Enum):
    """What the robot is doing, as the executive sees it."""

    IDLE = "idle"
    """No skill owns the robot."""
    RUNNING = "running"
    """A behaviour's skills are executing."""
    HALTED = "halted"
    """A behaviour was interrupted (guard false) and resumes when its guards hold again."""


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
    active: str | None = None
    """The behaviour that owns the robot: started, running or halted, until it ends."""
    activity: Activity = Activity.IDLE
    blocked: dict[str, int] = field(default_factory=dict)
    """Behaviour -> key frame at which it ended; it may not start again before the observation changes."""
    guard_values: dict[str, bool] = field(default_factory=dict)
    wait_reason: str = ""
    events: list[dict[str, Any]] = field(default_factory=list)
    last_failure: str | None = None
    last_behaviour: str = ""
    """The behaviour the robot started last ("" before any): the robot knows what it did."""
    fault: str | None = None
    """A fault noticed in the observation (a lost grip) that the active behaviour must not run on with."""

    def reset(self) -> None:
        """Forget the episode: every field back to its default (the context holds nothing else)."""
        for f in fields(self):
            if f.default_factory is not MISSING:
                setattr(self, f.name, f.default_factory())
            else:
                setattr(self, f.name, f.default)

    def event(self, kind: str, behaviour: str | None, detail: str = "") -> None:
        t = self.observation.t if self.observation is not None else 0.0
        self.events.append({"kind": "event", "t": round(t, 4), "event": kind, "behaviour": behaviour, "detail": detail})

    def guard_context(self) -> GuardContext:
        obs = self.observation
        if obs is None:
            return GuardContext(dict(self.variables))
        return GuardContext(dict(self.variables), obs.graph, dict(obs.types))
