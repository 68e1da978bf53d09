from pathlib import Path

import pytest

from executive.catalogue import SkillInfo, StaticCatalogue, UnknownSkillError
from executive.learning import learn, learn_model, place_variables, serialise_key_graphs, smooth_flicker
from executive.recording import Frame, RecordingWriter, read_recording
from executive.world import Category, Entity, SemanticGraph
from tests.demo_builder import PANEL_FIRST, write_demo

A = SemanticGraph.of([("contact", "a", "b")])
B = SemanticGraph.of([("contact", "a", "b"), ("contact", "b", "c")])
C = SemanticGraph.of([("contact", "b", "c")])
D = SemanticGraph.of([("contact", "a", "c")])


def test_algorithm_1_merges_rollbacks_into_the_state_tree() -> None:
    # A -> B -> A (rollback) -> B (re-enter) -> C -> B (rollback) -> D
    keys = [(float(i), g) for i, g in enumerate([A, B, A, B, C, B, D])]
    nodes, path = serialise_key_graphs(keys)
    assert [n.graph for n in nodes] == [A, B, C, D]
    parents = {n.id: (n.parent.id if n.parent else None) for n in nodes}
    assert parents == {"s0": None, "s1": "s0", "s2": "s1", "s3": "s1"}
    assert [node.id for _, node in path] == ["s0", "s1", "s0", "s1", "s2", "s1", "s3"]


def test_algorithm_1_a_repeated_graph_deeper_down_is_a_new_node() -> None:
    # A -> B -> C -> A: A is neither C's parent nor child, so Algorithm 1 adds a new node.
    nodes, _ = serialise_key_graphs([(0.0, A), (1.0, B), (2.0, C), (3.0, A)])
    assert len(nodes) == 4 and nodes[3].graph == A and nodes[3].parent is nodes[2]


def frames_of(sets: list[set[tuple[str, str, str]]], dt: float = 0.1) -> list[Frame]:
    return [Frame(round(i * dt, 6), frozenset(s), {}, i + 2) for i, s in enumerate(sets)]


@pytest.mark.parametrize(
    ("pulse_frames", "window", "kept"),
    [
        (1, 0.25, False),  # 0.1 s blip: flicker
        (2, 0.25, False),  # 0.2 s: still flicker
        (3, 0.25, True),   # 0.3 s: a real change
        (1, 0.0, True),    # smoothing disabled
    ],
)
def test_flicker_that_reverts_within_the_window_is_smoothed(pulse_frames: int, window: float, kept: bool) -> None:
    r = ("contact", "a", "b")
    sets = [set()] * 5 + [{r}] * pulse_frames + [set()] * 5
    smoothed = smooth_flicker(frames_of(sets), window)
    assert any(r in s for s in smoothed) is kept


def test_a_change_that_does_not_revert_is_never_flicker() -> None:
    r = ("contact", "a", "b")
    smoothed = smooth_flicker(frames_of([set()] * 5 + [{r}]), 0.25)
    assert r in smoothed[-1]


def test_panel_demo_gives_the_four_behaviours_in_order(tmp_path: Path) -> None:
    model, report = learn_model(read_recording(write_demo(tmp_path / "demo.jsonl")))
    assert model.behaviours == ["grasp", "position", "release", "reposition"]
    assert len(model.states) == len(PANEL_FIRST) + 1
    assert report.flicker_removed > 0 and report.warnings == []
    grasp = next(t for t in model.robot_transitions if t.behaviour == "grasp")
    assert model.states[grasp.target].graph.relations - model.states[grasp.source].graph.relations == {
        ("attached", "robot", "panel_0")
    }
    assert grasp.provenance.recording.endswith("demo.jsonl") and grasp.provenance.t > 0
    # The worker's own transitions are kept too: dynamic matching needs them.
    assert len(model.transitions) - len(model.robot_transitions) == len(PANEL_FIRST) - 4
    assert model.initial == "s0" and model.final == f"s{len(PANEL_FIRST)}"


def test_flicker_left_in_gives_more_states(tmp_path: Path) -> None:
    path = write_demo(tmp_path / "demo.jsonl")
    smooth, _ = learn_model(read_recording(path))
    raw, _ = learn_model(read_recording(path), flicker_window=0.0)
    assert len(raw.states) > len(smooth.states)


