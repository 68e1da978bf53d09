"""Faults in the window task: a suction loss during ``install`` drops the window (the outcome's ``drops`` says where
it landed), the scripted operator picks a window on the deck up again, a window on the floor ends the episode as
``window_dropped`` (class ``panel_dropped``), and ``--fault`` on ``wrc run`` and in a window experiment config."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import build_parser
from executive.recording import read_recording
from sim.experiment.config import ConfigError, load_config
from sim.faults import Fault
from sim.window_installation.plugin import episode_job
from sim.window_installation.run import record, shipped
from sim.window_installation.world import WindowWorld
from tests.sim.test_experiment_window import GOOD


@pytest.fixture(scope="module")
def world() -> WindowWorld:
    w = WindowWorld()
    yield w
    w.close()


# Seed 5: the cup lets go 1.0 s into install with the window still over the UGV (it lands flat on the deck, off the
# goal area), 3.0 s in on its way to the opening (it falls to the floor by the wall).
@pytest.mark.parametrize("after, on, success, reason, behaviours", [
    (1.0, "deck", True, "success", ["drive_to", "pick", "install", "pick", "install", "release", "retract"]),
    (3.0, "floor", False, "window_dropped", ["drive_to", "pick", "install"]),
])
def test_a_suction_loss_during_install_drops_the_window_and_the_operator_picks_it_again_from_the_deck(
        world: WindowWorld, tmp_path: Path, after: float, on: str, success: bool, reason: str,
        behaviours: list[str]) -> None:
    path = tmp_path / "demo.jsonl"
    outcome = record(world, path, seed=5, faults=[Fault("suction_loss", "install", after, 0.5)])
    assert (outcome.success, outcome.reason) == (success, reason)
    fields = outcome.record_fields()
    assert [f["fault"] for f in fields["faults"]] == ["suction_loss"]
    [drop] = fields["drops"]
    assert (drop["entity"], drop["how"], drop["on"]) == ("window", "suction_loss", on)
    assert fields["faults"][0]["t"] <= drop["t"] <= drop["landed"] <= round(outcome.t, 3)
    rec = read_recording(path)
    assert [c.name for c in rec.behaviours] == behaviours
    failures = [r for r in map(json.loads, path.read_text().splitlines()) if r["kind"] == "skill_failure"]
    assert [(r["skill"], r["agent"]) for r in failures] == [("install", "arm")]  # noted, then picked again


def test_without_faults_nothing_is_dropped(world: WindowWorld, tmp_path: Path) -> None:
    outcome = record(world, tmp_path / "demo.jsonl", seed=5)
    assert outcome.success and "drops" not in outcome.record_fields() and "faults" not in outcome.record_fields()


def test_an_executive_episode_whose_window_falls_to_the_floor_ends_classified(tmp_path: Path) -> None:
    texts = {agent: shipped(f"{agent}.yaml").read_text() for agent in ("ugv", "arm")}
    job = {"task": "window_installation", "seed": 5, "policy": "shipped", "policy_text": json.dumps(texts),
           "guards": str(shipped("guards.yaml")), "runlog": str(tmp_path / "run.jsonl"), "keep_runlogs": "all",
           "faults": [{"kind": "suction_loss", "during": "install", "after": 3.0, "seconds": 0.5}]}
    result = episode_job(job)
    assert (result["success"], result["reason"], result["class"]) == (False, "window_dropped", "panel_dropped")
    assert [(d["how"], d["on"]) for d in result["drops"]] == [("suction_loss", "floor")]
    assert result["sim_time"] < 30.0  # at the drop, not at the time limit


@pytest.mark.parametrize("text, fault", [
    ("suction_loss:install:1.0:0.5", Fault("suction_loss", "install", 1.0, 0.5)),
    ("suction_loss:pick", Fault("suction_loss", "pick")),
])
@pytest.mark.parametrize("task", ["window_installation", "panel_installation"])
def test_wrc_run_takes_faults(task: str, text: str, fault: Fault) -> None:
    args = build_parser().parse_args(["run", "--task", task, "--fault", text, "--fault", text])
    assert args.fault == [fault, fault]
    assert build_parser().parse_args(["run", "--task", task]).fault is None


def test_a_bad_fault_on_wrc_run_says_what_was_expected(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["run", "--fault", "suction_loss:install:soon"])
    assert "AFTER must be seconds (a number), got 'soon'" in capsys.readouterr().err


@pytest.mark.parametrize("faults, expected", [
    ("[{kind: suction_loss, during: install, after: 1.0, for: 0.5}]", None),
    ("[{kind: blackout, during: install}]", "evaluations.g1.faults[0].kind: expected one of suction_loss, found"),
])
def test_a_window_experiment_takes_suction_losses(tmp_path: Path, faults: str, expected: str | None) -> None:
    path = tmp_path / "c.yaml"
    assert "trials: 3, seed_start: 0}" in GOOD
    path.write_text(GOOD.replace("trials: 3, seed_start: 0}", f"trials: 3, seed_start: 0, faults: {faults}}}"),
                    encoding="utf-8")
    if expected is None:
        ev = load_config(path).evaluations[0]
        assert ev.faults == ({"kind": "suction_loss", "during": "install", "after": 1.0, "seconds": 0.5},)
        return
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert expected in str(info.value)
