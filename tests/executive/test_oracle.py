"""The oracle beside the executive: counts on constructed observation streams, then inside a runtime.

Each stream gives, per tick, what the executive perceives (a contact-only camera, sometimes part of the scene) and
the truth (every entity, every relation); the executive's decision maker decides on the first, the oracle's own on
the second, and the counts say where they differ.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pytest

from executive.compiler import compile_tree, guard_schema
from executive.context import ExecutiveContext
from executive.decision import WAIT, DecisionMaker
from executive.esec import ESECModel, Provenance, SkillCall, Transition
from executive.guards import load_guards
from executive.learning import learn_model
from executive.observability import Observability
from executive.observation import Observation
from executive.oracle import BehaviourGuards, Oracle, merge_summaries, summary_line
from executive.recording import read_recording
from executive.runtime import Runtime, RunLogWriter
from executive.world import Relation, Vocabulary
from tests.demo_builder import write_demo
from tests.executive.test_compiler import GUARDS, PERCEPTION, SKILLS, FakeSkill, FakeWorld
from tests.box_models import CONTACT_ONLY, VOCAB, figure4_model

EVERYTHING = Observability.everything(["contact", "holding"])
ALL = ["worker", "robot", "box", "shelf"]
PERIOD = 0.5
"""Seconds between the ticks of a stream."""


def model() -> ESECModel:
    """The paper's Figure 4 (place, pick; the worker hands the box over) and a hand-over where the robot takes
    the box while the worker holds it at the robot (s6 -> s8, take) or the worker, seen to act there within 0.6 s,
    adjusts their grip (s6 -> s7; to a contact-only camera s6 and s7 look the same)."""
    prov = Provenance("demo", 0.0)
    return figure4_model(
        "oracle", "demo",
        {"s6": [("contact", "box", "robot"), ("contact", "box", "worker"), ("holding", "worker", "box")],
         "s7": [("contact", "box", "robot"), ("contact", "box", "worker")],
         "s8": [("contact", "box", "robot"), ("holding", "robot", "box"), ("contact", "robot", "shelf")]},
        [Transition("t4", "s6", "s7", (), None, prov, (prov,), (1.0,)),
         Transition("t5", "s7", "s6", (), None, prov, (prov,), (0.6,)),
         Transition("t6", "s6", "s8", (SkillCall("take"),), None, prov, (prov,), (0.4,))],
        {"worker_robot_distance": "m"})


def seen(t: float, relations: Iterable[Relation], observed: Iterable[str] = ALL) -> Observation:
    """What the executive's contact-only camera shows."""
    return Observation.build(t, relations, VOCAB, CONTACT_ONLY, observed=list(observed))


def truth(t: float, relations: Iterable[Relation]) -> Observation:
    """The ground truth: every entity, every relation."""
    return Observation.build(t, relations, VOCAB, EVERYTHING, observed=ALL)


def oracle_for(m: ESECModel, *, releasing: Iterable[str] = (), guards: Any = None,
               behaviour_guards: Mapping[str, BehaviourGuards] | None = None) -> Oracle:
    return Oracle(DecisionMaker(m, EVERYTHING), None, guards, dict(behaviour_guards or {}), frozenset(releasing),
                  tick_period=PERIOD)


def run_stream(oracle: Oracle, m: ESECModel, seen_rel: list[Relation], true_rel: list[Relation], ticks: int, *,
               observed: Iterable[str] = ALL, start_at_first_action: bool = False,
               variables: Mapping[str, float] | None = None) -> tuple[list[str], list[str], dict[str, Any]]:
    """``ticks`` ticks of one unchanging scene; returns the executive's and the oracle's decisions and the summary.
    ``start_at_first_action``: the tree starts the executive's first decided behaviour (a ``skill_started`` event
    on that tick)."""
    executive = DecisionMaker(m, CONTACT_ONLY)
    ctx = ExecutiveContext(variables=dict(variables or {}))
    ours, theirs = [], []
    for i in range(ticks):
        t = i * PERIOD
        ctx.observation = seen(t, seen_rel, observed)
        ctx.decision = executive.decide(ctx.observation, None)
        if start_at_first_action and ctx.decision.behaviour != WAIT and not ctx.events:
            ctx.ownership.start(ctx.decision.behaviour)  # emits skill_started
        oracle.tick(ctx, truth(t, true_rel), None)
        ours.append(ctx.decision.behaviour)
        theirs.append(oracle.decision.behaviour if oracle.decision else "")
    return ours, theirs, oracle.summary()


