"""The correction loop of an experiment (``sim.experiment.corrections``) on an in-process engine whose jobs are
fakes: a demonstration copies the shipped recording, an episode succeeds by a rule of its round and subject, a run
under takeover writes a correction cut out of the demonstration. What is checked is the runner's logic: which jobs
run, what each round's policy is learned from, the records, ``--resume`` and the results table."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from executive.learning import is_correction, learn
from executive.policy import dump_policy, load_policy
from executive.recording import read_recording
from sim.experiment.config import load_config
from sim.experiment.results import markdown, summarise
from sim.experiment.runner import Runner

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "policies" / "panel_installation" / "demonstration.jsonl"

CONFIG = """\
name: loop
task: panel_installation
demonstrations:
  - subjects: [0]
    seeds: [1]
policies:
  each: false
  merged:
    m: all
corrections:
  policy: m
  takeover_after: 3.0
  rounds:
    - {subjects: 10..13, seed_start: 100, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
    - {subjects: 20..23, seed_start: 200}
    - {subjects: 30..33, seed_start: 300}
"""


def succeeds(job: Mapping[str, Any]) -> bool:
    """The fake episode's outcome: round R's policy succeeds with the subjects whose index mod 4 is below R + 1."""
    return int(job["subject"]) % 4 <= int(str(job["policy"]).rsplit("_r", 1)[1])


def correction_of(target: Path) -> None:
    """A correction recording cut out of the shipped demonstration (from the robot's second call to the end)."""
    lines = [json.loads(x) for x in DEMO.read_text(encoding="utf-8").splitlines()]
    header, rest = lines[0], lines[1:]
    t0 = [r for r in rest if r["kind"] == "behaviour"][1]["t"]
    kept = [r for r in rest if r.get("t", 0.0) >= t0]
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text("\n".join(json.dumps(r) for r in [{**header, "purpose": "correction"}, *kept]) + "\n",
                      encoding="utf-8")


def fake_job(job: Mapping[str, Any]) -> dict[str, Any]:
    if job["kind"] == "record":
        Path(job["recording"]).parent.mkdir(parents=True, exist_ok=True)
        Path(job["recording"]).write_text(DEMO.read_text(encoding="utf-8"), encoding="utf-8")
        policy, _ = learn([job["recording"]])
        return {"success": True, "class": "success", "demo_success": True, "policy_text": dump_policy(policy)}
    assert job["kind"] == "episode"
    if job.get("takeover"):
        assert job["takeover"] == {"operator": "scripted", "after": 3.0} and not succeeds(job)
        taken = int(job["subject"]) % 2 == 1  # the even subjects' episodes end before anyone takes over
        if taken:
            correction_of(Path(job["correction"]))
        return {"success": taken, "class": "success" if taken else "deadlock",
                "correction": job["correction"] if taken else None, "takeovers": [{"start": 1.0}] if taken else []}
    ok = succeeds(job)
    return {"success": ok, "class": "success" if ok else "deadlock", "sim_time": 10.0, "safety_violations": 0}


class InProcess:
    """An engine running :func:`fake_job` at submit, one job at a time; remembers every job it ran."""

    capacity = 1

    def __init__(self) -> None:
        self.done: list[tuple[Mapping[str, Any], dict[str, Any]]] = []
        self.jobs: list[Mapping[str, Any]] = []

    def submit(self, job: Mapping[str, Any]) -> None:
        self.jobs.append(job)
        self.done.append((job, fake_job(job)))

    def running(self) -> int:
        return len(self.done)

    def wait(self) -> list[tuple[Mapping[str, Any], dict[str, Any]]]:
        out, self.done = self.done, []
        return out

    def close(self) -> None:
        pass


def run(config_path: Path, folder: Path, *, resume: bool = False) -> tuple[Runner, InProcess]:
    engine = InProcess()
    runner = Runner(load_config(config_path), folder, engine, resume=resume)
    runner.run()
    runner.close()
    return runner, engine


@pytest.fixture()
def config_path(tmp_path: Path) -> Path:
    path = tmp_path / "loop.yaml"
    path.write_text(CONFIG, encoding="utf-8")
    return path


def test_each_round_evaluates_corrects_its_failures_and_learns_the_next_policy(config_path: Path,
                                                                              tmp_path: Path) -> None:
    folder = tmp_path / "out"
    runner, engine = run(config_path, folder)
    kinds = [(j.get("set"), bool(j.get("takeover"))) for j in engine.jobs if j["kind"] == "episode"]
    # Round 0: 4 episodes, 3 failures run again; round 1: 4, 2 again; round 2 (the last): 4, none again.
    assert kinds == ([("correction_round_0", False)] * 4 + [("correction_round_0", True)] * 3
                     + [("correction_round_1", False)] * 4 + [("correction_round_1", True)] * 2
                     + [("correction_round_2", False)] * 4)
    records = runner.results.records
    episodes = [r for r in records.values() if r["kind"] == "episode"]
    assert {r["policy"] for r in episodes if r["set"] == "correction_round_1"} == {"m_r1"}
    assert "correction_round_0/m_r0/s11/seed101/own/a0" in records
    runs = {k: r for k, r in records.items() if r["kind"] == "correction"}
    assert sorted(runs) == sorted(["correction_round_0/m_r0/s10/seed100/own/takeover",
                                   "correction_round_0/m_r0/s11/seed101/own/takeover",
                                   "correction_round_0/m_r0/s13/seed103/own/takeover",
                                   "correction_round_1/m_r1/s22/seed202/own/takeover",
                                   "correction_round_1/m_r1/s23/seed203/own/takeover"])
    # Same subject, seed and faults as the failed episode; the correction under DIR/corrections/ (odd subjects).
    again = next(j for j in engine.jobs if j["key"] == "correction_round_0/m_r0/s11/seed101/own/takeover")
    first = next(j for j in engine.jobs if j["key"] == "correction_round_0/m_r0/s11/seed101/own/a0")
    assert {k: again[k] for k in ("subject", "seed", "faults", "policy_text")} == {
        k: first[k] for k in ("subject", "seed", "faults", "policy_text")}
    collected = sorted(Path(r["correction"]).name for r in runs.values() if r["correction"])
    assert collected == ["correction_round_0__m_r0__s11__seed101__own__takeover.jsonl",
                         "correction_round_0__m_r0__s13__seed103__own__takeover.jsonl",
                         "correction_round_1__m_r1__s23__seed203__own__takeover.jsonl"]
    assert all(Path(r["correction"]).parent == folder / "corrections" for r in runs.values() if r["correction"])
    assert all(is_correction(read_recording(folder / "corrections" / name)) for name in collected)
    # Each round's policy: learned from the demonstration plus every correction so far.
    learned = {r["round"]: r for r in records.values() if r["kind"] == "correction_policy"}
    assert [(learned[r]["policy"], learned[r]["demonstrations"], learned[r]["corrections"]) for r in range(3)] == [
        ("m_r0", 1, 0), ("m_r1", 1, 2), ("m_r2", 1, 3)]
    assert learned[0]["path"] == str(folder / "policies" / "m.yaml")
    for r in (1, 2):
        path = folder / "policies" / f"m_r{r}.yaml"
        assert learned[r]["path"] == str(path)
        model = load_policy(path).models[0]
        assert (learned[r]["states"], learned[r]["transitions"]) == (len(model.states), len(model.transitions))
        seen = {p.recording for t in model.transitions for p in t.seen}
        assert sum(1 for s in seen if "corrections" in s) == learned[r]["corrections"]
    by_round = [next(j for j in engine.jobs if j.get("set") == f"correction_round_{r}")["policy_text"]
                for r in range(3)]
    assert by_round[0] == runner.policy_text["m"] and by_round[1] == (folder / "policies" / "m_r1.yaml").read_text()


def test_the_results_print_success_per_round(config_path: Path, tmp_path: Path) -> None:
    runner, _ = run(config_path, tmp_path / "out")
    summary = summarise(runner.config, list(runner.results.records.values()), None)
    rounds = summary["corrections"]
    assert [(r["policy"], r["first_attempt"]["successes"], r["first_attempt"]["n"], r["corrected"],
             r["corrections"]) for r in rounds] == [("m_r0", 1, 4, 3, 2), ("m_r1", 2, 4, 2, 1), ("m_r2", 3, 4, 0, 0)]
    md = markdown(summary)
    assert "## Correction rounds" in md
    s1 = rounds[1]
    row = (f"| 1 | m_r1 | {s1['states']} / {s1['transitions']} | 4 | 2/4 (50%) | 15–85% | 2 (1) | 1 |")
    assert row in md, md
    assert "| 2 | m_r2 |" in md and "| — (last round) | — |" in md
    assert "| correction_round_0 | m_r0 | 1 | 1/4 (25%) |" in md  # the round's set in the evaluation sets table
    assert summary["episodes"] == 12 and summary["failure_classes"] == {"deadlock": 6}


@pytest.mark.parametrize("kept", [0, 9, 17])
def test_resume_runs_only_what_is_missing_and_gives_the_same_rounds(config_path: Path, tmp_path: Path,
                                                                    kept: int) -> None:
    whole, whole_engine = run(config_path, tmp_path / "whole")
    folder = tmp_path / "cut"
    run(config_path, folder)
    results = folder / "episodes.jsonl"
    lines = results.read_text(encoding="utf-8").splitlines(keepends=True)
    results.write_text("".join(lines[:kept]), encoding="utf-8")  # a run killed after `kept` records
    resumed, engine = run(config_path, folder, resume=True)
    assert len(engine.jobs) == len(whole_engine.jobs) - sum(
        1 for line in lines[:kept] if json.loads(line)["kind"] in ("demonstration", "episode", "correction"))

    def rounds(runner: Runner) -> list[Any]:
        return summarise(runner.config, list(runner.results.records.values()), None)["corrections"]

    assert rounds(resumed) == rounds(whole)
    assert (folder / "policies" / "m_r2.yaml").read_text() == (tmp_path / "whole" / "policies" / "m_r2.yaml"
                                                              ).read_text().replace(str(tmp_path / "whole"),
                                                                                    str(folder))