def test_adjacent_calls_between_the_same_key_graphs_merge_into_one_behaviour(tmp_path: Path) -> None:
    steps = [("move", {("contact", "panel_0", "wall")}, set(), None)]
    path = tmp_path / "prims.jsonl"
    write_demo(path, steps)
    # Re-write with two primitive calls before the change instead of a worker event.
    rec = read_recording(path)
    out = tmp_path / "merged.jsonl"
    h = rec.header
    with RecordingWriter(out, task=h.task, robot=h.robot, entities=h.vocabulary.entities.values(),
                         relations=h.vocabulary.relation_kinds, variables=h.variables) as w:
        change_t = next(f.t for f in rec.frames if ("contact", "panel_0", "wall") in f.relations)
        for f in rec.frames:
            if abs(f.t - (change_t - 0.5)) < 1e-9:
                w.behaviour(f.t, "arm_to", {"configuration": "installation"})
                w.behaviour(f.t, "chassis_to", {"location": "installation_0"})
            w.frame(f.t, f.relations, f.variables)
    model, _ = learn_model(read_recording(out))
    (robot,) = model.robot_transitions
    assert robot.behaviour == "arm_to+chassis_to"
    assert [c.params for c in robot.calls] == [{"configuration": "installation"}, {"location": "installation_0"}]


def test_a_call_followed_by_no_change_is_reported(tmp_path: Path) -> None:
    path = tmp_path / "late.jsonl"
    with RecordingWriter(path, task="t", robot="robot", entities=[Entity("robot", Category.AGENT, "robot"),
                         Entity("box", Category.MOVABLE, "box")], relations={"contact": "spatial"}, variables={}) as w:
        w.frame(0.0, [], {})
        w.frame(1.0, [("contact", "robot", "box")], {})
        w.behaviour(2.0, "wave", {})
        w.frame(3.0, [("contact", "robot", "box")], {})
    model, report = learn_model(read_recording(path))
    assert model.robot_transitions == []
    assert any("late.jsonl:4: behaviour 'wave'" in w and "no change of state" in w for w in report.warnings)


def test_several_recordings_give_models_side_by_side(tmp_path: Path) -> None:
    a = write_demo(tmp_path / "a.jsonl")
    b = write_demo(tmp_path / "b.jsonl", flicker=False)
    policy, reports = learn([a, b], separate=True)
    assert [m.name for m in policy.models] == ["a", "b"]
    assert len(reports) == 2


# --------------------------------------------------------------------------- one state per graph, merged demos

WALK_PAST: list = [
    PANEL_FIRST[0], PANEL_FIRST[1], PANEL_FIRST[2], PANEL_FIRST[3], PANEL_FIRST[4],
    # The worker brushes the wall on the way past, then the table, and comes back: the graph after equals the
    # graph before, but it is not a rollback to the parent (Algorithm 1 would make it a new node).
    ("brushes the wall", {("contact", "wall", "worker")}, set(), None),
    ("by the table", {("contact", "table", "worker")}, {("contact", "wall", "worker")}, None),
    ("steps back", set(), {("contact", "table", "worker")}, None),
    *PANEL_FIRST[5:],
]


def test_a_graph_reached_again_is_the_same_state(tmp_path: Path) -> None:
    from executive.learning import serialise_key_graphs, key_graphs_of

    rec = read_recording(write_demo(tmp_path / "walk.jsonl", WALK_PAST, flicker=False))
    model, _ = learn_model(rec)
    graphs = [s.graph.key() for s in model.states.values()]
    assert len(graphs) == len(set(graphs))
    # Algorithm 1 as published keeps a second node with the same graph (it is not the parent's child).
    nodes, _ = serialise_key_graphs(key_graphs_of(rec.frames, 0.25)[0])
    assert len(nodes) == len(model.states) + 1
    # The state after the hand-over has both the worker's walk-past and the robot's position.
    handed = next(t.source for t in model.robot_transitions if t.behaviour == "position")
    kinds = sorted(t.behaviour or "worker" for t in model.transitions_from(handed))
    assert kinds == ["position", "worker"]
    back = next(t for t in model.transitions if t.target == handed and t.source != model.states[handed].parent)
    assert back.behaviour is None


