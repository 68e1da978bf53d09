"""The attempts of behaviours at their goals: counting failures in a row, the retry delay, giving up, the labels,
and what a context's reset keeps (the tree's use of them: ``tests/executive/test_compiler.py``)."""
from __future__ import annotations

import math

import pytest

from executive.attempts import Attempts, GaveUp, attempt_label, behaviour_goal, resolve_goal
from executive.context import ExecutiveContext
from executive.esec import SkillCall


@pytest.mark.parametrize("limit, delay, message", [
    (0, 1.0, "max attempts must be an integer >= 1, got 0"),
    (True, 1.0, "max attempts must be an integer >= 1, got True"),
    (2.5, 1.0, "max attempts must be an integer >= 1, got 2.5"),
    (3, -1.0, "retry delay must be >= 0 s, got -1.0"),
    (3, math.nan, "retry delay must be >= 0 s, got nan"),
])
def test_bad_limits_name_the_value(limit: object, delay: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Attempts(limit, delay)  # type: ignore[arg-type]


@pytest.mark.parametrize("goal, label", [({}, "grasp()"), ({"slot": 0}, "grasp(slot=0)"),
                                         ({"slot": 1, "place": "wall_1"}, "grasp(place=wall_1, slot=1)")])
def test_an_attempt_is_labelled_by_its_behaviour_and_goal(goal: dict[str, object], label: str) -> None:
    assert attempt_label("grasp", goal) == label


def test_the_goal_takes_the_monitored_variables_now() -> None:
    calls = [SkillCall("chassis_to_location", {"location": "wall_{slot}"}), SkillCall("position", {"slot": 0})]
    assert behaviour_goal(calls, {"slot": 2}) == {"location": "wall_2", "slot": 2}
    with pytest.raises(ValueError, match="names monitored variable 'slot', which is not monitored; known: other"):
        resolve_goal(calls[0], {"other": 1})
    assert behaviour_goal(calls, {}) == {"location": "wall_{slot}", "slot": 0}  # unresolved: as learned


def test_failures_in_a_row_give_up_at_the_limit_and_a_success_forgets_them() -> None:
    a = Attempts(3, 1.0)
    # failure 1 at t=10: retry from t=11; failure 2; success; failures 1, 2, 3 again: given up at the third.
    assert a.failed("p", {"slot": 0}, "no", 10.0) is None
    assert (a.may_retry("p", 10.9), a.may_retry("p", 11.0), a.retry_at("p")) == (False, True, 11.0)
    a.started("p")
    assert a.retry_at("p") is None and not a.may_retry("p", 20.0)
    assert a.failed("p", {"slot": 0}, "no", 11.0) is None and a.failures("p", {"slot": 0}) == 2
    a.succeeded("p", {"slot": 0})
    assert a.failures("p", {"slot": 0}) == 0 and a.retry_at("p") is None
    assert [a.failed("p", {"slot": 0}, f"no {i}", 12.0 + i) for i in range(2)] == [None, None]
    gave_up = a.failed("p", {"slot": 0}, "no 2", 14.0)
    assert gave_up == GaveUp("p", {"slot": 0}, 3, "no 2") == a.given_up("p", {"slot": 0})
    assert gave_up.note == "gave up on p(slot=0) after 3 failed attempts: no 2"
    # Another goal of the same behaviour is not given up, and may start from the retry delay on.
    assert a.given_up("p", {"slot": 1}) is None and a.retry_at("p") == 15.0
    assert GaveUp("p", {}, 1, "x").note == "gave up on p() after 1 failed attempt: x"


def test_a_reset_context_forgets_the_attempts_and_keeps_their_limits() -> None:
    ctx = ExecutiveContext(attempts=Attempts(5, 2.0))
    ctx.attempts.failed("grasp", {}, "no", 1.0)
    ctx.reset()
    assert ctx.attempts == Attempts(5, 2.0)
    assert ctx.attempts.failures("grasp", {}) == 0 and ctx.attempts.retry_at("grasp") is None
