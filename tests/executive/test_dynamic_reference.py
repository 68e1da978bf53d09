"""Dynamic matching decides as the plain rule: the decision maker looks only at the previous static matches that can
lead to a state (the state itself, or the source of a transition into it) and fits the previous observation with
one set comparison per state and binding; the plain rule (:func:`tests.matching_reference.plain_dynamic_reason`)
tries every previous match, on pair labels. On streams that go back and forth (rollbacks), with entities leaving
and re-entering the view (changes not observed, entities back in view) and with observations repeated, the
decisions are the same: candidates, bindings, behaviours, notes, and every rejection's reason."""

from __future__ import annotations

import random

import pytest

from executive.decision import Decision, DecisionMaker
from executive.esec import ESECModel
from executive.learning import learn_model
from executive.matching import StaticResult
from executive.observability import Observability, PerceptibleRule
from executive.observation import Observation
from executive.recording import read_recording
from executive.world import Vocabulary
from tests.demo_builder import write_demo
from tests.executive.test_matching_reference import random_case
from tests.matching_reference import plain_dynamic_reason

PANEL_PERCEPTION = Observability((PerceptibleRule("contact"), PerceptibleRule("attached", ("robot", "panel"))))


class PlainDynamic(DecisionMaker):
    """The decision maker with dynamic matching as the plain rule."""

    def _dynamic_reason(self, sid: str, res: StaticResult, obs: Observation,
                        first: frozenset[str] = frozenset()) -> tuple[str | None, str]:
        assert self._prev_obs is not None
        return plain_dynamic_reason(self.model, self.observability, self._prev_obs, self._prev_static, sid,
                                    res.binding, obs, first)


def answers(decision: Decision) -> tuple[object, ...]:
    return (decision.t, decision.static, decision.dynamic, decision.behaviour, decision.transitions,
            dict(decision.reasons), {s: dict(b) for s, b in decision.bindings.items()}, decision.note,
            decision.keyframe, decision.reached)


def decide_both(model: ESECModel, perception: Observability, stream: list[Observation],
                last: list[str | None] | None = None) -> list[tuple[object, ...]]:
    """The decisions along ``stream`` (asserted the same for both decision makers)."""
    fast, plain = DecisionMaker(model, perception), PlainDynamic(model, perception)
    out = []
    for k, obs in enumerate(stream):
        behaviour = None if last is None else last[k]
        mine, rule = answers(fast.decide(obs, behaviour)), answers(plain.decide(obs, behaviour))
        assert mine == rule, f"observation {k} (t={obs.t})"
        out.append(mine)
    return out


@pytest.fixture(scope="module")
def panel_demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[ESECModel, Vocabulary, list[Observation]]:
    path = write_demo(tmp_path_factory.mktemp("demo") / "demo.jsonl")
    rec = read_recording(path)
    model, _ = learn_model(rec)
    vocab = rec.header.vocabulary
    frames = [Observation.build(f.t, f.relations, vocab, PANEL_PERCEPTION) for f in rec.frames]
    return model, vocab, frames


def wandering(frames: list[Observation], vocab: Vocabulary, seed: int) -> list[Observation]:
    """The demonstration's frames back and forth, now and then with some entities out of view."""
    rng = random.Random(seed)
    out, k = [], 0
    for n in range(80):
        k = max(0, min(len(frames) - 1, k + rng.choice([-3, -1, 0, 1, 1, 2, 3])))
        obs = frames[k]
        if rng.random() < 0.3:
            entities = sorted(obs.graph.entities)
            view = rng.sample(entities, rng.randint(len(entities) // 2, len(entities)))
            obs = Observation.build(obs.t, obs.graph.relations, vocab, PANEL_PERCEPTION, observed=view)
        out.append(Observation(0.5 * n, obs.graph, obs.types, obs.categories, obs.population))
    return out


def test_the_demonstration_replayed_decides_as_the_plain_rule(
        panel_demo: tuple[ESECModel, Vocabulary, list[Observation]]) -> None:
    model, _, frames = panel_demo
    decide_both(model, PANEL_PERCEPTION, frames)


@pytest.mark.parametrize("seed", range(30))
def test_a_wandering_panel_stream_decides_as_the_plain_rule(
        panel_demo: tuple[ESECModel, Vocabulary, list[Observation]], seed: int) -> None:
    model, vocab, frames = panel_demo
    stream = wandering(frames, vocab, seed)
    rng = random.Random(seed)
    last = [rng.choice([None, "", "grasp", "position", "release", "reposition"]) for _ in stream]
    decide_both(model, PANEL_PERCEPTION, stream, last)


def random_stream(seed: int) -> tuple[ESECModel, Observability, list[Observation]]:
    """A random case's observations in a random order, repeats included."""
    model, _, observations, perception = random_case(seed)
    rng = random.Random(seed)
    stream = [rng.choice(observations) for _ in range(12)]
    return model, perception, [Observation(float(k), o.graph, o.types, o.categories, o.population)
                               for k, o in enumerate(stream)]


@pytest.mark.parametrize("seed", range(100))
def test_random_streams_decide_as_the_plain_rule(seed: int) -> None:
    decide_both(*random_stream(seed))


def test_the_streams_exercise_every_dynamic_outcome(
        panel_demo: tuple[ESECModel, Vocabulary, list[Observation]]) -> None:
    """Not vacuous: the streams reach every kind of dynamic rejection, rollbacks and entities back in view."""
    model, vocab, frames = panel_demo
    kinds = {"dynamic: observed change differs": 0, "dynamic: the change from": 0, "dynamic: no transition": 0,
             "rollback": 0, "back in view": 0}
    cases = [(model, PANEL_PERCEPTION, wandering(frames, vocab, seed)) for seed in range(30)]
    for model, perception, stream in cases + [random_stream(seed) for seed in range(100)]:
        decisions = decide_both(model, perception, stream)
        keyframes = [k for k, d in enumerate(decisions) if d[8]]
        for i, k in enumerate(keyframes):
            for reason in decisions[k][5].values():
                for kind in kinds:
                    kinds[kind] += reason.startswith(kind)
            obs, dynamic = stream[k], decisions[k][2]
            if i >= 2 and dynamic and obs.key() == stream[keyframes[i - 2]].key():
                kinds["rollback"] += 1
            if i >= 1 and dynamic and not obs.graph.entities <= stream[keyframes[i - 1]].graph.entities:
                kinds["back in view"] += 1
    assert all(kinds.values()), kinds