def test_dwell_and_occurrences_are_kept(tmp_path: Path) -> None:
    model, _ = learn_model(read_recording(write_demo(tmp_path / "d.jsonl", flicker=False)))
    grasp = next(t for t in model.robot_transitions if t.behaviour == "grasp")
    # Each step holds 1 s and a call starts 0.5 s before the change it causes.
    assert grasp.dwell == (0.5,)
    worker = next(t for t in model.transitions if t.behaviour is None and t.source == model.initial)
    assert worker.dwell == (2.0,)  # the first frames hold the initial state, then the first step
    assert len(worker.seen) == 1 and worker.seen[0].recording.endswith("d.jsonl")


def test_several_recordings_merge_into_one_model_with_provenance(tmp_path: Path) -> None:
    a = write_demo(tmp_path / "a.jsonl", flicker=False)
    b = write_demo(tmp_path / "b.jsonl", flicker=False, hold=2.0)
    policy, _ = learn([a, b])
    assert len(policy.models) == 1
    model = policy.models[0]
    single, _ = learn_model(read_recording(a))
    assert len(model.states) == len(single.states)
    assert model.sources == (str(a), str(b))
    grasp = next(t for t in model.robot_transitions if t.behaviour == "grasp")
    assert [Path(p.recording).name for p in grasp.seen] == ["a.jsonl", "b.jsonl"]
    assert grasp.dwell == (0.5, 1.5)


def test_recordings_of_different_entities_do_not_merge(tmp_path: Path) -> None:
    from executive.recording import RecordingWriter
    from tests.demo_builder import RELATIONS, VARIABLES, entities

    a = write_demo(tmp_path / "a.jsonl")
    other = tmp_path / "b.jsonl"
    with RecordingWriter(other, task="panel_installation", robot="robot", entities=entities(panels=2),
                         relations=RELATIONS, variables=VARIABLES) as rec:
        rec.frame(0.0, [("contact", "floor", "wall")], {})
    with pytest.raises(ValueError, match=r"b.jsonl: its entities differ from .*a.jsonl's \(only in .*: -; only here: panel_1\)"):
        learn([a, other])


def test_merged_policy_round_trips(tmp_path: Path) -> None:
    from executive.policy import load_policy, save_policy

    a = write_demo(tmp_path / "a.jsonl", flicker=False)
    b = write_demo(tmp_path / "b.jsonl", WALK_PAST, flicker=False)
    policy, _ = learn([a, b])
    save_policy(policy, tmp_path / "p.yaml")
    back = load_policy(tmp_path / "p.yaml").models[0]
    model = policy.models[0]
    assert back.sources == model.sources and back.final_states == model.final_states
    assert [(t.id, t.dwell, t.seen) for t in back.transitions] == [(t.id, t.dwell, t.seen) for t in model.transitions]
    assert {s.id: s.seen for s in back.states.values()} == {s.id: s.seen for s in model.states.values()}


# -- calls the safety layer held ----------------------------------------------------------------------------------

@pytest.mark.parametrize("events, moved_by, warning", [
    ([], 0.0, None),
    ([(0.1, "safety_hold"), (4.0, "safety_resume")], 4.0, "learned from then"),
    ([(0.1, "safety_hold")], None, "never let go; ignored"),
    ([(1.0, "safety_hold"), (4.0, "safety_resume")], 0.0, None),  # held while it moved: keeps its time
])
def test_a_call_held_before_it_moved_is_learned_from_its_release(tmp_path: Path, events: list[tuple[float, str]],
                                                                 moved_by: float | None, warning: str | None) -> None:
    import dataclasses

    from executive.learning import LearningReport, held_calls_released

    rec = read_recording(write_demo(tmp_path / "demo.jsonl"))
    call = rec.behaviours[1]
    others = [{"kind": "safety", "t": call.t + dt, "event": e, "skill": call.name} for dt, e in events]
    report = LearningReport()
    calls = held_calls_released(dataclasses.replace(rec, others=list(rec.others) + others), report)
    named = [c for c in calls if c.line == call.line]
    if moved_by is None:
        assert named == []
    else:
        assert len(named) == 1 and named[0].t == pytest.approx(call.t + moved_by)
    assert [c.t for c in calls] == sorted(c.t for c in calls)
    assert len(calls) == len(rec.behaviours) - (moved_by is None)
    if warning is None:
        assert report.warnings == []
    else:
        assert len(report.warnings) == 1 and warning in report.warnings[0]
        assert report.warnings[0].startswith(f"{rec.path}:{call.line}: behaviour {call.name!r}")


