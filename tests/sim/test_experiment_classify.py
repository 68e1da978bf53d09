"""Failure classes from run-log records and outcomes, and the Wilson interval of the results."""

from __future__ import annotations

from typing import Any

import pytest

from sim.experiment.classify import RunSummary, other_wait, summarise_records, summarise_runlog, wait_reason
from sim.experiment.results import wilson


def tick(t: float, decision: str = "wait", active: str | None = None, note: str = "", dynamic: tuple[str, ...] = (),
         guards: dict[str, bool] | None = None, relations: list[list[str]] | None = None,
         worker: str = "waiting: robot_attached") -> dict[str, Any]:
    return {"kind": "tick", "t": t, "decision": decision, "active": active, "note": note, "dynamic": list(dynamic),
            "guards": guards or {}, "relations": relations or [], "worker": worker}


def run(ticks: list[dict[str, Any]], outcome: dict[str, Any]) -> RunSummary:
    return summarise_records([{"kind": "runlog"}, *ticks, {"kind": "outcome", **outcome}])


@pytest.mark.parametrize("outcome, expected", [
    ({"success": True, "reason": "success", "t": 40.0}, "success"),
    ({"success": False, "reason": "collision", "entity": "worker", "t": 5.0}, "collision"),
    ({"success": False, "reason": "safety_stop", "safety_violations": 3, "t": 9.0}, "safety_violation"),
    ({"success": False, "reason": "skill_failure", "skill": "position", "message": "unreachable"}, "skill_failure"),
    ({"success": False, "reason": "panel_dropped", "panel": "panel_0"}, "panel_dropped"),
])
def test_outcome_classes(outcome: dict[str, Any], expected: str) -> None:
    cls, why = run([tick(0.0), tick(1.0)], outcome).classify()
    assert cls == expected
    assert why


def test_deadlock_names_the_candidates_and_how_long() -> None:
    ticks = [tick(0.0, "grasp", active="grasp")] + [
        tick(1.0 + k, note="candidates map to different behaviours", dynamic=("s10", "s16")) for k in range(21)]
    cls, why = run(ticks, {"success": False, "reason": "deadlock", "idle_for": 20.0}).classify()
    assert cls == "deadlock"
    assert "[s10, s16]" in why and "20.0 s" in why and "candidates map to different behaviours" in why


def test_a_timeout_while_waiting_is_a_deadlock_and_while_acting_is_not() -> None:
    waiting = [tick(float(k), note="no robot behaviour from the candidates", dynamic=("s3",)) for k in range(5)]
    assert run(waiting, {"success": False, "reason": "timeout"}).classify()[0] == "deadlock"
    acting = [tick(float(k), "position", active="position") for k in range(5)]
    assert run(acting, {"success": False, "reason": "timeout"}).classify()[0] == "timeout_acting"


@pytest.mark.parametrize("reason", ["deadlock", "timeout"])
def test_a_panel_nailed_off_its_slot_is_named_so_not_a_deadlock(reason: str) -> None:
    waiting = [tick(float(k), note="no learned state matches the observation", worker="waiting: robot_released")
               for k in range(5)]
    panels = [{"panel": "panel_0", "error": 0.0916, "angle": 0.0, "nails": 4, "ok": False}]
    cls, why = run(waiting, {"success": False, "reason": reason, "panels": panels}).classify()
    assert cls == "nailed_off_slot"
    assert why == (f"panel_0 was nailed 0.09 m off its slot (4 nail(s)) before the robot had placed it; ended {reason}; "
                   "worker: waiting: robot_released")
    # A panel not yet nailed, or one at its slot, is no such failure: the wait is the robot's.
    for panel in ({**panels[0], "nails": 0}, {**panels[0], "error": 0.0}):
        assert run(waiting, {"success": False, "reason": reason, "panels": [panel]}).classify()[0] == "deadlock"


def test_guard_held_for_good() -> None:
    ticks = [tick(float(k), "position", guards={"separation": False, "other": True}) for k in range(30)]
    cls, why = run(ticks, {"success": False, "reason": "timeout"}).classify()
    assert cls == "guard_blocked"
    assert "separation" in why and "other" not in why


def test_lost_grip_is_an_attachment_gone_without_a_release() -> None:
    held = [["attached", "robot", "panel_0"]]
    ticks = [tick(0.0, "position", active="position", relations=held), tick(1.0, "position", active="position")]
    summary = run(ticks, {"success": False, "reason": "timeout"})
    assert summary.lost_grips == [{"t": 1.0, "entity": "panel_0", "during": "position"}]
    after = [tick(0.0, "grasp", active="grasp", relations=held), tick(0.5, relations=held), tick(1.0)]
    events = [{"kind": "event", "event": "skill_started", "behaviour": "grasp"}]
    summary_after = summarise_records([*events, *after, {"kind": "outcome", "reason": "timeout"}])
    assert summary_after.lost_grips == [{"t": 1.0, "entity": "panel_0", "during": "after grasp"}]
    assert summary.classify()[0] == "lost_grip"
    released = [tick(0.0, "release", active="release", relations=held), tick(1.0, "release", active="release")]
    assert run(released, {"success": True, "reason": "success"}).lost_grips == []


