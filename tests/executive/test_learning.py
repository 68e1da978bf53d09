from pathlib import Path

import pytest

from executive.learning import learn, learn_model, serialise_key_graphs, smooth_flicker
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
    policy, reports = learn([a, b])
    assert [m.name for m in policy.models] == ["a", "b"]
    assert len(reports) == 2