@pytest.mark.parametrize("params, variables, expected", [
    ({"location": "installation_0"}, {"slot": 0, "nails": 0}, {"location": "installation_{slot}"}),
    ({"location": "installation_2"}, {"slot": 2}, {"location": "installation_{slot}"}),
    ({"location": "installation_1"}, {"slot": 2}, {"location": "installation_1"}),  # not the slot's place
    ({"location": "receiving"}, {"slot": 0}, {"location": "receiving"}),
    ({"slot": 0}, {"slot": 0}, {"slot": 0}),  # named like the variable: filled in by name already
    ({"location": "installation_0"}, {"slot": 0, "row": 0}, {"location": "installation_0"}),  # two could explain
])
def test_places_named_after_a_place_index_are_rebound(params: dict, variables: dict, expected: dict) -> None:
    from executive.learning import generalise_params

    places = {"slot", "row"} & set(variables)
    assert generalise_params(params, variables, places) == expected


def test_the_last_state_of_a_failed_demonstration_is_not_final(tmp_path: Path) -> None:
    import dataclasses

    good = read_recording(write_demo(tmp_path / "good.jsonl"))
    cut = dataclasses.replace(good, path=str(tmp_path / "cut.jsonl"), frames=good.frames[: len(good.frames) // 2],
                              behaviours=[b for b in good.behaviours if b.t < good.frames[len(good.frames) // 2].t],
                              others=[{"kind": "outcome", "t": 1.0, "success": False}])
    whole, _ = learn_model([good])
    model, report = learn_model([good, cut])
    assert model.finals == whole.finals
    alone, report = learn_model([cut])
    assert len(alone.finals) == 1 and "no recording completed the task" in report.warnings[-1]


# --------------------------------------------------------------------------- what learning knows of the skills

def _one_call(tmp_path: Path, name: str, params: dict) -> Path:
    """A recording in which the robot calls ``name`` with ``params`` (line 3) while the monitored slot is 0."""
    path = tmp_path / "call.jsonl"
    with RecordingWriter(path, task="t", robot="robot", entities=[Entity("robot", Category.AGENT, "robot"),
                         Entity("box", Category.MOVABLE, "box")], relations={"contact": "spatial"},
                         variables={"slot": "index", "row": "index"}) as w:
        w.frame(0.0, [], {"slot": 0, "row": 1})
        w.behaviour(0.5, name, params)
        w.frame(1.0, [("contact", "robot", "box")], {"slot": 0, "row": 1})
    return path


CARRY = StaticCatalogue([SkillInfo("carry", frozenset({"arm"}), frozenset({"slot", "speed"})),
                         SkillInfo("other", frozenset(), frozenset({"row"}))])
"""``carry`` takes a slot; the catalogue's other skills take other goal keys."""


def test_the_skills_goal_keys_say_which_variables_index_places(tmp_path: Path) -> None:
    rec = read_recording(_one_call(tmp_path, "carry", {"place": "shelf_0"}))
    assert place_variables(rec) == set()  # no catalogue: only the recorded parameters (none is a variable)
    assert place_variables(rec, CARRY) == {"slot"}  # the goal keys of the skills called, not of every skill
    (alone,) = learn_model(rec)[0].robot_transitions
    (known,) = learn_model(rec, skills=CARRY)[0].robot_transitions
    assert alone.calls[0].params == {"place": "shelf_0"}
    assert known.calls[0].params == {"place": "shelf_{slot}"}


def test_a_call_of_a_skill_the_catalogue_lacks_does_not_learn(tmp_path: Path) -> None:
    path = _one_call(tmp_path, "wave", {})
    with pytest.raises(UnknownSkillError, match=r"call.jsonl:3: the recording calls an unknown skill 'wave'; "
                                                r"known skills: carry, other$"):
        learn([path], skills=CARRY)
    assert learn_model(read_recording(path))[0].behaviours == ["wave"]  # without a catalogue: any name
