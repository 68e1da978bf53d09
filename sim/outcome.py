"""Episode outcomes: success, or failure with a reason (the referee, ``sim.referee``, judges safety)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any


class Reason(str, enum.Enum):
    """Why an episode ended the way it did."""

    SUCCESS = "success"
    """Every panel within tolerance of its slot with four nails, the robot back at receiving, no violation."""
    PANEL_DROPPED = "panel_dropped"
    """A panel fell (below table height while nobody held it and no nail fixed it)."""
    TIMEOUT = "timeout"
    """The task did not finish within the task's time budget."""
    COLLISION = "collision"
    """The robot touched the table, the wall or the floor, or touched the worker while moving (faster than the
    task's at-rest speed). A worker who walks into a robot at rest is not a collision under ISO/TS 15066 SSM; such
    contacts are counted in the outcome's ``worker_contacts_at_rest``."""
    SAFETY_STOP = "safety_stop"
    """The robot moved while the worker was inside the referee's protective separation distance (ISO/TS 15066 SSM,
    ``sim.referee``), measured on the robot and what it holds."""
    SKILL_FAILURE = "skill_failure"
    """A robot skill reported FAILURE."""
    INCOMPLETE = "incomplete"
    """Evaluated before the task was finished (no failure so far)."""
    INTERRUPTED = "interrupted"
    """The run was stopped by the user (Ctrl-C or ``q``)."""
    DEADLOCK = "deadlock"
    """Stopped early: the robot executed no behaviour, the worker was waiting (or done) and the true semantic graph
    did not change for the run's idle limit (``wrc run --idle-stop``, an experiment's ``limits.idle_stop``)."""


@dataclass(frozen=True)
class Outcome:
    """The result of an episode; ``reason`` is a :class:`Reason` or a task's own (``box_dropped``); ``details`` is
    JSON-ready."""

    success: bool
    reason: Reason | str
    t: float
    details: dict[str, Any] = field(default_factory=dict)

    def record_fields(self) -> dict[str, Any]:
        """Fields of the recording's ``outcome`` record."""
        return {"success": self.success, "reason": self.reason.value if isinstance(self.reason, Reason) else self.reason, **self.details}
