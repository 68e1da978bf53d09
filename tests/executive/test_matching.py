from pathlib import Path

import pytest

from executive import matching_explain
from executive.decision import WAIT, DecisionMaker
from executive.esec import ESECModel, Provenance, SkillCall, State, Transition
from executive.learning import learn_model
from executive.matching import StaticMatcher
from executive.observability import Observability, PerceptibleRule
from executive.observation import Observation
from executive.recording import read_recording
from executive.world import Category, Entity, SemanticGraph, Vocabulary
from tests.demo_builder import RELATIONS, write_demo
from tests.box_models import CONTACT_ONLY, VOCAB, box_model, figure4_model
from tests.matching_reference import reference_match

PANEL_PERCEPTION = Observability((PerceptibleRule("contact"), PerceptibleRule("attached", ("robot", "panel"))))

# --------------------------------------------------------------------------- the paper's Figure 4 case


def fig4_model() -> ESECModel:
    return figure4_model("fig4", "fig4")


def fig_obs(t: float, relations: list[tuple[str, str, str]]) -> Observation:
    return Observation.build(t, relations, VOCAB, CONTACT_ONLY, observed=["worker", "robot", "box", "shelf"])


def test_figure_4_dynamic_matching_leaves_s5() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    before = maker.decide(fig_obs(0.0, [("contact", "box", "worker"), ("holding", "worker", "box")]))
    assert set(before.static) == {"s3", "s4"}
    after = maker.decide(fig_obs(1.0, [("contact", "box", "shelf")]))
    assert set(after.static) == {"s2", "s5"}
    assert after.dynamic == ("s5",)
    assert "no transition from a previous candidate" in after.reasons["s2"]
    # s5 leads to the robot's pick: one candidate, one behaviour.
    assert after.behaviour == "pick"


def test_an_undetectable_relation_neither_confirms_nor_refutes() -> None:
    matcher = StaticMatcher(fig4_model(), CONTACT_ONLY)
    # holding is in R_u: s3 (with holding) and s4 (without) both match an observation showing only the contact.
    results = {r.state: r.matched for r in matcher.match(fig_obs(0.0, [("contact", "box", "worker")]))}
    assert results == {"s1": False, "s2": False, "s3": True, "s4": True, "s5": False}
    # With perfect perception the same observation refutes s3.
    perfect = StaticMatcher(fig4_model(), Observability.everything(["contact", "holding"]))
    results = {r.state: r.matched for r in perfect.match(fig_obs(0.0, [("contact", "box", "worker")]))}
    assert results["s3"] is False and results["s4"] is True


def test_a_perceptible_relation_expected_but_not_seen_refutes() -> None:
    matcher = StaticMatcher(fig4_model(), CONTACT_ONLY)
    (s4,) = [r for r in matcher.match(fig_obs(0.0, [])) if r.state == "s4"]
    assert not s4.matched and "contact(box, worker) expected but not observed" in s4.reason


def test_an_entity_out_of_view_is_unconstrained() -> None:
    matcher = StaticMatcher(fig4_model(), CONTACT_ONLY)
    obs = Observation.build(0.0, [], VOCAB, CONTACT_ONLY, observed=["shelf"])
    matched = {r.state for r in matcher.match(obs) if r.matched}
    # The box is out of view: its relations with the shelf can neither confirm nor refute a state.
    assert matched == {"s1", "s2", "s3", "s4", "s5"}
    in_view = Observation.build(0.0, [], VOCAB, CONTACT_ONLY, observed=["shelf", "box"])
    # With the box in view but touching nothing, states with the box on the shelf are refuted.
    assert {r.state for r in matcher.match(in_view) if r.matched} == {"s1", "s3", "s4"}


def test_ambiguity_between_behaviours_means_wait() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    # Box on the shelf, robot out of view: s2 (robot holds it: place) or s5 (pick).
    decision = maker.decide(fig_obs(0.0, [("contact", "box", "shelf")]))
    assert set(decision.dynamic) == {"s2", "s5"}
    assert decision.behaviour == WAIT and decision.is_wait
    assert "different behaviours" in decision.note


def test_no_match_means_wait_and_says_why() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    decision = maker.decide(fig_obs(0.0, [("contact", "robot", "shelf")]))
    assert decision.dynamic == () and decision.behaviour == WAIT
    assert set(decision.reasons) == {"s1", "s2", "s3", "s4", "s5"}