HANDOVER_SEEN = [("contact", "box", "robot"), ("contact", "box", "worker")]
WORKER_HOLDS = HANDOVER_SEEN + [("holding", "worker", "box")]


# Stream, 9 ticks 0.5 s apart (0.0 .. 4.0 s), per case: what the executive and the oracle decide at each tick.
CASES = {
    # The box on the shelf; the executive's camera sees only the shelf: every state fits, it waits; the oracle
    # sees the box on the shelf and nothing holding it (s5) and picks, every tick.
    "executive misses the box": dict(
        seen=[("contact", "box", "shelf")], observed=["shelf"], true=[("contact", "box", "shelf")],
        ours=[WAIT] * 9, theirs=["pick"] * 9,
        counts=dict(agree=0, acted=0, started=0, releases=0, release_starts=0, waited=9, seconds=9 * PERIOD,
                    fired=0, onsets=0, agreed=0)),
    # The worker holds the box away from the robot: the camera sees the contact (s3 or s4: the worker acts), the
    # truth the holding (s3): both wait, every tick.
    "both wait": dict(
        seen=[("contact", "box", "worker")], observed=ALL,
        true=[("contact", "box", "worker"), ("holding", "worker", "box")],
        ours=[WAIT] * 9, theirs=[WAIT] * 9,
        counts=dict(agree=9, acted=0, started=0, releases=0, release_starts=0, waited=0, seconds=0.0,
                    fired=0, onsets=0, agreed=0)),
    # The hand-over: the camera cannot tell s6 (take) from s7 (the worker adjusts, 0.6 s in the demonstration,
    # patience 1.5 x 0.6 + 2 = 2.9 s): it waits until s7 is stale, then takes because of patience (t = 3.0, 3.5,
    # 4.0). The truth shows the worker holding the box at the robot (s6): the oracle takes at once, and agrees
    # with the patience rule's decision.
    "patience, the oracle agrees": dict(
        seen=HANDOVER_SEEN, observed=ALL, true=WORKER_HOLDS,
        ours=[WAIT] * 6 + ["take"] * 3, theirs=["take"] * 9,
        counts=dict(agree=3, acted=0, started=0, releases=0, release_starts=0, waited=6, seconds=6 * PERIOD,
                    fired=3, onsets=1, agreed=3)),
    # The same view, but the worker is only touching the box at the robot, not holding it (s7, the worker acts):
    # the oracle waits; the executive's patience takes the box where the oracle would not.
    "patience, the oracle waits": dict(
        seen=HANDOVER_SEEN, observed=ALL, true=HANDOVER_SEEN,
        ours=[WAIT] * 6 + ["take"] * 3, theirs=[WAIT] * 9,
        counts=dict(agree=6, acted=3, started=1, releases=0, release_starts=0, waited=0, seconds=0.0,
                    fired=3, onsets=1, agreed=0)),
}


def counts(summary: Mapping[str, Any]) -> dict[str, Any]:
    acted, releases = summary["acted_where_oracle_waits"], summary["releases_where_oracle_waits"]
    waited, patience = summary["waited_where_oracle_acts"], summary["patience"]
    return dict(agree=summary["agree"], acted=acted["ticks"], started=acted["started"], releases=releases["ticks"],
                release_starts=releases["started"], waited=waited["ticks"], seconds=waited["seconds"],
                fired=patience["fired"], onsets=patience["onsets"], agreed=patience["oracle_agreed"])


@pytest.mark.parametrize("case", list(CASES))
def test_the_counts_of_a_stream(case: str) -> None:
    spec = CASES[case]
    m = model()
    ours, theirs, summary = run_stream(oracle_for(m), m, spec["seen"], spec["true"], 9, observed=spec["observed"],
                                       start_at_first_action=True)
    assert ours == spec["ours"]
    assert theirs == spec["theirs"]
    assert summary["ticks"] == 9 and summary["episodes"] == 1
    assert counts(summary) == spec["counts"]
    assert summary["agree_rate"] == pytest.approx(spec["counts"]["agree"] / 9)


