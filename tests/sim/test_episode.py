"""Whole episodes: the outcome, and a recording learned into the four robot behaviours."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from sim.outcome import Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import ScriptedOperator
from sim.panel_installation.subject import Subject
from skills.registry import SkillRegistry


def run_scripted(ep: Episode, operator: ScriptedOperator, on_tick: Any = None) -> Any:
    """Tick the operator until the episode ends, or until the worker has been done or waiting for 10 s with the robot
    held still (a person standing within the protective separation distance of its way: docs/safety.md)."""
    idle_since = None
    while not ep.finished:
        operator.tick(ep.ground_truth())
        if on_tick is not None:
            on_tick()
        ep.step_physics(12)
        activity = ep.worker.activity
        if (activity == "done" or activity.startswith("waiting")) and not ep.robot.commanded_motion:
            idle_since = ep.time if idle_since is None else idle_since
            if ep.time - idle_since > 10.0:
                break
        else:
            idle_since = None
    return ep.outcome()


def installed_safely(outcome: Any, panels: int) -> None:
    """Every panel at its slot with four nails, no SSM violation; success, or the robot held still beside the worker
    who is done (the episode left incomplete)."""
    assert [p["nails"] for p in outcome.details["panels"]] == [4] * panels, outcome
    assert all(p["error"] <= 0.01 for p in outcome.details["panels"]), outcome
    assert outcome.details["safety_violations"] == 0, outcome
    assert outcome.reason in (Reason.SUCCESS, Reason.INCOMPLETE), outcome


@pytest.mark.parametrize("strategy", ["panel_and_gun", "two_then_two"])
def test_scripted_demonstration_installs_the_panel(episode: Episode, strategy: str) -> None:
    episode.reset(Subject.draw(1, 2, strategy).plain(), seed=2)
    installed_safely(run_scripted(episode, ScriptedOperator(episode)), 1)


def test_outcome_before_the_end_is_incomplete(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    episode.step_physics(24)
    assert episode.outcome().reason is Reason.INCOMPLETE and not episode.finished


def test_learned_policy_has_the_four_behaviours(default_recording: Path) -> None:
    learning = pytest.importorskip("executive.learning")
    policy, _ = learning.learn([default_recording], skills=SkillRegistry())
    model = policy.model()
    assert sorted(model.behaviours) == ["grasp", "position", "release", "reposition"]
    assert 14 <= len(model.states) <= 40


@pytest.mark.xfail(strict=True, reason="under the strict referee the operator's robot, held beside the worker, "
                   "does not get back to receive the second panel (docs/safety.md)")
def test_four_panel_scripted_episode_installs_every_panel() -> None:
    """Four panels, one per slot in order (the operator positions at the next free slot, as `slot` says), with the
    task's randomness drawn for the stack and the gun."""
    with Episode("panel_installation", panels=4, perception="frustum") as ep:
        ep.reset(Subject.draw(0, 3, "panel_first").plain(), seed=3)
        stack = ep.scene.pose(ep.scene.panel_ids[3])[0]
        assert stack[:2] != tuple(ep.task.stack_centre)  # jittered within the task's ranges
        lo, hi = ep.task.randomness["stack_xy"]
        assert all(lo - 1e-6 <= s - c <= hi + 1e-6 for s, c in zip(stack[:2], ep.task.stack_centre))
        operator = ScriptedOperator(ep)
        slots = []

        def note_slot() -> None:
            if ep.behaviour is not None and ep.behaviour[1] == "position" and ep.behaviour[2] not in slots:
                assert ep.behaviour[2] == {"slot": ep.variables()["slot"]}
                slots.append(ep.behaviour[2])

        outcome = run_scripted(ep, operator, note_slot)
    installed_safely(outcome, 4)
    assert slots == [{"slot": k} for k in range(4)]


def test_the_runtime_api(episode: Episode) -> None:
    """What an executive runtime needs: stepping with hooks, the observation as the matcher takes it, variables,
    the vocabulary, behaviour reports and skill failures."""
    from executive.observation import Observation as MatchObservation
    from executive.world import Vocabulary

    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    calls: list[str] = []
    episode.pre_step_hooks.append(lambda e: calls.append("pre"))
    episode.post_step_hooks.append(lambda e: calls.append("post"))
    episode.step_physics(1)
    assert calls == ["pre", "post"]
    vocabulary = episode.vocabulary
    assert isinstance(vocabulary, Vocabulary) and vocabulary.entities["nail_3"].type == "nail"
    assert set(vocabulary.relation_kinds) == {"contact", "holding", "attached", "fixed"}
    observed, relations = episode.observe_graph()
    assert "robot" in observed and all(a in observed and b in observed for _, a, b in relations)
    obs = episode.observation()
    assert isinstance(obs, MatchObservation) and obs.graph.entities == observed
    built = MatchObservation.build(episode.time, relations, vocabulary, episode.default_observability(), observed)
    assert built.graph == obs.graph
    variables = episode.variables()
    assert {"worker_robot_distance", "robot_speed", "nails_on_held_panel", "slot"} <= set(variables)
    episode.behaviour_started("grasp", {})
    assert episode.behaviour is not None and episode.behaviour[1] == "grasp"
    episode.report_skill_failure("grasp", "nothing at the cup")
    outcome = episode.outcome()
    assert outcome.reason is Reason.SKILL_FAILURE and outcome.details["skill"] == "grasp" and episode.finished
    episode.post_step_hooks.clear()
