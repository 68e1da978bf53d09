"""The matcher (indexes, bit-set search, symmetry breaking) decides every state as the plain exhaustive searches do,
on small random models and observations: same candidates, same first binding; and every rejection has a reason. The
bench's baseline (a plain scan from the observation's side) gives the same candidates, and its bindings satisfy
the rule."""

from __future__ import annotations

import random

import pytest

from executive.esec import ESECModel, Provenance, State, Transition
from executive.matching import ENTITY_INDEX_FROM, StaticMatcher
from executive.observability import Observability, PerceptibleRule
from executive.observation import Observation
from executive.world import Category, Entity, SemanticGraph, Vocabulary
from tests.matching_reference import plain_scan, reference_match, satisfies_rule

PERCEPTIONS = {
    "contact only": Observability((PerceptibleRule("contact"),)),
    "everything": Observability((PerceptibleRule("contact"), PerceptibleRule("holding"))),
}


def random_case(seed: int) -> tuple[ESECModel, Vocabulary, list[Observation], Observability]:
    """A model of a few states over agents, two movable types and a static support, and observations of a scene
    with more movables than the model (some of them background), each a perturbed view of a state."""
    rng = random.Random(seed)
    perception = PERCEPTIONS[rng.choice(sorted(PERCEPTIONS))]
    model_ents = [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
                  Entity("table", Category.STATIC, "table")]
    model_ents += [Entity(f"box_{i}", Category.MOVABLE, "box") for i in range(rng.randint(1, 3))]
    model_ents += [Entity(f"peg_{i}", Category.MOVABLE, "peg") for i in range(rng.randint(1, 3))]
    kinds = {"contact": "spatial", "holding": "kinematic"}
    vocab = Vocabulary.build(model_ents, kinds)
    ids = [e.id for e in model_ents]
    prov = Provenance("random", 0.0)
    states: dict[str, State] = {}
    graphs = []
    for k in range(rng.randint(2, 6)):
        rels = set()
        for _ in range(rng.randint(0, 6)):
            a, b = rng.sample(ids, 2)
            holder = a in ("worker", "robot") and b != "table" and rng.random() < 0.4
            rels.add(vocab.relation("holding" if holder else "contact", a, b))
        graphs.append(SemanticGraph.of(rels))
        states[f"s{k}"] = State(f"s{k}", graphs[-1], None, prov)
    transitions = [Transition(f"t{k}", f"s{k}", f"s{k + 1}", (), None, prov) for k in range(len(states) - 1)]
    model = ESECModel("random", "t", "robot", vocab, {}, states, transitions, "s0", f"s{len(states) - 1}", "random")
    # The scene: the model's entities renamed, plus a few more of each movable type.
    scene_ents = [Entity(e.id.replace("_", "#"), e.category, e.type) for e in model_ents]
    scene_ents += [Entity(f"{t}#x{i}", Category.MOVABLE, t) for t in ("box", "peg") for i in range(rng.randint(0, 2))]
    scene = Vocabulary.build(scene_ents, kinds)
    scene_ids = [e.id for e in scene_ents]
    observations = []
    for n in range(4):
        base = rng.choice(graphs)
        rels = {(r, a.replace("_", "#"), b.replace("_", "#")) for r, a, b in base.relations}
        for _ in range(rng.randint(0, 2)):
            if rels and rng.random() < 0.5:
                rels.discard(rng.choice(sorted(rels)))
            else:
                a, b = rng.sample(scene_ids, 2)
                rels.add(scene.relation("contact", a, b))
        view = rng.sample(scene_ids, rng.randint(1, len(scene_ids)))
        observations.append(Observation.build(float(n), sorted(rels), scene, perception, observed=view))
    return model, scene, observations, perception


def with_population(obs: Observation, population: str) -> Observation:
    """``obs`` with the scene's counts as built ("scene"), absent ("none": as many as the model has), or two fewer of
    each type ("fewer")."""
    counts = {"scene": obs.population, "none": {},
              "fewer": {t: max(0, n - 2) for t, n in obs.population.items()}}[population]
    return Observation(obs.t, obs.graph, obs.types, obs.categories, dict(counts))


@pytest.mark.parametrize("population", ["scene", "none", "fewer"])
@pytest.mark.parametrize("entity_index_from", [0, ENTITY_INDEX_FROM], ids=["entity index", "default"])
@pytest.mark.parametrize("seed", range(200))
def test_the_matcher_decides_as_the_exhaustive_search(seed: int, entity_index_from: int, population: str) -> None:
    model, _, observations, perception = random_case(seed)
    matcher = StaticMatcher(model, perception, entity_index_from=entity_index_from)
    for obs in (with_population(o, population) for o in observations):
        results = matcher.match(obs)
        assert {r.state: (dict(r.binding) if r.matched else None) for r in results} == reference_match(
            model, perception, obs)
        assert all(r.reason for r in results if not r.matched)


@pytest.mark.parametrize("seed", range(60))
def test_the_baseline_finds_the_same_candidates(seed: int) -> None:
    model, _, observations, perception = random_case(seed)
    for obs in observations:
        rule = reference_match(model, perception, obs)
        plain = plain_scan(model, perception, obs)
        assert {s for s, b in plain.items() if b is not None} == {s for s, b in rule.items() if b is not None}
        for state, binding in plain.items():
            if binding is not None:
                assert satisfies_rule(model, perception, obs, state, binding)


@pytest.mark.parametrize("seed", range(20))
def test_the_rule_check_refutes_a_broken_binding(seed: int) -> None:
    model, _, observations, perception = random_case(seed)
    for obs in observations:
        for state, binding in reference_match(model, perception, obs).items():
            if binding:
                u = sorted(binding)[0]
                assert not satisfies_rule(model, perception, obs, state, {**binding, u: "nowhere"})


@pytest.mark.parametrize("seed", range(10))
def test_a_repeated_observation_is_answered_as_the_first_time(seed: int) -> None:
    model, _, observations, perception = random_case(seed)
    cached, fresh = StaticMatcher(model, perception), StaticMatcher(model, perception, cache_size=0)
    for obs in observations + observations:
        assert [(r.state, r.matched, dict(r.binding), r.reason) for r in cached.match(obs)] == [
            (r.state, r.matched, dict(r.binding), r.reason) for r in fresh.match(obs)]


@pytest.mark.parametrize("seed", range(20))
def test_the_static_matches_are_every_states_result(seed: int) -> None:
    """``matches`` (what a decision reads: the matched states, the others' reasons when read) and ``match`` (every
    state's result) say the same, the reason written once."""
    model, _, observations, perception = random_case(seed)
    matcher = StaticMatcher(model, perception)
    for obs in observations:
        found = matcher.matches(obs)
        results = matcher.match(obs)
        assert [r.state for r in results] == list(model.states)
        assert {r.state: dict(r.binding) for r in results if r.matched} == {
            s: dict(r.binding) for s, r in found.matched.items()}
        assert [r.state for r in results if not r.matched] == found.rejected()
        assert all(r.reason == found.reason(r.state) and r.reason for r in results if not r.matched)