def test_a_grip_logged_as_gone_after_its_release_ended_is_no_lost_grip() -> None:
    # The logged (smoothed) relation can outlast the release: it vanishes once reposition has started. A release
    # since the grip accounts for it; a grip gained after that release and then lost is lost.
    held = [["attached", "robot", "panel_0"]]
    records = [tick(-1.0, "grasp", active="grasp", relations=held),
               {"kind": "event", "event": "skill_started", "behaviour": "release"},
               tick(0.0, "release", active="release", relations=held), tick(0.1, relations=held),
               {"kind": "event", "event": "skill_started", "behaviour": "reposition"},
               tick(0.3, "reposition", active="reposition"),
               {"kind": "event", "event": "skill_started", "behaviour": "grasp"},
               tick(5.0, "grasp", active="grasp", relations=[["attached", "robot", "panel_1"]]),
               {"kind": "event", "event": "skill_started", "behaviour": "position"},
               tick(6.0, "position", active="position"), {"kind": "outcome", "reason": "timeout"}]
    assert summarise_records(records).lost_grips == [{"t": 6.0, "entity": "panel_1", "during": "position"}]


def test_waiting_is_counted_by_reason() -> None:
    ticks = [tick(0.0, note="candidates map to different behaviours"), tick(2.0, note="no learned state matches"),
             tick(3.0, "position", guards={"separation": False}), tick(4.5, "position", active="position"),
             tick(5.0)]
    summary = run(ticks, {"success": False, "reason": "timeout"})
    assert summary.waited == {"ambiguous": 2.0, "no match": 1.0, "guard": 1.5}
    assert summary.acting == 0.5


@pytest.mark.parametrize("note, reason", [
    ("candidates map to different behaviours", "ambiguous"),
    ("no robot behaviour from the candidates", "no robot behaviour"),
    ("no learned state matches the observation", "no match"),
    ("dynamic matching filtered out every static match; matching statically at the next key frame", "dynamic filter"),
    ("", "other"),
])
def test_wait_reasons(note: str, reason: str) -> None:
    assert wait_reason(note) == reason


@pytest.mark.parametrize("note, kind", [
    ("every candidate is a state where another agent acts, and none has acted for longer than the demonstrations "
     "took (s16 stale)", "another agent's state, none acting"),
    ("set aside as stale (no other agent acted as there): s12, s13", "candidates set aside as stale"),
    ("gave up on position(slot=0) after 3 failed attempts: unreachable", "gave up on a behaviour"),
    ("release just ended; waiting for the observation to change", "a behaviour just ended"),
    ("", "no note"),
    ("the worker acts here", "the worker acts here"),
    ("x" * 80, "x" * 59 + "…"),
])
def test_other_waits_are_told_apart(note: str, kind: str) -> None:
    assert wait_reason(note) == "other" and other_wait(note) == kind


def test_other_waiting_is_counted_by_kind() -> None:
    stale = "every candidate is a state where another agent acts, and none has acted for longer than the demos"
    ticks = [tick(0.0, note=stale), tick(2.0, note=""), tick(2.5, note="candidates map to different behaviours"),
             tick(3.0, note=stale), tick(4.0)]
    summary = run(ticks, {"success": False, "reason": "timeout"})
    assert summary.waited == {"other": 3.5, "ambiguous": 0.5}
    assert summary.waited_other == {"another agent's state, none acting": 3.0, "no note": 0.5}
    assert summary.to_json()["waited_other"] == summary.waited_other
    assert "waited_other" not in run(ticks[2:3] + [tick(5.0)], {"success": False, "reason": "timeout"}).to_json()


@pytest.mark.parametrize("k, n, lo, hi", [(16, 18, 0.672, 0.969), (14, 20, 0.481, 0.855), (0, 4, 0.0, 0.490),
                                           (20, 20, 0.839, 1.0)])
def test_wilson(k: int, n: int, lo: float, hi: float) -> None:
    low, high = wilson(k, n)
    assert low == pytest.approx(lo, abs=1e-3)
    assert high == pytest.approx(hi, abs=1e-3)


def test_a_run_log_file_is_summarised_and_a_cut_last_line_skipped(tmp_path) -> None:
    import json

    path = tmp_path / "run.jsonl"
    records = [{"kind": "runlog"}, tick(0.0, note="candidates map to different behaviours"), tick(3.0),
               {"kind": "outcome", "success": False, "reason": "timeout"}]
    path.write_text("".join(json.dumps(r) + "\n" for r in records) + '{"kind": "tick", "t": 4', encoding="utf-8")
    summary = summarise_runlog(path)
    assert summary.ticks == 2 and summary.waited == {"ambiguous": 3.0}
    assert summary.classify()[0] == "deadlock"
