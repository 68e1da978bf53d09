"""Recordings: deterministic, readable by executive.recording, still readable when interrupted."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from executive.recording import read_recording
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import ScriptedOperator
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.subject import Subject

from .conftest import record


def test_same_subject_and_seed_give_byte_identical_recordings(tmp_path: Path, default_recording: Path) -> None:
    again = tmp_path / "again.jsonl"
    record(again, Subject.draw(0, 1, "panel_first").plain(), seed=1)
    assert again.read_bytes() == default_recording.read_bytes()


def test_recording_is_read_by_the_executive(default_recording: Path) -> None:
    rec = read_recording(default_recording)
    assert rec.header.robot == "robot" and "panel_0" in rec.header.vocabulary.entities
    assert [b.name for b in rec.behaviours] == ["grasp", "position", "release", "reposition"]
    assert rec.behaviours[1].params == {"slot": 0}
    assert any(f.observed for f in rec.frames)
    outcome = [o for o in rec.others if o["kind"] == "outcome"]
    # The panel goes up; whether the robot then gets home depends on where the worker stands (docs/safety.md).
    assert outcome and outcome[0]["reason"] in ("success", "timeout"), outcome
    assert all(p["ok"] for p in outcome[0]["panels"]) and outcome[0]["safety_violations"] == 0, outcome


class _Interrupting:
    def __init__(self, episode: Episode, on_call: Any) -> None:
        self.inner = ScriptedOperator(episode, on_call)
        self.ticks = 0

    def tick(self, graph: Any) -> None:
        self.ticks += 1
        if self.ticks == 60:
            raise KeyboardInterrupt
        self.inner.tick(graph)


def test_an_interrupted_recording_is_readable(tmp_path: Path) -> None:
    path = tmp_path / "cut.jsonl"
    with Episode("panel_installation", panels=1) as ep:
        ep.reset(Subject.draw(4, 0), seed=0)
        outcome = record_episode(ep, open_writer(path, ep), _Interrupting)
    assert outcome.reason.value == "interrupted"
    rec = read_recording(path)
    assert rec.others[-1]["reason"] == "interrupted" and len(rec.frames) >= 59
    text = path.read_text()
    crashed = tmp_path / "crashed.jsonl"
    crashed.write_text(text[: len(text) - 40])  # a crash in the middle of the last line
    rec = read_recording(crashed)
    assert rec.warnings and rec.frames
