"""executive.debounce: a condition counts once it has held, without a break (or a change of value), long enough."""

from __future__ import annotations

import pytest

from executive.debounce import Debounce

# Each case: (seconds, at_once, ticks as (time, holds, value)), and the answer expected at every tick.
CASES = [
    # holds from t=0: true from t=0.5 on
    (0.5, True, [(0.0, True, None), (0.25, True, None), (0.5, True, None), (0.75, True, None)],
     [False, False, True, True]),
    # a break resets the count: held again from t=0.5, true at t=1.0
    (0.5, True, [(0.0, True, None), (0.25, False, None), (0.5, True, None), (0.75, True, None), (1.0, True, None)],
     [False, False, False, False, True]),
    # a change of value starts the count again
    (0.5, True, [(0.0, True, "a"), (0.5, True, "b"), (0.75, True, "b"), (1.0, True, "b")],
     [False, False, False, True]),
    # no delay, at once: true on the first tick that holds
    (0.0, True, [(0.0, False, None), (0.1, True, None), (0.2, True, None)], [False, True, True]),
    # no delay, not at once: the first tick that holds starts the count, the next answers
    (0.0, False, [(0.0, False, None), (0.1, True, None), (0.2, True, None)], [False, False, True]),
    # not at once with a delay: the same answers as at once (the first tick never reaches the delay)
    (0.5, False, [(0.0, True, None), (0.25, True, None), (0.5, True, None)], [False, False, True]),
]


@pytest.mark.parametrize(("seconds", "at_once", "ticks", "expected"), CASES)
def test_the_answer_at_every_tick(seconds: float, at_once: bool, ticks: list[tuple[float, bool, object]],
                                  expected: list[bool]) -> None:
    debounce = Debounce(seconds, at_once=at_once)
    answers = [debounce.update(holds, t, value) for t, holds, value in ticks]
    assert answers == expected
    last_t = ticks[-1][0]
    assert debounce.held(last_t) is expected[-1]


def test_held_for_reset_and_a_delay_given_per_call() -> None:
    debounce = Debounce(10.0)
    assert debounce.held_for(3.0) == 0.0 and debounce.since is None
    assert not debounce.update(True, 1.0)
    assert debounce.held_for(3.0) == 2.0
    assert debounce.update(True, 3.0, seconds=2.0)  # this call's delay, not the debounce's
    assert not debounce.update(True, 3.0)
    debounce.reset()
    assert debounce.since is None and debounce.held_for(5.0) == 0.0 and not debounce.held(5.0)
    assert not debounce.update(True, 5.0, seconds=2.0)  # the reset started the count again
