"""The run log reader: a small example, and every problem named as FILE:LINE."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.runlog import RunLogError, read_runlog
from executive.runtime import RunLogWriter
from executive.team import AgentLog

# A short run: the worker brings the panel, the robot grasps it, positions it, is halted by the separation guard
# while the worker walks up, resumes, and the run ends.
RECORDS = [
    {"kind": "runlog", "format": "wrc-run/1", "policy": "policies/panel_installation/policy.yaml",
     "guards": "policies/panel_installation/guards.yaml", "task": "panel_installation", "subject": 3, "seed": 7,
     "tick_hz": 2},
    {"kind": "tick", "t": 0.0, "observed": ["worker", "robot", "panel_0"], "relations": [["contact", "floor", "robot"]],
     "static": ["s0"], "dynamic": ["s0"], "decision": "wait", "note": "the worker acts here", "active": None,
     "guards": {"separation": True}, "statuses": {"wrc executive": "RUNNING", "act": "RUNNING", "wait": "RUNNING"},
     "feedback": "the worker acts here", "worker": "carrying the panel"},
    {"kind": "tick", "t": 0.5, "decision": "wait", "note": "the worker acts here", "active": None,
     "guards": {"separation": True}, "statuses": {"wait": "RUNNING"}, "worker": "carrying the panel"},
    {"kind": "tick", "t": 1.0, "decision": "grasp", "active": "grasp", "guards": {"separation": True},
     "statuses": {"wrc executive": "RUNNING", "act": "RUNNING", "grasp": "RUNNING", "wait": "INVALID"},
     "worker": "holding the panel at the cup"},
    {"kind": "event", "t": 1.0, "event": "skill_started", "behaviour": "grasp", "detail": ""},
    {"kind": "event", "t": 1.5, "event": "skill_succeeded", "behaviour": "grasp", "detail": "done"},
    {"kind": "tick", "t": 1.5, "decision": "position", "active": "position", "guards": {"separation": True},
     "statuses": {"position": "RUNNING", "guard: separation": "RUNNING", "wait": "INVALID"},
     "worker": "holding the panel at the cup"},
    {"kind": "event", "t": 1.5, "event": "skill_started", "behaviour": "position", "detail": ""},
    {"kind": "event", "t": 2.0, "event": "guard_false", "behaviour": "position",
     "detail": "separation: false: worker_robot_distance = 0.8 m < 1.065 m"},
    {"kind": "event", "t": 2.0, "event": "skill_halted", "behaviour": "position", "detail": "braking"},
    {"kind": "tick", "t": 2.0, "decision": "position", "active": "position", "guards": {"separation": False},
     "statuses": {"position": "FAILURE", "guard: separation": "FAILURE", "wait": "RUNNING"},
     "feedback": "guard false", "worker": "walking to the wall"},
    {"kind": "tick", "t": 2.5, "decision": "position", "active": "position", "guards": {"separation": True},
     "statuses": {"position": "RUNNING", "guard: separation": "RUNNING", "wait": "INVALID"}, "worker": None},
    {"kind": "event", "t": 2.5, "event": "skill_resumed", "behaviour": "position", "detail": ""},
    {"kind": "event", "t": 3.0, "event": "skill_succeeded", "behaviour": "position", "detail": "done"},
    {"kind": "tick", "t": 3.0, "decision": "wait", "note": "candidates map to different behaviours", "active": None,
     "guards": {"separation": True}, "statuses": {"wait": "RUNNING"}, "worker": "nailing"},
    {"kind": "outcome", "t": 3.5, "success": True, "reason": "panel installed", "panels": 1},
]
RUNLOG_TEXT = "".join(json.dumps(r) + "\n" for r in RECORDS)


def write_team_log(path: Path) -> Path:
    """A two-robot run log as a team writes it (``executive.team.AgentLog``): the example's ticks and events for
    ``ugv``, the same with guard ``gap`` for ``arm``, one outcome; no worker (there is none in the window task)."""
    log = RunLogWriter(path, task="window_installation", agents=["ugv", "arm"], seed=3, tick_hz=2)
    agents = {"ugv": AgentLog(log, "ugv"), "arm": AgentLog(log, "arm")}
    for rec in ({k: v for k, v in r.items() if k != "worker"} for r in RECORDS[1:-1]):
        agents["ugv"].write(rec)
        agents["arm"].write({**rec, "guards": {"gap": v for v in rec.get("guards", {}).values()}}
                            if rec["kind"] == "tick" else rec)
    log.write(RECORDS[-1])
    log.close()
    return path


def write(tmp_path: Path, text: str, name: str = "run.jsonl") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_example_reads_whole(tmp_path: Path) -> None:
    log = read_runlog(write(tmp_path, RUNLOG_TEXT))
    assert log.header.task == "panel_installation" and log.header.tick_hz == 2.0
    assert log.header.extra["subject"] == 3 and log.header.extra["seed"] == 7
    assert len(log.ticks) == 7 and len(log.events) == 7
    assert log.ticks[0].worker == "carrying the panel" and log.ticks[0].relations == (("contact", "floor", "robot"),)
    assert log.outcome is not None and log.outcome.success and log.outcome.extra == {"panels": 1}
    assert log.guard_names() == ["separation"]
    assert (log.start, log.end) == (0.0, 3.5)
    assert not log.warnings


def test_a_team_log_is_read_per_robot(tmp_path: Path) -> None:
    log = read_runlog(write_team_log(tmp_path / "team.jsonl"))
    assert log.agents() == ["ugv", "arm"] and len(log.ticks) == 14 and len(log.events) == 14
    ugv, arm = log.of("ugv"), log.of("arm")
    assert {x.agent for x in ugv.ticks + ugv.events} == {"ugv"} and len(ugv.ticks) == 7 and len(ugv.events) == 7
    assert ugv.guard_names() == ["separation"] and arm.guard_names() == ["gap"]
    assert ugv.outcome == arm.outcome == log.outcome and log.outcome is not None and log.outcome.success
    single = read_runlog(write(tmp_path, RUNLOG_TEXT))
    assert single.agents() == [] and {x.agent for x in single.ticks + single.events} == {None}


def test_tick_at_is_the_last_tick_at_or_before_the_time(tmp_path: Path) -> None:
    log = read_runlog(write(tmp_path, RUNLOG_TEXT))
    assert log.tick_at(2.2).t == 2.0
    assert log.tick_at(2.0).statuses["guard: separation"] == "FAILURE"
    assert log.tick_at(-5).t == 0.0
    assert log.tick_at(99).t == 3.0


def test_a_malformed_line_is_named_by_file_and_line(tmp_path: Path) -> None:
    lines = RUNLOG_TEXT.splitlines()
    lines[2] = '{"kind": "tick", "t": 0.5, "decision": '
    path = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(RunLogError) as err:
        read_runlog(path)
    assert err.value.problems == [f"{path}:3: line: expected one JSON object, found \"invalid JSON (Expecting value "
                                  f"at column 40)\""]


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    lines = RUNLOG_TEXT.splitlines()
    bad_status = dict(RECORDS[3], statuses={"grasp": "DONE"})
    backwards = dict(RECORDS[5], t=0.2)
    lines[3] = json.dumps(bad_status)
    lines[5] = json.dumps(backwards)
    lines[6] = json.dumps({"kind": "tick", "t": 1.5, "decision": 3, "guards": {"separation": "yes"}})
    path = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(RunLogError) as err:
        read_runlog(path)
    text = "\n".join(err.value.problems)
    assert f"{path}:4: statuses.grasp: expected one of RUNNING, SUCCESS, FAILURE, INVALID, found \"DONE\"" in text
    assert f"{path}:6: t: expected time not going backwards (>= 1.0), found 0.2" in text
    assert f"{path}:7: decision: expected a behaviour name or \"wait\", found 3" in text
    assert f"{path}:7: guards: expected an object {{guard name: true | false}}" in text


def test_an_event_may_carry_an_observation_time_before_the_tick_written_before_it(tmp_path: Path) -> None:
    # The safety layer's events are stamped with the latest observation's time (the camera's 10 Hz), which is up to
    # a camera period before the tick (30 Hz) written just before them; time goes forward within each kind.
    lines = RUNLOG_TEXT.splitlines()
    lines.insert(4, json.dumps({"kind": "event", "t": 0.9, "event": "safety_speed", "behaviour": "grasp",
                                "detail": "speed override 1 -> 0.5"}))
    lines[5] = json.dumps(dict(RECORDS[4], t=0.95))
    log = read_runlog(write(tmp_path, "\n".join(lines) + "\n"))
    assert [(e.t, e.event) for e in log.events][:2] == [(0.9, "safety_speed"), (0.95, "skill_started")]
    lines[5] = json.dumps(dict(RECORDS[4], t=0.85))  # before the event before it: refused
    path = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(RunLogError) as err:
        read_runlog(path)
    assert err.value.problems == [f"{path}:6: t: expected time not going backwards (>= 0.9), found 0.85"]


def test_the_header_comes_first(tmp_path: Path) -> None:
    path = write(tmp_path, "\n".join(RUNLOG_TEXT.splitlines()[1:]) + "\n")
    with pytest.raises(RunLogError, match=r"run.jsonl:1: kind: expected \"runlog\" on the first record"):
        read_runlog(path)
    path = write(tmp_path, RUNLOG_TEXT.replace("wrc-run/1", "wrc-run/9"), "v9.jsonl")
    with pytest.raises(RunLogError, match=r"v9.jsonl:1: format: expected \"wrc-run/1\", found \"wrc-run/9\""):
        read_runlog(path)
    with pytest.raises(RunLogError, match="empty file"):
        read_runlog(write(tmp_path, "", "empty.jsonl"))


def test_a_truncated_last_line_is_a_warning(tmp_path: Path) -> None:
    log = read_runlog(write(tmp_path, RUNLOG_TEXT + '{"kind": "tick", "t": 4.0, "deci'))
    assert len(log.ticks) == 7
    assert log.warnings == [f"{tmp_path / 'run.jsonl'}:{len(RECORDS) + 1}: truncated last line ignored "
                            "(the run was interrupted)"]


def test_a_second_outcome_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, RUNLOG_TEXT + json.dumps(RECORDS[-1]) + "\n")
    with pytest.raises(RunLogError, match=rf"{len(RECORDS) + 1}: kind: expected a single outcome \(the first is on "
                                          rf"line {len(RECORDS)}\)"):
        read_runlog(path)


def test_a_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="nope.jsonl: no such run log"):
        read_runlog(tmp_path / "nope.jsonl")