@pytest.mark.parametrize("releasing, expected", [((), (0, 0)), (("take",), (3, 1))])
def test_a_release_where_the_oracle_waits_is_counted_apart(releasing: tuple[str, ...],
                                                           expected: tuple[int, int]) -> None:
    m = model()
    *_, summary = run_stream(oracle_for(m, releasing=releasing), m, HANDOVER_SEEN, HANDOVER_SEEN, 9,
                             start_at_first_action=True)
    releases = summary["releases_where_oracle_waits"]
    assert (releases["ticks"], releases["started"]) == expected
    assert releases["episodes"] == int(expected[0] > 0)
    assert summary["acted_where_oracle_waits"]["by_behaviour"] == {"take": {"ticks": 3, "started": 1}}


@pytest.mark.parametrize("distance, held", [(2.0, True), (0.5, False)])
def test_an_occurrence_says_which_guards_held_at_the_start(tmp_path: Path, distance: float, held: bool) -> None:
    path = tmp_path / "guards.yaml"
    path.write_text("version: 1\nguards:\n  apart:\n    expr: worker_robot_distance >= 1.0 m\n"
                    "attach:\n  behaviours: {take: [apart]}\n", encoding="utf-8")
    m = model()
    guards = load_guards(path, guard_schema(m, SKILLS.names()))
    oracle = oracle_for(m, guards=guards, behaviour_guards={"take": BehaviourGuards(("apart",), {})})
    *_, summary = run_stream(oracle, m, HANDOVER_SEEN, HANDOVER_SEEN, 9, start_at_first_action=True,
                             variables={"worker_robot_distance": distance})
    (occurrence,) = summary["acted_where_oracle_waits"]["occurrences"]
    assert occurrence == {"behaviour": "take", "t": 3.0, "until": 4.0, "ticks": 3, "started": True,
                          "guards": {"apart": held}, "guards_at": "start"}


def test_a_guard_of_other_transitions_does_not_count(tmp_path: Path) -> None:
    path = tmp_path / "guards.yaml"
    path.write_text("version: 1\nguards:\n  apart:\n    expr: worker_robot_distance >= 1.0 m\n", encoding="utf-8")
    m = model()
    oracle = oracle_for(m, guards=load_guards(path, guard_schema(m, SKILLS.names())),
                        behaviour_guards={"take": BehaviourGuards(("apart",), {"apart": frozenset({"t9"})})})
    *_, summary = run_stream(oracle, m, HANDOVER_SEEN, HANDOVER_SEEN, 9, variables={"worker_robot_distance": 2.0})
    (occurrence,) = summary["acted_where_oracle_waits"]["occurrences"]
    assert occurrence["guards"] == {} and occurrence["guards_at"] == "first tick" and not occurrence["started"]


def test_the_oracle_changes_nothing_in_the_context() -> None:
    m = model()
    executive = DecisionMaker(m, CONTACT_ONLY)
    ctx = ExecutiveContext()
    ctx.observation = seen(0.0, [("contact", "box", "shelf")], ["shelf"])
    ctx.decision = executive.decide(ctx.observation, None)
    before = (ctx.decision, list(ctx.events), dict(ctx.guard_values), ctx.active, ctx.keyframe)
    record = oracle_for(m).tick(ctx, truth(0.0, [("contact", "box", "shelf")]), None)
    assert (ctx.decision, list(ctx.events), dict(ctx.guard_values), ctx.active, ctx.keyframe) == before
    assert record == {"decision": "pick", "dynamic": ["s5"], "agree": False}


@pytest.mark.parametrize("one_episode, episodes, acted_episodes", [(False, 2, 1), (True, 1, 1)])
def test_summaries_add_up(one_episode: bool, episodes: int, acted_episodes: int) -> None:
    m = model()
    *_, a = run_stream(oracle_for(m), m, HANDOVER_SEEN, WORKER_HOLDS, 9)
    *_, b = run_stream(oracle_for(m), m, HANDOVER_SEEN, HANDOVER_SEEN, 9)
    merged = merge_summaries([a, b], one_episode=one_episode)
    assert merged["episodes"] == episodes
    assert merged["ticks"] == 18 and merged["agree"] == 9
    assert merged["acted_where_oracle_waits"]["episodes"] == acted_episodes
    assert merged["waited_where_oracle_acts"] == {"ticks": 6, "seconds": 3.0, "by_behaviour": {"take": 6}}
    assert merged["patience"] == {"fired": 6, "onsets": 2, "oracle_agreed": 3}
    assert merge_summaries([merged])["ticks"] == 18  # a merge merges again
    assert "9/18 ticks agree (50.0%)" in summary_line(merged)


