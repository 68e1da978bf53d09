"""Debouncing: whether a condition has held, without a break, for long enough.

A :class:`Debounce` is told at every tick whether its condition holds (and, optionally, the value the condition is
about: a change of value starts the count again), and answers whether it has held for at least ``seconds``::

    resume = Debounce(0.5)
    if resume.update(guards_hold, now):     # true once the guards have held for 0.5 s without a break
        ...

A tick where the condition does not hold resets it; the first tick where it holds again starts the count at that
tick's time. ``at_once`` says whether that first tick already counts when ``seconds`` is 0 or less (true: it fires
at once; false: it fires on the next tick that holds, the count having started). The times are whatever clock the
caller ticks with (simulated seconds, observation times).
"""

from __future__ import annotations

from collections.abc import Hashable

_UNSET = object()


class Debounce:
    """A condition's time held without a break, against ``seconds`` (see the module's docstring).

    Args:
        seconds: How long the condition must hold.
        at_once: With ``seconds <= 0``, whether the tick that starts the count already answers true.
    """

    def __init__(self, seconds: float = 0.0, *, at_once: bool = True) -> None:
        self.seconds = seconds
        self.at_once = at_once
        self.since: float | None = None
        """When the condition started to hold (with the current value); ``None`` while it does not."""
        self._value: object = _UNSET

    def update(self, holds: bool, now: float, value: Hashable = None, *, seconds: float | None = None) -> bool:
        """Whether the condition, holding (``holds``) at ``now`` about ``value``, has held for at least ``seconds``
        (this call's, else the debounce's) without a break and without a change of ``value``."""
        if not holds:
            self.since = None
            return False
        if self.since is None or value != self._value:
            self.since, self._value = now, value
            if not self.at_once:
                return False
        return now - self.since >= (self.seconds if seconds is None else seconds)

    def held(self, now: float) -> bool:
        """Whether the condition, as last updated, has held for at least ``seconds`` at ``now``."""
        return self.since is not None and now - self.since >= self.seconds

    def reset(self) -> None:
        """Forget the count (the condition is taken not to hold)."""
        self.since = None

    def held_for(self, now: float) -> float:
        """Seconds the condition has held at ``now`` (0 while it does not)."""
        return 0.0 if self.since is None else now - self.since