def test_a_state_where_only_the_worker_acts_conflicts_with_a_robot_behaviour() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    decision = maker.decide(fig_obs(0.0, [("contact", "box", "worker")]))
    assert set(decision.dynamic) == {"s3", "s4"} and decision.behaviour == WAIT


def test_when_dynamic_matching_filters_everything_the_next_key_frame_is_static() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    maker.decide(fig_obs(0.0, [("contact", "box", "worker")]))  # s3, s4
    jump = maker.decide(fig_obs(1.0, [("contact", "box", "robot")]))  # s1: no transition from s3/s4
    assert jump.static == ("s1",) and jump.dynamic == () and jump.behaviour == WAIT
    assert "filtered out every static match" in jump.note
    again = maker.decide(fig_obs(2.0, [("contact", "box", "robot"), ("contact", "robot", "shelf")]))
    assert again.dynamic == () or "skipped" in again.note
    recover = maker.decide(fig_obs(3.0, [("contact", "box", "robot")]))
    assert recover.dynamic == ("s1",) and recover.behaviour == "place"


def test_an_unchanged_observation_is_not_a_new_key_frame() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    first = maker.decide(fig_obs(0.0, [("contact", "box", "shelf")]))
    second = maker.decide(fig_obs(0.5, [("contact", "box", "shelf")]))
    assert first.keyframe and not second.keyframe
    assert second.dynamic == first.dynamic and second.t == 0.5


# --------------------------------------------------------------------------- typed binding, four panels

SCENE = Vocabulary.build(
    [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
     Entity("nail_gun", Category.MOVABLE, "nail_gun")]
    + [Entity(f"p{i}", Category.MOVABLE, "panel") for i in range(4)]
    + [Entity(f"n{i}", Category.MOVABLE, "nail") for i in range(16)]
    + [Entity(n, Category.STATIC, n) for n in ("table", "wall", "floor")]
    + [Entity("ladder", Category.MOVABLE, "ladder")],
    RELATIONS,
)


@pytest.fixture(scope="module")
def panel_model(tmp_path_factory: pytest.TempPathFactory) -> ESECModel:
    path = write_demo(tmp_path_factory.mktemp("demo") / "demo.jsonl")
    model, _ = learn_model(read_recording(path))
    return model


def installed(panel: str, first_nail: int) -> list[tuple[str, str, str]]:
    rels = [("contact", panel, "wall")]
    for n in range(first_nail, first_nail + 4):
        rels += [("fixed", f"n{n}", panel), ("fixed", f"n{n}", "wall"), ("contact", f"n{n}", panel)]
    return rels


BACKGROUND = [("contact", "floor", "table"), ("contact", "floor", "wall"), ("contact", "floor", "worker"),
              ("contact", "floor", "robot"), ("contact", "nail_gun", "table"), ("contact", "ladder", "wall")]


def scene_obs(t: float, relations: list[tuple[str, str, str]]) -> Observation:
    everything = [e for e in SCENE.entities if not e.startswith("n") or e == "nail_gun"]
    seen = {e for _, a, b in relations for e in (a, b)}
    return Observation.build(t, relations, SCENE, PANEL_PERCEPTION, observed=sorted(set(everything) | seen))


def robot_state(model: ESECModel, behaviour: str) -> str:
    return next(t.source for t in model.robot_transitions if t.behaviour == behaviour)


def test_four_panels_bind_the_learned_panel_to_the_one_at_the_cup(panel_model: ESECModel) -> None:
    rels = BACKGROUND + installed("p0", 0) + installed("p1", 4) + [
        ("contact", "p3", "table"),
        ("holding", "worker", "p2"), ("contact", "p2", "worker"), ("contact", "p2", "robot"),
    ]
    decision = DecisionMaker(panel_model, PANEL_PERCEPTION).decide(scene_obs(0.0, rels))
    grasp_state = robot_state(panel_model, "grasp")
    assert decision.dynamic == (grasp_state,)
    assert decision.behaviour == "grasp"
    assert decision.bindings[grasp_state]["panel_0"] == "p2"
    # The initial state (panel on the table) could bind panel_0 to p3, but the worker's contact with p2 would
    # then be unexplained.
    assert "explain" in decision.reasons[panel_model.initial]


