"""Shared fixtures: one built world per test module, and recordings made once per session."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from sim.episode import Episode
from sim.operator import ScriptedOperator
from sim.recorder import open_writer, record_episode
from sim.subject import Subject


@pytest.fixture(scope="module")
def episode() -> Iterator[Episode]:
    with Episode("panels", panels=1) as ep:
        yield ep


def record(path: Path, subject: Subject, seed: int, panels: int = 1) -> None:
    """Record one scripted demonstration in a fresh world."""
    with Episode("panels", panels=panels) as ep:
        ep.reset(subject, seed=seed)
        record_episode(ep, open_writer(path, ep, seed=seed), ScriptedOperator)


@pytest.fixture(scope="session")
def default_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A clean panel_first demonstration (subject 0, seed 1)."""
    path = tmp_path_factory.mktemp("rec") / "default.jsonl"
    record(path, Subject.draw(0, 1, "panel_first").plain(), seed=1)
    return path
