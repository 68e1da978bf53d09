"""Correction at run time (``sim.panel_installation.takeover``): stuck detection on synthetic decisions, hand-back,
correction recordings merged by learning, and one real episode in which the executive is stuck and the scripted
operator takes over."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from executive.decision import Decision
from executive.esec import ESECModel
from executive.events import EventName
from executive.learning import is_correction, learn_model
from executive.policy import load_policy
from executive.recording import read_recording
from executive.runlog import read_runlog
from executive.timeline import render_run, takeover_spans
from sim.panel_installation.episode import Episode
from sim.panel_installation.run import TakeoverRun, compile_model, run_episode, shipped
from sim.panel_installation.takeover import (
    StuckDetector,
    correction_path,
    dead_ends,
    handback_state,
    stuck_reason,
)
from sim.panel_installation.worker import Subject

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "panel_demo.jsonl"
DEMO = shipped("demonstration.jsonl")


def decision(behaviour: str = "wait", note: str = "", dynamic: tuple[str, ...] = (),
             reasons: dict[str, str] | None = None) -> Decision:
    return Decision(0.0, dynamic, dynamic, behaviour, (), reasons or {}, {}, note)


NO_MATCH = "no learned state matches the observation"
FILTERED = "dynamic matching filtered out every static match; matching statically at the next key frame"
STALE = ("every candidate is a state where another agent acts, and none has acted for longer than the "
         "demonstrations took (s7 stale)")


# decision, owner, fault seen, dead ends -> the stuck reason (None: not stuck)
@pytest.mark.parametrize("d, active, fault, ends, expected", [
    (decision(note=NO_MATCH), None, False, frozenset(), "no match"),
    (decision(note=FILTERED, dynamic=("s1",)), None, False, frozenset(), "dynamic filter"),
    (decision(note=STALE, dynamic=("s7",), reasons={"s7": "stale: a candidate for 9.0 s"}), None, False,
     frozenset(), "stale"),
    (decision(note="no robot behaviour from the candidates", dynamic=("s15",)), None, False, frozenset({"s15"}),
     "dead end"),
    (decision(note="no robot behaviour from the candidates", dynamic=("s15", "s3")), None, False, frozenset({"s15"}),
     None),
    (decision(note="no robot behaviour from the candidates", dynamic=("s4",)), None, True, frozenset(), "fault"),
    # A learned wait: the worker acts next, or the candidates disagree.
    (decision(note="no robot behaviour from the candidates", dynamic=("s4",)), None, False, frozenset(), None),
    (decision(note="candidates map to different behaviours", dynamic=("s11", "s12")), None, False, frozenset(),
     None),
    # A guard wait: the decision is a behaviour a guard holds (on purpose), never stuck.
    (decision("reposition", dynamic=("s15",)), None, True, frozenset(), None),
    # The executive owns a behaviour (running or halted).
    (decision(note=NO_MATCH), "position", False, frozenset(), None),
    (None, None, False, frozenset(), None),
])
def test_stuck_reason(d: Decision | None, active: str | None, fault: bool, ends: frozenset[str],
                      expected: str | None) -> None:
    assert stuck_reason(d, active=active, fault=fault, ends=ends) == expected


def test_stuck_only_after_the_seconds_without_a_break_and_a_fault_until_the_next_start() -> None:
    detector = StuckDetector(2.0)
    stuck, learned = decision(note=NO_MATCH), decision(note="no robot behaviour from the candidates", dynamic=("s4",))
    # t:        0      1      1.5 (a learned wait breaks the count)  2      3.9    4.0
    assert [detector.update(stuck, None, 0.0), detector.update(stuck, None, 1.0), detector.update(learned, None, 1.5),
            detector.update(stuck, None, 2.0), detector.update(stuck, None, 3.9), detector.update(stuck, None, 4.0)] \
        == [False, False, False, False, False, True]
    assert detector.reason == "no match"
    detector.reset()
    detector.event(EventName.FAULT)
    assert [detector.update(learned, None, 10.0), detector.update(learned, None, 12.0)] == [False, True]
    assert detector.reason == "fault"
    detector.event(EventName.SKILL_STARTED)
    assert not detector.update(learned, None, 13.0) and detector.reason is None
    with pytest.raises(ValueError, match="--takeover-after: expected a positive number of seconds, found 0"):
        StuckDetector(0.0)


# decision, the states a robot behaviour starts from, dead ends -> what the hand-back says (None: no hand-back)
@pytest.mark.parametrize("d, sources, ends, expected", [
    (decision("grasp", dynamic=("s3",)), frozenset({"s3"}), frozenset(), "decision grasp on [s3]"),
    (decision(note="no robot behaviour from the candidates", dynamic=("s2", "s3")), frozenset({"s2"}), frozenset(),
     "candidates [s2, s3] with a learned robot behaviour"),
    (decision(note="no robot behaviour from the candidates", dynamic=("s4",)), frozenset({"s2"}), frozenset(), None),
    (decision(note=NO_MATCH), frozenset({"s2"}), frozenset(), None),
    (decision(note="no robot behaviour from the candidates", dynamic=("s5",)), frozenset({"s5"}), frozenset({"s5"}),
     None),
])
def test_handback_needs_a_learned_state_with_a_way_on(d: Decision, sources: frozenset[str], ends: frozenset[str],
                                                      expected: str | None) -> None:
    assert handback_state(d, sources, ends) == expected


def _correction_of(source: Path, target: Path, first: int, last: int | None) -> Path:
    """A correction recording cut out of a demonstration: its header marked, frames and calls from frame ``first``
    to frame ``last`` (None: to the end, with an outcome record saying the task was completed)."""
    lines = [json.loads(x) for x in source.read_text().splitlines()]
    header, rest = lines[0], lines[1:]
    frames = [r for r in rest if r["kind"] == "frame"]
    t0, t1 = frames[first]["t"], frames[last]["t"] if last is not None else float("inf")
    kept = [r for r in rest if t0 <= r.get("t", 0.0) <= t1 and r["kind"] != "outcome"]
    if last is None:
        kept.append({"kind": "outcome", "t": frames[-1]["t"], "success": True})
    target.write_text("\n".join(json.dumps(r) for r in [{**header, "purpose": "correction"}, *kept]) + "\n")
    return target


# where the correction ends -> whether its last state is a final state of the merged model
@pytest.mark.parametrize("last, final", [(120, False), (None, True)])
def test_learning_merges_a_correction_that_starts_mid_task(tmp_path: Path, last: int | None, final: bool) -> None:
    demo = read_recording(EXAMPLE)
    correction = read_recording(_correction_of(EXAMPLE, tmp_path / "c.correction.jsonl", 60, last))
    assert is_correction(correction) and not is_correction(demo)
    alone, _ = learn_model(demo)
    for order in ([demo, correction], [correction, demo]):
        merged, _ = learn_model(order)
        # The states join by graph equality: no new one; the demonstration's initial state is the model's.
        assert {s.graph.key() for s in merged.states.values()} == {s.graph.key() for s in alone.states.values()}
        assert merged.states[merged.initial].graph == alone.states[alone.initial].graph
        assert sum(len(t.seen) for t in merged.transitions) > sum(len(t.seen) for t in alone.transitions)
        cut_end = learn_model(correction)[0]
        end_graph = cut_end.states[next(s for s in cut_end.states.values() if s.id == cut_end.finals[0]).id].graph
        finals = {merged.states[f].graph.key() for f in merged.final_states}
        assert (end_graph.key() in finals) is final
        assert {alone.states[f].graph.key() for f in alone.final_states} <= finals


def test_the_default_correction_is_beside_the_run_log() -> None:
    assert correction_path("out/run.jsonl") == Path("out/run.correction.jsonl")


def without_reposition(model: ESECModel) -> ESECModel:
    """The model with every state after the release's target removed: after the release no learned behaviour goes
    on (a demonstration that lacks the reposition step)."""
    release = [t for t in model.robot_transitions if t.behaviour == "release"]
    gone: set[str] = set()
    todo = [t.target for r in release for t in model.transitions_from(r.target)]
    while todo:
        sid = todo.pop()
        if sid not in gone:
            gone.add(sid)
            todo += [t.target for t in model.transitions_from(sid)]
    assert gone and all(r.target not in gone for r in release)
    finals = tuple(f for f in model.final_states if f not in gone) or (model.initial,)
    return replace(model, states={k: v for k, v in model.states.items() if k not in gone},
                   transitions=[t for t in model.transitions if t.source not in gone and t.target not in gone],
                   finals=finals, final=finals[0])


def test_a_stuck_executive_is_taken_over_and_the_correction_learns(episode: Episode, tmp_path: Path) -> None:
    policy = shipped("policy.yaml")
    cut = without_reposition(load_policy(policy).model(None))
    assert dead_ends(cut)
    compiled = compile_model(cut, policy, shipped("guards.yaml"), None)
    log = tmp_path / "run.jsonl"
    correction = correction_path(log)
    result = run_episode(compiled, subject=Subject.draw(0, 1, "panel_first"), seed=1, episode=episode, log_path=log,
                         max_time=38.0, takeover=TakeoverRun("scripted", after=3.0, context=5.0,
                                                             correction=correction))
    # The executive grasps, positions and releases; then it is at a dead end for 3 s and the operator repositions.
    started = [e["behaviour"] for e in result.events if e["event"] == EventName.SKILL_STARTED]
    assert started == ["grasp", "position", "release"]
    run = read_runlog(log)
    takeovers = [e for e in run.events if e.event == EventName.TAKEOVER]
    assert len(takeovers) == 1 and "dead end for 3.0 s" in takeovers[0].detail
    assert "scripted operator, reposition (panel 0)" in takeovers[0].detail
    assert result.takeovers[0]["end"] is None and result.correction == str(correction)
    after = [t for t in run.ticks if t.t > takeovers[0].t]
    assert after and all(t.active is None for t in after)  # the executive started nothing while taken over
    assert [s.start for s in takeover_spans(run.events, run.end)] == [takeovers[0].t]
    assert render_run(run, tmp_path / "run.png").path.is_file()
    # The correction recording: marked, from 5 s before the takeover, with the executive's and the operator's calls.
    rec = read_recording(correction)
    assert is_correction(rec) and rec.header.extra["takeovers"][0]["operator"].startswith("scripted operator")
    assert rec.frames[0].t == pytest.approx(takeovers[0].t - 5.0, abs=0.07)
    assert len([f for f in rec.frames if f.t < takeovers[0].t]) <= 5 * 20 + 1
    assert [c.name for c in rec.behaviours] == ["release", "reposition"]
    assert [r for r in rec.others if r.get("kind") == "outcome"]  # the window reached the end: its outcome
    merged, _ = learn_model([read_recording(DEMO), rec])
    alone, _ = learn_model(read_recording(DEMO))
    assert merged.states[merged.initial].graph == alone.states[alone.initial].graph
    repositions = [t for t in merged.robot_transitions if t.behaviour == "reposition"]
    assert any(p.recording == str(correction) for t in repositions for p in t.seen)
