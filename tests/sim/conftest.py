"""Shared fixtures: one built world per test module, and recordings made once per session."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import ScriptedOperator
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.subject import Subject


@pytest.fixture(scope="module")
def episode() -> Iterator[Episode]:
    with Episode("panel_installation", panels=1) as ep:
        yield ep


def record(path: Path, subject: Subject, seed: int, panels: int = 1) -> None:
    """Record one scripted demonstration in a fresh world."""
    with Episode("panel_installation", panels=panels) as ep:
        ep.reset(subject, seed=seed)
        record_episode(ep, open_writer(path, ep, seed=seed), ScriptedOperator)


@pytest.fixture(scope="session")
def default_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A clean panel_first demonstration (subject 0, seed 1).

    Under pytest-xdist the workers of one run share it: the first to need it records it (a minute or more of
    simulation) under a file lock in the run's temporary folder, the others wait and read it. Nothing is kept across
    runs. A recording is byte-for-byte the same in any process (tests/sim/test_recorder.py compares one made again).
    """
    def make(path: Path) -> Path:
        partial = path.with_suffix(".partial")
        record(partial, Subject.draw(0, 1, "panel_first").plain(), seed=1)
        os.replace(partial, path)
        return path

    if os.environ.get("PYTEST_XDIST_WORKER") is None:
        return make(tmp_path_factory.mktemp("rec") / "default.jsonl")
    from filelock import FileLock

    shared = tmp_path_factory.getbasetemp().parent / "shared-rec"  # the run's folder, above each worker's own
    shared.mkdir(exist_ok=True)
    path = shared / "default.jsonl"
    with FileLock(shared / "default.lock"):
        return path if path.is_file() else make(path)