def test_a_summary_without_its_fields_is_named() -> None:
    with pytest.raises(ValueError, match="oracle summary 1: expected the fields of Oracle.summary"):
        merge_summaries([merge_summaries([]), {"ticks": 3}])


def test_the_tick_period_must_be_positive() -> None:
    with pytest.raises(ValueError, match="tick period must be positive seconds, got 0"):
        Oracle(DecisionMaker(model(), EVERYTHING), None, None, {}, frozenset(), tick_period=0)


# --------------------------------------------------------------------------- inside a runtime


class TruthWorld(FakeWorld):
    """A fake world that also has the ground truth (the oracle's)."""

    def __init__(self, vocabulary: Vocabulary) -> None:
        super().__init__(vocabulary)
        self.true: frozenset = frozenset()

    def truth(self) -> Observation:
        return Observation.build(self.time, self.true, self.vocabulary,
                                 Observability.everything(list(self.vocabulary.relation_kinds)),
                                 observed=list(self.vocabulary.entities))


@pytest.fixture(scope="module")
def panel(tmp_path_factory: pytest.TempPathFactory) -> tuple[ESECModel, Vocabulary]:
    rec = read_recording(write_demo(tmp_path_factory.mktemp("demo") / "demo.jsonl"))
    return learn_model(rec)[0], rec.header.vocabulary


@pytest.mark.parametrize("hidden, agree", [((), True), (("panel_0",), False)])
def test_a_runtime_logs_the_oracle_beside_every_tick(panel: tuple[ESECModel, Vocabulary],
                                                      hidden: tuple[str, ...], agree: bool) -> None:
    m, vocab = panel
    compiled = compile_tree(m, load_guards(GUARDS, guard_schema(m, SKILLS.names())), PERCEPTION, skills=SKILLS)
    world = TruthWorld(vocab)
    grasp = next(t.source for t in m.robot_transitions if t.behaviour == "grasp")
    world.true = m.states[grasp].graph.relations
    # The camera sees the grasp state, or all of it but the panel (then no state explains the robot: wait).
    world.show(world.true, observed=[e for e in vocab.entities if e not in hidden])
    records: list[Mapping[str, Any]] = []
    runtime = Runtime(compiled, world, tick_hz=30.0, log=RunLogWriter(None, sink=records.append), oracle=True,
                      skill_factory=lambda name, robot_model: FakeSkill(name, cycles=10_000))
    for _ in range(3):
        runtime.tick()
        for _ in range(runtime.steps_per_tick):
            runtime.driver.step()
            world.step()
    result = runtime.finish()
    ticks = [r for r in records if r["kind"] == "tick"]
    assert [r["oracle"]["decision"] for r in ticks] == ["grasp"] * 3
    assert [r["oracle"]["agree"] for r in ticks] == [agree] * 3
    assert [r["decision"] for r in ticks] == (["grasp"] * 3 if agree else [WAIT] * 3)
    (summary,) = [r for r in records if r["kind"] == "oracle"]
    assert result.oracle is not None and result.oracle["ticks"] == 3
    assert {k: v for k, v in summary.items() if k not in ("kind", "t")} == result.oracle
    assert result.oracle["waited_where_oracle_acts"]["ticks"] == (0 if agree else 3)
    assert result.oracle["waited_where_oracle_acts"]["seconds"] == pytest.approx(0.0 if agree else 3 * 8 / 240)
    assert records[-1]["kind"] == "outcome"


def test_a_runtime_without_the_truth_cannot_have_an_oracle(panel: tuple[ESECModel, Vocabulary]) -> None:
    m, vocab = panel
    compiled = compile_tree(m, load_guards(GUARDS, guard_schema(m, SKILLS.names())), PERCEPTION, skills=SKILLS)
    with pytest.raises(ValueError, match="FakeWorld has no truth"):
        Runtime(compiled, FakeWorld(vocab), oracle=True, skill_factory=lambda name, robot_model: FakeSkill(name))
