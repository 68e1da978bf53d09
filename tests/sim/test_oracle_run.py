"""The oracle in the panel world: it only observes (the run log of an episode is the same with it, but for its own
fields), and on a clean episode it agrees with the executive."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from sim.panel_installation.run import compile_for, run_episode, shipped
from sim.panel_installation.worker import Subject

SIM_SECONDS = 20.0
"""Long enough for the grasp and the position of the shipped policy with subject 0, seed 3."""


def records(path: Path) -> list[dict[str, Any]]:
    """The run log's records without the oracle's (its tick fields and its summary record)."""
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        rec = json.loads(line)
        if rec["kind"] != "oracle":
            out.append({k: v for k, v in rec.items() if k != "oracle"})
    return out


def test_the_oracle_only_observes_and_agrees_on_a_clean_episode(tmp_path: Path) -> None:
    compiled = compile_for(shipped("policy.yaml"), shipped("guards.yaml"), None)
    logs = {}
    results = {}
    for oracle in (False, True):  # each in a world of its own (a reused world is not bit-for-bit the same)
        logs[oracle] = tmp_path / f"run_{oracle}.jsonl"
        results[oracle] = run_episode(compiled, subject=Subject.draw(0, 3), seed=3,
                                      log_path=logs[oracle], max_time=SIM_SECONDS, oracle=oracle)
    assert records(logs[False]) == records(logs[True])
    assert results[False].oracle is None
    summary = results[True].oracle
    assert summary is not None
    with_oracle = [json.loads(line) for line in logs[True].read_text(encoding="utf-8").splitlines()]
    ticks = [r for r in with_oracle if r["kind"] == "tick"]
    assert len(ticks) == summary["ticks"] == results[True].ticks
    assert all(set(r["oracle"]) >= {"decision", "dynamic", "agree"} for r in ticks)
    started = {r["behaviour"] for r in with_oracle if r.get("event") == "skill_started"}
    assert {"grasp", "position"} <= started
    # 97.2% on this episode under the strict referee
    assert summary["agree_rate"] >= 0.95, summary
    assert summary["releases_where_oracle_waits"]["ticks"] == 0
    (logged,) = [r for r in with_oracle if r["kind"] == "oracle"]
    assert {k: v for k, v in logged.items() if k not in ("kind", "t")} == summary
    assert summary["waited_where_oracle_acts"]["seconds"] == pytest.approx(
        summary["waited_where_oracle_acts"]["ticks"] / 30.0)
