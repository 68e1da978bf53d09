"""Subjects and strategies."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.worker import STRATEGIES, StrategyError, Subject, load_strategy


def test_same_index_and_seed_give_the_same_subject() -> None:
    assert Subject.draw(3, 7) == Subject.draw(3, 7)
    assert Subject.draw(3, 7) != Subject.draw(3, 8)
    assert Subject.draw(1, 0).strategy == "panel_and_gun"
    assert Subject.draw(1, 0, "two_then_two").strategy == "two_then_two"


@pytest.mark.parametrize("name", STRATEGIES)
def test_shipped_strategies_load(name: str) -> None:
    strategy = load_strategy(name)
    assert strategy.name == name and strategy.steps


def test_a_bad_step_names_file_and_step(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrelease_after_nails: 4\nsteps:\n  - walk: table\n  - dance: 3\n")
    with pytest.raises(StrategyError, match=r"bad\.yaml: steps\[1\]: unknown step 'dance'"):
        load_strategy(bad)
    bad.write_text("name: bad\nrelease_after_nails: 4\nsteps:\n  - wait: forever\n")
    with pytest.raises(StrategyError, match=r"steps\[0\]\.wait: one of robot_attached"):
        load_strategy(bad)