def test_four_panels_release_binds_the_four_nails_of_the_held_panel(panel_model: ESECModel) -> None:
    rels = BACKGROUND + installed("p0", 0) + installed("p1", 4) + installed("p2", 8) + [
        ("contact", "p3", "table"), ("attached", "robot", "p2"), ("contact", "p2", "robot"),
        ("holding", "worker", "nail_gun"), ("contact", "nail_gun", "worker"),
    ]
    rels.remove(("contact", "nail_gun", "table"))
    decision = DecisionMaker(panel_model, PANEL_PERCEPTION).decide(scene_obs(0.0, rels))
    release_state = robot_state(panel_model, "release")
    assert decision.dynamic == (release_state,) and decision.behaviour == "release"
    binding = decision.bindings[release_state]
    assert binding["panel_0"] == "p2"
    assert sorted(binding[f"nail_{i}"] for i in range(4)) == ["n10", "n11", "n8", "n9"]


def test_two_of_four_nails_is_ambiguous_until_dynamic_matching_sees_them_all(panel_model: ESECModel) -> None:
    base = BACKGROUND + installed("p0", 0) + [("contact", "p1", "wall"), ("attached", "robot", "p1"),
                                               ("contact", "p1", "robot"), ("holding", "worker", "nail_gun"),
                                               ("contact", "nail_gun", "worker")]
    base.remove(("contact", "nail_gun", "table"))

    def nails(k: int) -> list[tuple[str, str, str]]:
        out = []
        for n in range(4, 4 + k):
            out += [("fixed", f"n{n}", "p1"), ("fixed", f"n{n}", "wall"), ("contact", f"n{n}", "p1")]
        return out

    maker = DecisionMaker(panel_model, PANEL_PERCEPTION)
    decisions = [maker.decide(scene_obs(float(k), base + nails(k))) for k in range(5)]
    assert [d.behaviour for d in decisions[:4]] == [WAIT] * 4
    assert decisions[4].behaviour == "release"


def test_an_entity_of_a_type_the_policy_never_saw_is_ignored(panel_model: ESECModel) -> None:
    rels = BACKGROUND + [("contact", "p0", "table"), ("holding", "worker", "p1"), ("contact", "p1", "worker"),
                         ("contact", "p1", "robot"), ("contact", "ladder", "worker")]
    decision = DecisionMaker(panel_model, PANEL_PERCEPTION).decide(scene_obs(0.0, rels))
    assert decision.behaviour == "grasp"


def test_binding_is_deterministic(panel_model: ESECModel) -> None:
    rels = BACKGROUND + [("contact", "p0", "table"), ("contact", "p1", "table"), ("contact", "p2", "table")]
    a = DecisionMaker(panel_model, PANEL_PERCEPTION).decide(scene_obs(0.0, rels))
    b = DecisionMaker(panel_model, PANEL_PERCEPTION).decide(scene_obs(0.0, list(reversed(rels))))
    assert a.bindings == b.bindings
    # The rule: candidates in sorted id order, the first consistent one wins.
    assert a.bindings[panel_model.initial]["panel_0"] == "p0"


def test_replaying_the_demonstration_decides_each_behaviour_at_its_state(tmp_path: Path) -> None:
    path = write_demo(tmp_path / "demo.jsonl")
    rec = read_recording(path)
    model, _ = learn_model(rec)
    maker = DecisionMaker(model, PANEL_PERCEPTION)
    decided = []
    for f in rec.frames:
        d = maker.decide(Observation.build(f.t, f.relations, rec.header.vocabulary, PANEL_PERCEPTION))
        if d.behaviour != WAIT and (not decided or decided[-1] != d.behaviour):
            decided.append(d.behaviour)
    assert decided == ["grasp", "position", "release", "reposition"]


def test_many_interchangeable_entities_are_matched_exactly(panel_model: ESECModel) -> None:
    rels = BACKGROUND + installed("p0", 0) + installed("p1", 4) + [
        ("contact", "p3", "table"), ("holding", "worker", "p2"), ("contact", "p2", "worker"),
        ("contact", "p2", "robot")]
    obs = scene_obs(0.0, rels)
    results = StaticMatcher(panel_model, PANEL_PERCEPTION).match(obs)
    # No search is cut short: every state is decided as the plain exhaustive search decides it.
    expected = reference_match(panel_model, PANEL_PERCEPTION, obs)
    assert {r.state: (dict(r.binding) if r.matched else None) for r in results} == expected
    assert all(r.reason for r in results if not r.matched)


