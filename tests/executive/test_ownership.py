"""The ownership state machine: every legal transition (its next state, owner and event), every illegal one (an
error naming the state and the transition), and when the owner is abandoned."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from executive.decision import Decision
from executive.ownership import TRANSITIONS, Activity, IllegalTransition, Ownership, Transition, abandon_reason
from executive.runlog import EventName

Event = tuple[EventName, "str | None", str]


def machine() -> tuple[Ownership, list[Event]]:
    events: list[Event] = []
    return Ownership(lambda kind, behaviour, detail: events.append((kind, behaviour, detail))), events


def in_state(state: Activity, behaviour: str = "grasp") -> tuple[Ownership, list[Event]]:
    """An ownership in ``state`` (owned by ``behaviour`` unless IDLE), reached through legal transitions; the
    events of getting there are dropped."""
    own, events = machine()
    if state is not Activity.IDLE:
        own.start(behaviour)
    if state is Activity.HALTED:
        own.halt(behaviour, "separation false")
    events.clear()
    return own, events


def do(own: Ownership, transition: Transition, behaviour: str, detail: str = "why") -> None:
    calls: dict[Transition, Callable[[], None]] = {
        Transition.START: lambda: own.start(behaviour),
        Transition.HALT: lambda: own.halt(behaviour, detail),
        Transition.RESUME: lambda: own.resume(behaviour),
        Transition.SUCCEED: lambda: own.succeed(behaviour, detail),
        Transition.FAIL: lambda: own.fail(behaviour, detail),
        Transition.ABANDON: lambda: own.abandon(behaviour, detail),
    }
    calls[transition]()


LEGAL = [
    # state, transition -> next state, owner after, event, detail in the event
    (Activity.IDLE, Transition.START, Activity.RUNNING, "grasp", EventName.SKILL_STARTED, ""),
    (Activity.RUNNING, Transition.HALT, Activity.HALTED, "grasp", EventName.GUARD_FALSE, "why"),
    (Activity.HALTED, Transition.RESUME, Activity.RUNNING, "grasp", EventName.SKILL_RESUMED, ""),
    (Activity.RUNNING, Transition.SUCCEED, Activity.IDLE, None, EventName.SKILL_SUCCEEDED, "why"),
    (Activity.RUNNING, Transition.FAIL, Activity.IDLE, None, EventName.SKILL_FAILED, "why"),
    (Activity.RUNNING, Transition.ABANDON, Activity.IDLE, None, EventName.SKILL_ABANDONED, "why"),
    (Activity.HALTED, Transition.ABANDON, Activity.IDLE, None, EventName.SKILL_ABANDONED, "why"),
]


def test_the_table_is_the_legal_transitions() -> None:
    assert {(s, t): (n, e) for s, t, n, _o, e, _d in LEGAL} == dict(TRANSITIONS)


@pytest.mark.parametrize(("state", "transition", "after", "owner", "event", "detail"), LEGAL,
                         ids=[f"{s.value}-{t.value}" for s, t, *_ in LEGAL])
def test_a_legal_transition_moves_and_emits_its_event(state: Activity, transition: Transition, after: Activity,
                                                       owner: str | None, event: EventName, detail: str) -> None:
    own, events = in_state(state)
    do(own, transition, "grasp")
    assert own.activity is after
    assert own.active == owner
    assert own.halted("grasp") is (after is Activity.HALTED)
    assert events == [(event, "grasp", detail)]
    assert own.last == "grasp"  # started (or resumed) last, and remembered after it ends


ILLEGAL = [(s, t) for s in Activity for t in Transition if (s, t) not in TRANSITIONS]


@pytest.mark.parametrize(("state", "transition"), ILLEGAL, ids=[f"{s.value}-{t.value}" for s, t in ILLEGAL])
def test_an_illegal_transition_raises_naming_the_state_and_the_transition(state: Activity,
                                                                           transition: Transition) -> None:
    own, events = in_state(state)
    with pytest.raises(IllegalTransition) as err:
        do(own, transition, "grasp")
    message = str(err.value)
    assert f"cannot {transition.value} 'grasp' in state {state.value}" in message
    allowed = [t.value for (s, t) in TRANSITIONS if s is state]
    assert f"expected one of: {', '.join(allowed)}" in message
    assert own.activity is state and events == []  # nothing changed, nothing emitted


@pytest.mark.parametrize(("state", "transition"), [
    (Activity.RUNNING, Transition.HALT), (Activity.RUNNING, Transition.SUCCEED), (Activity.RUNNING, Transition.FAIL),
    (Activity.RUNNING, Transition.ABANDON), (Activity.HALTED, Transition.RESUME), (Activity.HALTED, Transition.ABANDON),
])
def test_only_the_owner_moves(state: Activity, transition: Transition) -> None:
    own, events = in_state(state, "grasp")
    with pytest.raises(IllegalTransition, match=rf"cannot {transition.value} 'release' in state {state.value}: "
                                                r"'grasp' owns the robot"):
        do(own, transition, "release")
    assert own.active == "grasp" and own.activity is state and events == []


def test_a_halted_behaviour_resumes_and_runs_to_its_end() -> None:
    own, events = machine()
    own.start("position")
    own.halt("position", "separation false")
    own.resume("position")
    own.succeed("position", "done")
    own.start("grasp")
    assert [e[0] for e in events] == [EventName.SKILL_STARTED, EventName.GUARD_FALSE, EventName.SKILL_RESUMED,
                                      EventName.SKILL_SUCCEEDED, EventName.SKILL_STARTED]
    assert (own.active, own.activity, own.last) == ("grasp", Activity.RUNNING, "grasp")


def decision(behaviour: str, reached: tuple[str, ...] = ()) -> Decision:
    return Decision(t=0.0, static=(), dynamic=(), behaviour=behaviour, transitions=(), reasons={}, bindings={},
                    reached=frozenset(reached))


@pytest.mark.parametrize(("state", "chosen", "fault", "why"), [
    (Activity.IDLE, None, "lost grip", ""),  # nobody to abandon
    (Activity.RUNNING, decision("release"), None, ""),  # a running behaviour runs on whatever is decided
    (Activity.RUNNING, decision("grasp"), "lost grip", "lost grip"),  # a fault stops it
    (Activity.HALTED, decision("grasp"), "lost grip", "lost grip"),
    (Activity.HALTED, decision("grasp"), None, ""),  # still selected: it resumes
    (Activity.HALTED, decision("wait", reached=("grasp",)), None, ""),  # its own progress: it resumes
    (Activity.HALTED, decision("release"), None, "halted, and the decision is now release"),
    (Activity.HALTED, None, None, "halted, and the decision is now none"),
], ids=["idle", "running", "running-fault", "halted-fault", "halted-selected", "halted-reached", "halted-left",
        "halted-no-decision"])
def test_when_the_owner_is_abandoned(state: Activity, chosen: Decision | None, fault: str | None, why: str) -> None:
    own, events = in_state(state, "grasp")
    assert abandon_reason(own, chosen, fault) == why
    assert own.activity is state and events == []  # it only reads
