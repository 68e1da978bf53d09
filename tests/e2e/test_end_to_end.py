"""Demonstrate, learn, compile, run: the whole method against the simulated world, headless."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main as wrc
from executive.learning import learn
from executive.policy import save_policy
from sim.panel_installation.episode import Episode
from sim.panel_installation.run import compile_for, run_episode, shipped
from sim.panel_installation.subject import Subject
from skills.registry import SkillRegistry

GUARDS = shipped("guards.yaml")


@pytest.fixture(scope="module")
def learned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A demonstration by scripted subject 0 (panel first), learned into a policy."""
    folder = tmp_path_factory.mktemp("e2e")
    rec = folder / "demo.jsonl"
    # 0 when the demonstrated task was done, 1 when not (docs/cli.md); the recording is written either way.
    assert wrc(["record", "--subject", "0", "--seed", "1", "--plain", "-o", str(rec)]) in (0, 1)
    assert rec.read_text(encoding="utf-8").splitlines()[-1].startswith('{"kind":"outcome"')
    policy, _ = learn([rec], skills=SkillRegistry())
    assert policy.models[0].behaviours == ["grasp", "position", "release", "reposition"]
    path = folder / "policy.yaml"
    save_policy(policy, path)
    return path


@pytest.fixture(scope="module")
def one_panel() -> Episode:
    with Episode("panel_installation", panels=1) as episode:
        yield episode


def events(result: object) -> list[str]:
    return [e["event"] for e in result.events]  # type: ignore[attr-defined]


def installed_and_home_or_held_beside_the_worker(result: object) -> None:
    """Every panel at its slot with four nails, no violation; the robot back home, or held on its way there by the
    worker standing, done, within the protective separation distance of its path (their idle place is 0.63 m from
    the robot's receiving location; a motion needs about 0.7 m under the referee: docs/safety.md)."""
    out = result.outcome  # type: ignore[attr-defined]
    assert out["safety_violations"] == 0, out
    assert all(p["error"] <= 0.01 and p["nails"] == 4 for p in out["panels"]), out["panels"]
    if not result.success:  # type: ignore[attr-defined]
        assert out["reason"] == "deadlock" and out["worker"] == "done", out


def test_the_same_subject_gets_the_panel_installed(learned: Path, one_panel: Episode, tmp_path: Path) -> None:
    compiled = compile_for(learned, GUARDS, None)
    log = tmp_path / "run.jsonl"
    result = run_episode(compiled, subject=Subject.draw(0, 2).plain(), seed=2, episode=one_panel, log_path=log,
                         idle_stop=10.0)
    installed_and_home_or_held_beside_the_worker(result)
    started = [e["behaviour"] for e in result.events if e["event"] == "skill_started"]
    assert started == ["grasp", "position", "release", "reposition"]
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert records[0]["kind"] == "runlog" and records[-1]["kind"] == "outcome"
    assert records[-1]["success"] == result.success
    assert any(r["kind"] == "tick" and r["decision"] == "grasp" for r in records)


@pytest.mark.parametrize(
    "strategy",
    [
        # The worker brings the panel and the nail gun at once: the learned order still fits, the panel goes up.
        "panel_and_gun",
        # The worker fires two nails and then waits for the robot to let go. The policy was learned from a worker who
        # fired all four first: what the robot sees then matches the learned nailing states (where the worker acts)
        # and the release state (two of its four nails out of view). Once the worker has not acted for longer than
        # the demonstration took, the nailing states are stale: the robot releases (the nailed_before_release guard
        # asks for two nails), repositions, and the worker drives the last two.
        "two_then_two",
    ],
)
def test_another_strategy_is_served_safely(learned: Path, one_panel: Episode, tmp_path: Path, strategy: str) -> None:
    compiled = compile_for(learned, GUARDS, None)
    log = tmp_path / "run.jsonl"
    result = run_episode(compiled, subject=Subject.draw(1, 3, strategy).plain(), seed=3, episode=one_panel,
                         log_path=log, idle_stop=10.0)
    installed_and_home_or_held_beside_the_worker(result)
    started = [e["behaviour"] for e in result.events if e["event"] == "skill_started"]
    assert started == ["grasp", "position", "release", "reposition"]
    assert "skill_failed" not in events(result)


@pytest.mark.xfail(strict=True, reason="under the strict referee the robot does not finish all four panels "
                   "(held beside the worker on its way back between panels; docs/safety.md)")
def test_four_panels_with_a_policy_learned_on_one(learned: Path) -> None:
    compiled = compile_for(learned, GUARDS, None)
    result = run_episode(compiled, subject=Subject.draw(0, 4).plain(), seed=4, panels=4, idle_stop=10.0)
    started = [e["behaviour"] for e in result.events if e["event"] == "skill_started"]
    # Between panels the robot may run reposition again where it already is (it succeeds at once): with the worker
    # away fetching the next panel, the camera cannot tell "released, cup at the panel" bound to a panel out of
    # view from "gone back", and the robot's belief keeps the former until the worker brings the next panel.
    collapsed = [b for i, b in enumerate(started) if i == 0 or b != started[i - 1]]
    assert collapsed == ["grasp", "position", "release", "reposition"] * 4
    assert set(started[i] for i in range(1, len(started)) if started[i] == started[i - 1]) <= {"reposition"}
    assert events(result).count("skill_succeeded") == len(started) and "skill_failed" not in events(result)
    assert result.outcome["safety_violations"] == 0
    # Every panel at its own slot within 1 cm, held by four nails. (The 1 degree tolerance is the world's: a held
    # panel creeps by up to ~1 degree before its first nail, so the episode's own verdict is reported, not asserted.)
    for panel in result.outcome["panels"]:
        assert panel["error"] <= 0.01 and panel["nails"] == 4, panel


def test_a_worker_stepping_into_the_robots_path_halts_it(learned: Path) -> None:
    compiled = compile_for(learned, GUARDS, None)
    subject = Subject.draw(0, 5).plain().with_overrides(intrude_during="position", intrude_for=3.0)
    # A world of its own: a reused one is not bit-for-bit the same after other episodes.
    result = run_episode(compiled, subject=subject, seed=5, idle_stop=30.0)
    got = events(result)
    assert ("guard_false" in got and "skill_halted" in got) or "safety_hold" in got, got
    # After each halt the behaviour resumes only if the decision still selects it; otherwise it is abandoned and
    # started afresh once the decision comes back to it.
    # (or the episode ends with it halted: the worker stayed within the protective separation distance).
    halts = [k for k, event in enumerate(got) if event == "skill_halted"]
    for k in halts:
        after = got[k + 1:]
        assert ("skill_resumed" in after or ("skill_abandoned" in after and "skill_started" in after)
                or (k == halts[-1] and result.outcome["reason"] in ("deadlock", "timeout"))), got
    assert result.outcome["safety_violations"] == 0 and result.outcome["reason"] != "collision", result.outcome
    if result.success:
        positions = [e for e in result.events if e["behaviour"] == "position" and not e["event"].startswith("safety")]
        assert positions[-1]["event"] == "skill_succeeded"


def test_a_guard_file_with_a_typo_fails_with_its_line_and_nothing_runs(learned: Path, tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "guards.yaml"
    text = GUARDS.read_text().replace("worker_robot_distance >=", "worker_robot_distanc >=")
    bad.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "worker_robot_distanc " in s)
    log = tmp_path / "run.jsonl"
    code = wrc(["run", "--policy", str(learned), "--guards", str(bad), "--log", str(log), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{bad}:{line}:" in err and "worker_robot_distanc" in err and "worker_robot_distance" in err
    assert not log.exists()