def test_a_rejection_is_explained_when_the_explaining_search_runs_out_of_steps(
        panel_model: ESECModel, monkeypatch: pytest.MonkeyPatch) -> None:
    rels = BACKGROUND + installed("p0", 0) + [("contact", "p3", "table"), ("holding", "worker", "p2"),
                                              ("contact", "p2", "worker"), ("contact", "p2", "robot")]
    obs = scene_obs(0.0, rels)
    exact = {r.state: r.reason for r in StaticMatcher(panel_model, PANEL_PERCEPTION).match(obs)}
    monkeypatch.setattr(matching_explain, "EXPLAIN_BUDGET", 1)
    results = StaticMatcher(panel_model, PANEL_PERCEPTION).match(obs)
    # The same states are rejected, each still with a reason: the index's, or that the search stopped.
    assert {r.state for r in results if not r.matched} == {s for s, reason in exact.items() if reason}
    assert all(r.reason for r in results if not r.matched)
    assert any(r.reason != exact[r.state] for r in results if not r.matched)


# --------------------------------------------------------------------------- agents in every state, who acts


def test_an_agent_touching_nothing_is_still_in_the_state() -> None:
    # s5: the box on the shelf; the robot touches nothing there. Observed: the robot holds the box as well.
    matcher = StaticMatcher(fig4_model(), CONTACT_ONLY)
    obs = fig_obs(0.0, [("contact", "box", "shelf"), ("contact", "box", "robot")])
    result = {r.state: r for r in matcher.match(obs)}
    assert not result["s5"].matched
    assert "box" in result["s5"].reason and "robot" in result["s5"].reason
    # Without the robot's contact, s5 matches (and binds the robot, isolated, to the observed robot).
    plain = {r.state: r for r in matcher.match(fig_obs(0.0, [("contact", "box", "shelf")]))}
    assert plain["s5"].matched and plain["s5"].binding["robot"] == "robot"


def who_acts_model() -> ESECModel:
    """s0: the worker holds the box at the robot. The demonstrations saw the worker adjust their grip there within
    1 s (s0 -> s1, indistinguishable to a contact-only camera) and the robot take the box (s0 -> s2)."""
    g = {
        "s0": [("contact", "box", "robot"), ("contact", "box", "worker"), ("holding", "worker", "box")],
        "s1": [("contact", "box", "robot"), ("contact", "box", "worker")],
        "s2": [("contact", "box", "robot"), ("holding", "robot", "box")],
    }
    prov = Provenance("demo", 0.0)
    transitions = [
        Transition("t0", "s0", "s1", (), None, prov, (prov,), (1.0,)),
        Transition("t1", "s1", "s0", (), None, prov, (prov,), (0.6,)),
        Transition("t2", "s0", "s2", (SkillCall("take"),), None, prov, (prov,), (0.4,)),
    ]
    return box_model("who", g, transitions, "s0", "s2")


def test_a_worker_only_candidate_goes_stale_after_the_time_the_worker_took() -> None:
    model = who_acts_model()
    maker = DecisionMaker(model, CONTACT_ONLY)
    assert maker.patience == {"s1": pytest.approx(1.5 * 0.6 + 2.0)}
    seen = [("contact", "box", "robot"), ("contact", "box", "worker")]
    decisions = [maker.decide(fig_obs(t, seen)) for t in (0.0, 1.0, 2.0, 2.9, 3.0)]
    # s0 (robot takes) and s1 (worker acts) look the same: ambiguity means wait ...
    assert [d.dynamic for d in decisions] == [("s0", "s1")] * 5
    assert [d.behaviour for d in decisions] == [WAIT, WAIT, WAIT, WAIT, "take"]
    assert decisions[0].note == "candidates map to different behaviours"
    assert [d.keyframe for d in decisions] == [True, False, False, False, False]
    # ... until s1 has been a candidate for longer than the worker ever took there: it is set aside.
    assert "stale" in decisions[-1].reasons["s1"]
    assert decisions[-1].note.startswith("set aside as stale")
    assert decisions[-1].transitions == ("t2",)
    # The paper's rule, with nothing set aside, would still wait: the decision says so (patience fired).
    assert [d.plain for d in decisions] == [None, None, None, None, WAIT]


