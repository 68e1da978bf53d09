"""The example task plugin ``examples/box_handover`` (installed by CI beside wrc-executive), driven from outside
through the CLI: listed by ``wrc tasks``; a demonstration recorded, learned, run by the executive and evaluated by a
tiny experiment, each step asserted on its exit code and outcome. About 50 s on two cores."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main
from executive.policy import load_policy
from sim.experiment.classify import RunSummary

pytest.importorskip("box_handover", reason="the example task is not installed (pip install -e examples/box_handover)")


def test_the_example_task_is_an_installed_plugin(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    assert "box_handover: a fixed KUKA iiwa takes a box" in out and "task files: box_handover" in out


def test_record_learn_run_and_a_tiny_experiment(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    demo, policy, log = tmp_path / "demo.jsonl", tmp_path / "policy.yaml", tmp_path / "run.jsonl"
    assert main(["record", "--task", "box_handover", "--subject", "1", "--seed", "2", "-o", str(demo)]) == 0
    records = [json.loads(line) for line in demo.read_text().splitlines()]
    assert records[0]["format"] == "wrc-demo/1" and records[-1]["kind"] == "outcome" and records[-1]["success"]
    assert [r["name"] for r in records if r["kind"] == "behaviour"] == ["pick", "install", "release", "retract"]

    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    (model,) = load_policy(policy).models
    assert list(model.behaviours) == ["pick", "install", "release+retract"]

    # The executive decides from its own observations, under the shipped guards (found beside no policy: the
    # plugin's), on a subject it has not seen.
    assert main(["run", "--task", "box_handover", "--policy", str(policy), "--subject", "3", "--seed", "4",
                 "--log", str(log), "--no-oracle"]) == 0
    run = [json.loads(line) for line in log.read_text().splitlines()]
    assert run[0]["guards"].endswith("guards.yaml") and run[-1]["kind"] == "outcome" and run[-1]["success"]
    started = [r["behaviour"] for r in run if r.get("kind") == "event" and r.get("event") == "skill_started"]
    assert started[:2] == ["pick", "install"]

    config = tmp_path / "tiny.yaml"
    config.write_text(f"name: tiny\ntask: box_handover\npolicies:\n  files: {{learned: {policy}}}\n"
                      "evaluations:\n  - {name: g, policies: [learned], subjects: [5, 6], seed_start: 7}\n",
                      encoding="utf-8")
    capsys.readouterr()
    assert main(["experiment", str(config), "-o", str(tmp_path / "out"), "--jobs", "1", "--quiet"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "out" / "results.json").read_text())
    assert summary["sets"]["g"]["first_attempt"] == {"successes": 2, "n": 2, "rate": 1.0, "ci95": [0.3424, 1.0]}
    assert "| measure | ours | 95% CI |" in printed and "paper" not in printed.split("\n\n")[1]


def test_a_tasks_own_failure_reason_is_its_own_class() -> None:
    cls, why = RunSummary().classify({"success": False, "reason": "box_dropped", "t": 12.0, "entity": "box"})
    assert (cls, why) == ("box_dropped", "box_dropped at t=12.0 s (box)")
    assert RunSummary().classify({"success": False, "reason": "timeout", "t": 40.0})[0] in ("timeout", "deadlock")
