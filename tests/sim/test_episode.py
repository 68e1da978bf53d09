"""Whole episodes: the outcome, and a recording learned into the four robot behaviours."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.episode import Episode
from sim.operator import ScriptedOperator
from sim.outcome import Reason
from sim.worker import Subject


@pytest.mark.parametrize("strategy", ["panel_and_gun", "two_then_two"])
def test_scripted_demonstration_succeeds(episode: Episode, strategy: str) -> None:
    episode.reset(Subject.draw(1, 2, strategy).plain(), seed=2)
    operator = ScriptedOperator(episode)
    while not episode.finished:
        operator.tick(episode.ground_truth())
        episode.step_physics(12)
    outcome = episode.outcome()
    assert outcome.success, outcome
    assert outcome.reason is Reason.SUCCESS and outcome.details["panels"][0]["nails"] == 4


def test_outcome_before_the_end_is_incomplete(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    episode.step_physics(24)
    assert episode.outcome().reason is Reason.INCOMPLETE and not episode.finished


def test_learned_policy_has_the_four_behaviours(default_recording: Path) -> None:
    learning = pytest.importorskip("executive.learning")
    policy, _ = learning.learn([default_recording])
    model = policy.model()
    assert sorted(model.behaviours) == ["grasp", "position", "release", "reposition"]
    assert 14 <= len(model.states) <= 40