def test_staleness_restarts_when_a_candidate_leaves_and_comes_back() -> None:
    maker = DecisionMaker(who_acts_model(), CONTACT_ONLY)
    seen = [("contact", "box", "robot"), ("contact", "box", "worker")]
    assert maker.decide(fig_obs(0.0, seen)).behaviour == WAIT
    # The worker pulls the box away from the robot: nothing matches, the candidates start again.
    assert maker.decide(fig_obs(2.0, [("contact", "box", "worker")])).dynamic == ()
    assert maker.decide(fig_obs(2.5, seen)).behaviour == WAIT
    assert maker.decide(fig_obs(5.0, seen)).behaviour == WAIT
    assert maker.decide(fig_obs(5.5, seen)).behaviour == "take"


def test_when_every_candidate_is_stale_the_robot_waits_and_says_why() -> None:
    model = who_acts_model()
    model.transitions[:] = [t for t in model.transitions if t.id != "t2"]  # nobody saw the robot act in s0
    maker = DecisionMaker(model, CONTACT_ONLY)
    seen = [("contact", "box", "robot"), ("contact", "box", "worker")]
    maker.decide(fig_obs(0.0, seen))
    late = maker.decide(fig_obs(10.0, seen))
    assert late.behaviour == WAIT
    assert late.plain is None  # stale or not, the robot waits: patience changed nothing
    assert late.note.startswith("every candidate is a state where another agent acts")


def test_without_dwell_times_nothing_goes_stale() -> None:
    maker = DecisionMaker(fig4_model(), CONTACT_ONLY)
    assert maker.patience == {}


def test_dynamic_matching_compares_the_change_under_one_binding() -> None:
    # Two boxes; the previous observation had box_b on the shelf, the current one has box_a there. Typed
    # differences would agree (a box left the worker, a box reached the shelf); under one binding they do not.
    vocab = Vocabulary.build(
        [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
         Entity("box", Category.MOVABLE, "box"), Entity("shelf", Category.STATIC, "shelf")],
        {"contact": "spatial", "holding": "kinematic"},
    )
    model = fig4_model()
    scene = Vocabulary.build(
        [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
         Entity("box_a", Category.MOVABLE, "box"), Entity("box_b", Category.MOVABLE, "box"),
         Entity("shelf", Category.STATIC, "shelf")],
        {"contact": "spatial", "holding": "kinematic"},
    )
    del vocab
    maker = DecisionMaker(model, CONTACT_ONLY)
    every = ["worker", "robot", "box_a", "box_b", "shelf"]
    first = maker.decide(Observation.build(0.0, [("contact", "box_a", "worker"), ("contact", "box_b", "shelf")],
                                           scene, CONTACT_ONLY, every))
    assert "s4" in first.dynamic
    # box_a goes to the shelf and box_b to the worker: s4 -> s5 by types, but not under one binding.
    second = maker.decide(Observation.build(1.0, [("contact", "box_b", "worker"), ("contact", "box_a", "shelf")],
                                            scene, CONTACT_ONLY, every))
    assert "s5" not in second.dynamic


def test_the_robots_own_last_behaviour_breaks_a_tie() -> None:
    # s1 and s3 look the same to the camera; the demonstration was in s1 after the robot's "lift" and in s3 after
    # its "lower", and the robot acts differently in each.
    g = {"s1": [("contact", "box", "robot")], "s3": [("contact", "box", "robot"), ("holding", "robot", "box")]}
    prov = Provenance("demo", 0.0)
    states = {"s1": State("s1", SemanticGraph.of(g["s1"]), None, prov, (prov,), frozenset({"lift"})),
              "s3": State("s3", SemanticGraph.of(g["s3"]), None, prov, (prov,), frozenset({"lower"}))}
    transitions = [Transition("t0", "s1", "s3", (SkillCall("grip"),), None, prov, (prov,), (0.5,)),
                   Transition("t1", "s3", "s1", (SkillCall("open"),), None, prov, (prov,), (0.5,))]
    model = ESECModel("tie", "t", "robot", VOCAB, {}, states, transitions, "s1", "s1", "demo")
    seen = fig_obs(0.0, [("contact", "box", "robot")])
    assert DecisionMaker(model, CONTACT_ONLY).decide(seen).behaviour == WAIT
    assert DecisionMaker(model, CONTACT_ONLY).decide(seen, "lift").behaviour == "grip"
    lowered = DecisionMaker(model, CONTACT_ONLY).decide(seen, "lower")
    assert lowered.behaviour == "open" and "after the robot's lower" in lowered.note
    assert DecisionMaker(model, CONTACT_ONLY).decide(seen, "wave").behaviour == WAIT


