"""A dropped panel: the strategy's on_drop section (loader), and the worker fetching and presenting it again."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.outcome import Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import SkillRunner
from sim.panel_installation.strategy import StrategyError, load_strategy
from sim.panel_installation.subject import Subject

STRATEGIES = Path(__file__).resolve().parents[2] / "sim" / "panel_installation" / "strategies"


def without_on_drop(tmp_path: Path) -> Path:
    text = (STRATEGIES / "panel_first.yaml").read_text()
    cut = text.index("on_drop:")
    path = tmp_path / "no_recovery.yaml"
    path.write_text(text[:cut] + text[text.index("finally:"):])
    return path


def test_the_loader_reads_on_drop_and_reports_a_bad_variant_step_at_its_line(tmp_path: Path) -> None:
    strategy = load_strategy("panel_first", places=["table", "aisle", "turn", "pre_present", "present", "watch",
                                                    "gun", "nail", "idle"])
    assert list(strategy.on_drop) == ["wait_then_fetch", "via_table"]
    assert strategy.on_drop["via_table"][5] == {"place": {"hand": "right", "on": "table"}}
    assert strategy.resume_at == 7
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nrelease_after_nails: 4\nsteps:\n  - walk: dropped\n  - let_go: {hand: right}\n"
                   "on_drop:\n  v:\n    - walk: dropped\n    - dance: 1\n")
    with pytest.raises(StrategyError) as caught:
        load_strategy(bad)
    message = str(caught.value)
    assert f"{bad}:4: steps[0].walk: unknown place 'dropped'" in message
    assert f"{bad}:9: on_drop.v[1]: unknown step 'dance'" in message
    assert ":8:" not in message  # `walk: dropped` is known in on_drop steps


def drop_after_handover(episode: Episode, strategy: str | Path, until: str) -> SkillRunner:
    """Grasp the presented panel, then fail the vacuum once the worker has let go, until the worker's activity is
    ``until`` (or the episode ends)."""
    episode.reset(Subject.draw(0, 1).plain(), seed=1, strategy=str(strategy))
    runner = SkillRunner(episode)
    failing: list[bool] = []
    episode.pre_step_hooks.insert(0, lambda e: setattr(e.robot, "vacuum_failed", True) if failing else None)
    grasped = False
    while not episode.finished and episode.time < 40:
        rels = episode.ground_truth().relations
        if not grasped and ("holding", "worker", "panel_0") in rels and ("contact", "panel_0", "robot") in rels:
            runner.call(("grasp", {}))
            grasped = True
        if grasped and episode.worker.activity == "walking to watch" and not episode.outcome().details.get("drops"):
            failing[:] = [True]
        if episode.outcome().details.get("drops"):
            failing.clear()
            if episode.worker.activity == until:
                break
        episode.step_physics(12)
    return runner


def test_without_on_drop_a_fallen_panel_ends_the_episode(episode: Episode, tmp_path: Path) -> None:
    drop_after_handover(episode, without_on_drop(tmp_path), until="never")
    outcome = episode.outcome()
    assert episode.finished and outcome.reason is Reason.PANEL_DROPPED, outcome
    assert [(d["panel"], d["how"]) for d in outcome.details["drops"]] == [("panel_0", "fell")]


def test_the_worker_fetches_a_fallen_panel_and_presents_it_again(episode: Episode) -> None:
    runner = drop_after_handover(episode, "panel_first", until="waiting: robot_back")
    assert episode.worker.on_drop == "via_table" and not episode.finished
    episode.robot.suction_off()  # the cup grasps again only when told (here: never)
    seen: set[str] = set()  # the robot stays where it receives: the worker fetches the panel beside it
    while not episode.finished and episode.time < 90:
        seen.add(episode.worker.activity)
        if ("contact", "panel_0", "robot") in episode.ground_truth().relations and not runner.busy \
                and episode.worker.activity == "waiting: robot_attached":
            break
        episode.step_physics(12)
    assert {"walking to the dropped panel", "picking the panel from the floor", "putting the panel down"} <= seen
    assert episode.worker.activity == "waiting: robot_attached" and not episode.finished, episode.outcome()
    assert ("holding", "worker", "panel_0") in episode.ground_truth().relations
    outcome = episode.outcome()
    assert [(d["panel"], d["how"]) for d in outcome.details["drops"]] == [("panel_0", "fell")], outcome
    assert outcome.details["safety_violations"] == 0


def test_a_panel_torn_from_the_cup_is_presented_again_and_the_operator_grasps_it_again(episode: Episode) -> None:
    """An intruder walks off with the panel while the robot grasps it: one tear (however often the cup grips
    again), the worker presents it again without fetching it, the scripted operator grasps the same panel again."""
    from sim.panel_installation.operator import ScriptedOperator

    episode.reset(Subject.intruder(5, 104, during="grasp", seconds=3.0), seed=104)
    operator = ScriptedOperator(episode)
    seen: set[str] = set()
    while not episode.finished and episode.time < 60:
        operator.tick(episode.ground_truth())
        episode.step_physics(12)
        seen.add(episode.worker.activity)
        if operator.recoveries and ("attached", "robot", "panel_0") in episode.ground_truth().relations:
            break
    outcome = episode.outcome()
    assert [(d["panel"], d["how"]) for d in outcome.details["drops"]] == [("panel_0", "torn")], outcome
    assert operator.recoveries == 1 and operator.panel == 0 and not episode.finished, outcome
    assert ("attached", "robot", "panel_0") in episode.ground_truth().relations
    assert "presenting the panel" in seen and "picking the panel from the floor" not in seen


def test_the_robot_is_back_only_with_its_chassis_and_its_arm_where_it_receives(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 1).plain(), seed=1)
    assert episode.robot_at_receiving() and episode.robot_received()
    q = episode.robot.joint_positions().copy()
    arm, base = episode.model.arm_indices, episode.model.base_indices
    for index, offset, at_receiving in ((arm[1], 0.3, True), (base[0], 0.5, False)):
        moved = q.copy()
        moved[index] += offset
        episode.robot.reset(moved)
        assert episode.robot_at_receiving() is at_receiving and not episode.robot_received()
    episode.robot.reset(q)
    assert episode.robot_received() and episode.worker.robot_home()
