"""The local engine: results come back, a hung job is killed, a crashed worker is replaced, the rest goes on."""

from __future__ import annotations

from typing import Any

import pytest

from sim.experiment.engine import LocalEngine, make_engine

TARGET = "tests.sim.experiment_jobs:test_job"


def drain(engine: LocalEngine, jobs: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    results: dict[str, dict[str, Any]] = {}
    queue = list(jobs)
    while queue or engine.running():
        while queue and engine.running() < engine.capacity:
            engine.submit(queue.pop(0))
        for job, result in engine.wait():
            results[job["key"]] = result
    return results


def test_jobs_run_in_parallel_workers() -> None:
    engine = LocalEngine(2, wall_seconds=30, target=TARGET)
    try:
        results = drain(engine, [{"key": f"k{i}", "action": "ok"} for i in range(6)])
    finally:
        engine.close()
    assert sorted(results) == [f"k{i}" for i in range(6)]
    assert all(r["class"] == "success" and r["echo"] == k for k, r in results.items())
    assert len({r["pid"] for r in results.values()}) == 2


def test_a_hung_job_is_killed_and_a_crash_is_recorded_and_the_rest_goes_on() -> None:
    # The wall limit runs from the submit, so it also covers starting a worker process (the crashed one's
    # replacement starts cold): ~0.5 s on a loaded machine, more beside other test processes (pytest -n).
    engine = LocalEngine(2, wall_seconds=5, target=TARGET)
    try:
        results = drain(engine, [{"key": "hang", "action": "sleep", "seconds": 60},
                                 {"key": "crash", "action": "crash"},
                                 {"key": "after1", "action": "ok"}, {"key": "after2", "action": "ok"}])
    finally:
        engine.close()
    assert results["hang"]["class"] == "hung"
    assert "wall limit of 5 s" in results["hang"]["why"]
    assert results["crash"]["class"] == "crashed"
    assert "exit code 3" in results["crash"]["why"]
    assert results["after1"]["class"] == results["after2"]["class"] == "success"


def test_submit_beyond_capacity_is_refused() -> None:
    engine = LocalEngine(1, wall_seconds=30, target=TARGET)
    try:
        engine.submit({"key": "a", "action": "sleep", "seconds": 0.5})
        with pytest.raises(RuntimeError, match="busy"):
            engine.submit({"key": "b", "action": "ok"})
        assert [j["key"] for j, _ in engine.wait()] == ["a"]
    finally:
        engine.close()


def test_engine_names() -> None:
    with pytest.raises(ValueError, match="unknown engine 'spark'"):
        make_engine("spark", jobs=1, wall_seconds=1)
    with pytest.raises(ValueError, match="--address is for --engine ray"):
        make_engine("local", jobs=1, wall_seconds=1, address="127.0.0.1:6379")