def test_behaviours_with_the_same_visible_effect_are_alternatives_not_a_disagreement() -> None:
    # Two demonstrations put the box on the shelf from indistinguishable states, one operator with "place", the
    # other with the primitives "lower+open" (seen twice): the robot does what was demonstrated most often.
    # The states differ only in where the worker stands, which the camera does not see here.
    g = {"a": [("contact", "box", "robot"), ("holding", "robot", "box")],
         "b": [("contact", "box", "robot"), ("holding", "robot", "box"), ("contact", "shelf", "worker")],
         "c": [("contact", "box", "shelf")],
         "d": [("contact", "box", "shelf"), ("contact", "shelf", "worker")]}
    prov = Provenance("demo", 0.0)
    transitions = [Transition("t0", "a", "c", (SkillCall("place"),), None, prov, (prov,), (0.5,)),
                   Transition("t1", "b", "d", (SkillCall("lower"), SkillCall("open")), None, prov, (prov, prov),
                              (0.5, 0.7))]
    model = box_model("alt", g, transitions, "a", "c")
    worker_out_of_view = Observation.build(0.0, [("contact", "box", "robot")], VOCAB, CONTACT_ONLY,
                                           observed=["robot", "box", "shelf"])
    decision = DecisionMaker(model, CONTACT_ONLY).decide(worker_out_of_view)
    assert set(decision.dynamic) == {"a", "b"}
    assert decision.behaviour == "lower+open" and decision.transitions == ("t1",)
    # Different effects on what the robot holds are a real disagreement: wait (here "hand" gives the box to the
    # worker instead of putting it on the shelf).
    model.states["e"] = State("e", SemanticGraph.of([("contact", "box", "worker"), ("contact", "shelf", "worker")]),
                              None, prov)
    model.transitions[1] = Transition("t1", "b", "e", (SkillCall("hand"),), None, prov, (prov, prov), (0.5, 0.7))
    assert DecisionMaker(model, CONTACT_ONLY).decide(worker_out_of_view).behaviour == WAIT


def brush_model() -> ESECModel:
    """s0: the worker holds the box at the robot, which the demonstrations saw take it (s0 -> s2). Once the worker
    brushed the shelf on the way (s0 -> s1) and went on from there to let go (s1 -> s3): nobody saw s1 -> s0."""
    g = {
        "s0": [("contact", "box", "robot"), ("contact", "box", "worker")],
        "s1": [("contact", "box", "robot"), ("contact", "box", "worker"), ("contact", "shelf", "worker")],
        "s2": [("contact", "box", "robot"), ("holding", "robot", "box")],
        "s3": [("contact", "box", "robot"), ("contact", "shelf", "worker")],
    }
    prov = Provenance("demo", 0.0)
    transitions = [
        Transition("t0", "s0", "s1", (), None, prov, (prov,), (1.0,)),
        Transition("t1", "s1", "s3", (), None, prov, (prov,), (0.5,)),
        Transition("t2", "s0", "s2", (SkillCall("take"),), None, prov, (prov,), (0.4,)),
    ]
    return box_model("brush", g, transitions, "s0", "s2")


AT_ROBOT = [("contact", "box", "robot"), ("contact", "box", "worker")]
BRUSHING = AT_ROBOT + [("contact", "shelf", "worker")]


def seen(t: float, relations: list[tuple[str, str, str]], *observed: str) -> Observation:
    return Observation.build(t, relations, VOCAB, CONTACT_ONLY,
                             observed=list(observed or ("worker", "robot", "box", "shelf")))


def test_a_change_undone_returns_to_where_the_robot_was() -> None:
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    ticks = [maker.decide(seen(0.0, AT_ROBOT)), maker.decide(seen(0.5, BRUSHING)), maker.decide(seen(0.8, AT_ROBOT))]
    assert [d.dynamic for d in ticks] == [("s0",), ("s1",), ("s0",)]
    assert [d.behaviour for d in ticks] == ["take", WAIT, "take"]
    assert ticks[1].note == "no robot behaviour from the candidates"
    # Learning saw no s1 -> s0; the worker stepping off the shelf again is a rollback, as learning merges them.
    assert ticks[2].note == "" and "s0" not in ticks[2].reasons


