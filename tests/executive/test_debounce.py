"""HeldFor: a condition seen to hold at given times, with breaks, and whether it has held long enough each time."""

from __future__ import annotations

import pytest

from executive.debounce import HeldFor


@pytest.mark.parametrize(("delay", "sightings", "expected"), [
    # (time, holds?) per sighting -> held() at each sighting that holds (None where it is broken)
    (0.5, [(0.0, True), (0.25, True), (0.5, True), (0.75, True)], [False, False, True, True]),
    (0.5, [(0.0, True), (0.4, False), (0.6, True), (1.0, True), (1.1, True)], [False, None, False, False, True]),
    (0.0, [(1.0, True), (1.1, False), (1.2, True)], [True, None, True]),
], ids=["holds-on", "a-break-restarts-the-clock", "no-delay"])
def test_held_for(delay: float, sightings: list[tuple[float, bool]], expected: list[bool | None]) -> None:
    timer = HeldFor(delay)
    got: list[bool | None] = []
    for t, holds in sightings:
        if holds:
            got.append(timer.held(t))
        else:
            timer.broken()
            got.append(None)
    assert got == expected


def test_the_clock_starts_at_the_first_sighting_after_a_break() -> None:
    timer = HeldFor(1.0)
    assert timer.since is None
    timer.held(2.0)
    timer.held(2.5)
    assert timer.since == 2.0
    timer.broken()
    assert timer.since is None


def test_a_negative_delay_is_refused() -> None:
    with pytest.raises(ValueError, match=r"a resume delay is a duration in seconds >= 0, got -0.1"):
        HeldFor(-0.1)
