"""Waiting before resuming: whether a condition has held, without a break, for long enough.

A robot stopped for a person resumes only once what stopped it has been clear for a while, so it does not chatter
at the border of a guard. The guard decorator (a halted behaviour, ``resume_delay``) and the safety layer (a held
skill, ``resume_after``) both wait with a :class:`HeldFor`.
"""

from __future__ import annotations

__all__ = ["HeldFor"]


class HeldFor:
    """Whether a condition has held for ``delay`` seconds: :meth:`held` each time it is seen to hold, :meth:`broken`
    each time it is seen not to. The first sighting after a break starts the clock."""

    def __init__(self, delay: float) -> None:
        if delay < 0:
            raise ValueError(f"a resume delay is a duration in seconds >= 0, got {delay}")
        self.delay = delay
        self._since: float | None = None

    @property
    def since(self) -> float | None:
        """When the condition was first seen to hold since the last break (None: not seen since)."""
        return self._since

    def held(self, now: float) -> bool:
        """The condition holds at ``now``: whether it has held for ``delay`` seconds (the first sighting starts
        the clock, so with a delay of 0 it has)."""
        if self._since is None:
            self._since = now
        return now - self._since >= self.delay

    def broken(self) -> None:
        """The condition does not hold (or the wait is over): the next sighting starts the clock again."""
        self._since = None