def test_a_rollback_is_one_step_back_only() -> None:
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    maker.decide(seen(0.0, AT_ROBOT))
    maker.decide(seen(0.5, BRUSHING))
    maker.decide(seen(0.7, [("contact", "box", "robot"), ("contact", "shelf", "worker")]))  # s3: let go
    back = maker.decide(seen(0.9, AT_ROBOT))  # ... and at the box again: not the change just undone
    assert back.dynamic == () and back.behaviour == WAIT
    assert back.reasons["s0"].startswith("dynamic: no transition from a previous candidate")


def test_an_agent_leaving_the_view_leaves_the_state_as_it_was() -> None:
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    assert maker.decide(seen(0.0, AT_ROBOT)).behaviour == "take"
    gone = maker.decide(seen(0.5, [("contact", "box", "robot")], "robot", "box", "shelf"))
    # Out of view the worker could be brushing the shelf (s1) or have let go (s2's contacts): the camera cannot
    # tell, so those changes were not observed and the state stands.
    assert set(gone.static) == {"s0", "s1", "s2", "s3"}
    assert gone.dynamic == ("s0",) and gone.behaviour == "take"
    assert "not observed" in gone.reasons["s1"] and "not observed" in gone.reasons["s2"]


def test_an_agent_coming_back_into_view_shows_what_it_did_out_of_it() -> None:
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    maker.decide(seen(0.0, AT_ROBOT))
    maker.decide(seen(0.5, [("contact", "box", "robot")], "robot", "box", "shelf"))
    back = maker.decide(seen(1.0, BRUSHING))  # it brushed the shelf while out of view
    assert back.dynamic == ("s1",) and back.behaviour == WAIT
    same = DecisionMaker(brush_model(), CONTACT_ONLY)
    same.decide(seen(0.0, AT_ROBOT))
    same.decide(seen(0.5, [("contact", "box", "robot")], "robot", "box", "shelf"))
    assert same.decide(seen(1.0, AT_ROBOT)).dynamic == ("s0",)  # as it was: no change


def test_candidates_ruled_out_stay_out_when_the_view_shrinks() -> None:
    # Tracking: the paper's rule lets every static match of the last key observation lead on, so the moment the
    # view changes without a visible change (here the shelf leaves it), states already ruled out come back: s1-s3
    # stand as themselves. Only states that follow from the last *candidates* are candidates: the robot still takes.
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    assert maker.decide(seen(0.0, AT_ROBOT)).dynamic == ("s0",)
    gone = maker.decide(seen(0.5, [("contact", "box", "robot")], "robot", "box", "shelf"))
    assert set(gone.static) == {"s0", "s1", "s2", "s3"} and gone.dynamic == ("s0",)
    less = maker.decide(seen(0.8, [("contact", "box", "robot")], "robot", "box"))
    assert set(less.static) == {"s0", "s1", "s2", "s3"}
    assert less.dynamic == ("s0",) and less.behaviour == "take"
    for sid in ("s1", "s2", "s3"):
        assert less.reasons[sid] == ("dynamic: no successor of the last candidates (s0) under a binding that keeps "
                                     f"what they bound in view (follows only from {sid} as a static match)")


def test_when_no_last_candidate_explains_the_change_the_papers_rule_decides() -> None:
    # Out of view the worker brushed the shelf and let go (s0 -> s1 -> s3): no one step from the last candidate s0
    # explains what the camera then shows, so the static matches of the last key observation lead on (section
    # 3.3.2), and s3 follows from s1. Tracking only ever narrows what the paper's rule accepts.
    maker = DecisionMaker(brush_model(), CONTACT_ONLY)
    maker.decide(seen(0.0, AT_ROBOT))
    assert maker.decide(seen(0.5, [("contact", "box", "robot")], "robot", "box", "shelf")).dynamic == ("s0",)
    back = maker.decide(seen(1.0, [("contact", "box", "robot"), ("contact", "shelf", "worker")]))
    assert back.static == back.dynamic == ("s3",)
    assert back.behaviour == WAIT and back.note == "no robot behaviour from the candidates"
