"""``wrc experiment`` end to end on the smoke config: the table, nothing lost on kill -9, the same table on resume,
and the Ray engine (a local Ray instance) giving the same results as the local pool."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from executive.cli import main

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "smoke.yaml"
WRC = [sys.executable, "-c", "import sys; from executive.cli import main; sys.exit(main())"]


def comparable(folder: Path) -> dict[str, Any]:
    """What must not depend on how the run went: everything but timings and paths."""
    summary = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    for key in ("timing", "job_wall_seconds", "config"):
        summary.pop(key)
    for failed in summary["failed"]:
        failed.pop("runlog")
    return summary


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("smoke")
    assert main(["experiment", str(SMOKE), "-o", str(folder), "--quiet", "--jobs", "2"]) == 0
    return folder


def test_smoke_results(smoke: Path) -> None:
    """The results add up the episodes as they came out (the figures themselves are the experiment's business)."""
    summary = json.loads((smoke / "results.json").read_text(encoding="utf-8"))
    table = summary["table"]
    records = [json.loads(line) for line in (smoke / "episodes.jsonl").read_text(encoding="utf-8").splitlines()]
    (demo,) = [r for r in records if r["kind"] == "demonstration"]
    episodes = [r for r in records if r["kind"] == "episode"]
    own = [r for r in episodes if r["set"] == "demonstrator"]
    feasible = any(r["success"] for r in own)
    assert table["feasible"]["n"] == 1 and table["feasible"]["successes"] == int(feasible)
    assert table["representative"] == ("s00_seed1" if feasible else None)
    assert summary["sets"]["demonstrator"]["first_attempt"]["successes"] == int(own[0]["success"])
    new = [r for r in episodes if r["set"] == "new_subjects"]
    assert summary["sets"]["new_subjects"]["first_attempt"]["n"] == (2 if feasible else 0) == len(new)
    failed = [r for r in episodes if not r["success"]]
    assert (summary["failure_classes"] == {}) == (not failed) and (summary["failed"] == []) == (not failed)
    assert summary["safety"]["ssm_violations"] == sum(r["safety_violations"] for r in episodes) == 0
    assert all(r["referee"]["violations"] == r["safety_violations"] for r in episodes)
    assert len({r["config_hash"] for r in records}) == 1
    assert demo["demo_outcome"] in ("success", "timeout", "deadlock", "skill_failure", "safety_stop")
    assert (smoke / "policies" / "s00_seed1.yaml").is_file() and (smoke / "demos" / "s00_seed1.jsonl").is_file()
    for r in episodes:  # run logs of the failures only (keep_runlogs: failures)
        assert (r["runlog"] is None) == r["success"] and (r["runlog"] is None or Path(r["runlog"]).is_file())
    md = (smoke / "results.md").read_text(encoding="utf-8")
    assert "| feasible single-demonstration policies | 18/20 (90%) | " in md
    assert "## Referee: speed and separation, the robot and its load" in md
    for name in ("success.png", "time_to_complete.png", "waiting.png", "results.csv"):
        assert (smoke / name).stat().st_size > 0
    # The oracle ran beside every episode: its figures per set add up the episodes' own.
    episodes = [r for r in records if r["kind"] == "episode"]
    assert all(r["oracle"]["ticks"] == r["ticks"] for r in episodes)
    oracle = summary["oracle"]
    sets = {r["set"] for r in episodes}
    assert set(oracle) == sets == set(summary["referee"])
    for name in sets:
        assert oracle[name]["episodes"] == sum(1 for r in episodes if r["set"] == name)
        assert oracle[name]["ticks"] == sum(r["ticks"] for r in episodes if r["set"] == name)
    assert "## Oracle: decisions checked against the truth" in md
    assert md.count("| demonstrator | 1 | ") == 2  # its rows in the referee's and the oracle's tables


def test_existing_results_need_resume_and_the_same_config(smoke: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", str(SMOKE), "-o", str(smoke), "--quiet"]) == 2
    assert "pass --resume" in capsys.readouterr().err
    other = tmp_path / "other.yaml"
    other.write_text(SMOKE.read_text(encoding="utf-8").replace("seed_start: 7", "seed_start: 8"), encoding="utf-8")
    assert main(["experiment", str(other), "-o", str(smoke), "--quiet", "--resume"]) == 2
    assert "written by another config" in capsys.readouterr().err
    # Resuming a finished experiment runs nothing and gives the same table.
    before = comparable(smoke)
    assert main(["experiment", str(SMOKE), "-o", str(smoke), "--quiet", "--resume"]) == 0
    assert "0 job(s)" in capsys.readouterr().out
    assert comparable(smoke) == before


def test_kill_minus_nine_then_resume_gives_the_same_table(smoke: Path, tmp_path: Path) -> None:
    folder = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([*WRC, "experiment", str(SMOKE), "-o", str(folder), "--quiet", "--jobs", "1"],
                            cwd=ROOT, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    results = folder / "episodes.jsonl"
    deadline = time.monotonic() + 900  # a wait, not a timing check: on a loaded machine the records come slowly
    while time.monotonic() < deadline and proc.poll() is None:
        if results.is_file() and len(results.read_text(encoding="utf-8").splitlines()) >= 2:
            break
        time.sleep(0.1)
    assert proc.poll() is None, "the experiment ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    kept = results.read_text(encoding="utf-8").splitlines()
    assert 2 <= len(kept) < 4
    with open(results, "a", encoding="utf-8") as handle:
        handle.write('{"config_hash": "cut by the ki')  # a record half written when the kill came
    assert main(["experiment", str(SMOKE), "-o", str(folder), "--quiet", "--resume", "--jobs", "2"]) == 0
    lines = results.read_text(encoding="utf-8").splitlines()
    assert lines[:len(kept)] == kept  # nothing written before was lost or changed
    assert comparable(folder) == comparable(smoke)


TINY = """\
name: tiny
task: panel_installation
limits: {idle_stop: 10.0, wall_seconds: 900}  # generous: a loaded machine starts Ray workers slowly
demonstrations:
  - {subjects: 0, seeds: [1], plain: true}
evaluations:
  - {name: demonstrator, subjects: demonstrator, seed_offset: 0, plain: true}
  - {name: new, policies: representative, subjects: [3], seed_start: 7, strategy: two_then_two}
"""


def test_ray_engine_gives_the_same_results_as_the_local_pool(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    config = tmp_path / "tiny.yaml"
    config.write_text(TINY, encoding="utf-8")
    assert main(["experiment", str(config), "-o", str(tmp_path / "local"), "--quiet", "--jobs", "2"]) == 0
    assert main(["experiment", str(config), "-o", str(tmp_path / "ray"), "--quiet", "--jobs", "2",
                 "--engine", "ray"]) == 0
    assert comparable(tmp_path / "ray") == comparable(tmp_path / "local")
    assert comparable(tmp_path / "ray")["episodes"] >= 1  # the demonstrator's (and the new subject's, if feasible)


NEVER_PRESENTS = """\
name: never_presents
description: picks the panel up and waits for the robot to take it, without ever presenting it at the cup
release_after_nails: 4
steps:
  - walk: [aisle, table]
  - pick: {object: panel, hand: right}
  - wait: robot_attached
"""

STUCK = """\
name: stuck
task: panel_installation
limits: {idle_stop: 5.0, wall_seconds: 120}
demonstrations:
  - {subjects: 0, seeds: [1], plain: true}
evaluations:
  - {name: stuck, policies: each, subjects: [3], seed_start: 7, strategy: never_presents.yaml}
"""


def test_an_authored_strategy_that_deadlocks_is_stopped_and_explained(tmp_path: Path) -> None:
    (tmp_path / "never_presents.yaml").write_text(NEVER_PRESENTS, encoding="utf-8")
    config = tmp_path / "stuck.yaml"
    config.write_text(STUCK, encoding="utf-8")
    assert main(["experiment", str(config), "-o", str(tmp_path / "out"), "--quiet", "--jobs", "1"]) == 0
    summary = json.loads((tmp_path / "out" / "results.json").read_text(encoding="utf-8"))
    assert summary["failure_classes"] == {"deadlock": 1}
    (failed,) = summary["failed"]
    assert failed["why"].startswith("robot waited ") and "stopped after 5.0 s idle" in failed["why"]
    assert "worker: waiting: robot_attached" in failed["why"]
    assert Path(failed["runlog"]).is_file()
    (row,) = summary["sets"]["stuck"]["subjects"]
    assert row["strategy"] == "never_presents" and row["class"] == "deadlock"
