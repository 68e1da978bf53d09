"""Subjects and strategies."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.strategy import STRATEGIES, StrategyError, load_strategy
from sim.panel_installation.subject import Subject


def test_same_index_and_seed_give_the_same_subject() -> None:
    assert Subject.draw(3, 7) == Subject.draw(3, 7)
    assert Subject.draw(3, 7) != Subject.draw(3, 8)
    assert Subject.draw(1, 0).strategy == "panel_and_gun"
    assert Subject.draw(1, 0, "two_then_two").strategy == "two_then_two"


@pytest.mark.parametrize("name", STRATEGIES)
def test_shipped_strategies_load(name: str) -> None:
    strategy = load_strategy(name)
    assert strategy.name == name and strategy.steps


EXPERIMENT_STRATEGIES = sorted((Path(__file__).resolve().parents[2] / "experiments" / "strategies").glob("*.yaml"))


@pytest.mark.parametrize("path", EXPERIMENT_STRATEGIES, ids=lambda p: p.stem)
def test_the_strategies_written_for_the_experiments_load(path: Path) -> None:
    """Strategies no demonstration used (other hands, orders, pauses, nail splits): `experiments/unseen.yaml`."""
    strategy = load_strategy(path)
    assert strategy.name == path.stem and strategy.steps
    waits = [step["wait"] for step in strategy.steps if "wait" in step]
    assert "robot_attached" in waits and "robot_released" in waits
    assert sum(int(step["nail"]) for step in strategy.steps if "nail" in step) == 4


def test_there_are_strategies_beyond_the_shipped_ones() -> None:
    assert len(EXPERIMENT_STRATEGIES) >= 7 and not {p.stem for p in EXPERIMENT_STRATEGIES} & set(STRATEGIES)


def test_a_bad_step_names_file_and_step(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrelease_after_nails: 4\nsteps:\n  - walk: table\n  - dance: 3\n")
    with pytest.raises(StrategyError, match=r"bad\.yaml:5: steps\[1\]: unknown step 'dance'") as info:
        load_strategy(bad)
    assert info.value.problems == [f"{bad}:5: steps[1]: unknown step 'dance'; known: walk, sidestep, pick, present, "
                                   "let_go, place, wait, nail, pause"]
    bad.write_text("name: bad\nrelease_after_nails: 4\nsteps:\n  - wait: forever\n")
    with pytest.raises(StrategyError, match=r"steps\[0\]\.wait: one of robot_attached"):
        load_strategy(bad)


def test_every_bad_step_is_reported_at_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrelease_after_nails: 9\nsteps:\n  - walk: table\n  - nail: 0\n"
                   "  - pick: {object: hammer, hand: right}\nfinally:\n  - pause: -1\n")
    with pytest.raises(StrategyError) as info:
        load_strategy(bad)
    assert info.value.problems == [
        f"{bad}:2: key 'release_after_nails' must be 1..4, got 9",
        f"{bad}:5: steps[1].nail: a count 1..4, got 0",
        f"{bad}:6: steps[2].pick.object: 'panel' or 'gun', got 'hammer'",
        f"{bad}:8: finally[0].pause: seconds >= 0, got -1",
    ]
    assert str(info.value) == "\n".join([f"{bad}: 4 problem(s) in strategy:", *info.value.problems])


def test_unknown_strategy_names_the_shipped_ones() -> None:
    with pytest.raises(StrategyError, match="unknown strategy 'nope'; known: panel_and_gun, panel_first, two_then_two"):
        load_strategy("nope")


def test_the_worker_module_still_exports_the_moved_names() -> None:
    from sim.panel_installation import strategy, subject, worker

    assert worker.Subject is subject.Subject and worker.load_strategy is strategy.load_strategy
    assert worker.STRATEGIES is strategy.STRATEGIES and worker.CORNER_ORDERS is subject.CORNER_ORDERS


def test_the_nail_gun_touches_the_panel_only_briefly(default_recording: Path) -> None:
    """A nail gun rests on the panel a fraction of a second per shot: shorter than the learner's flicker window,
    so the contact pulse is smoothed away while the nails (which stay) remain."""
    from executive.learning import DEFAULT_FLICKER_WINDOW, key_graphs_of
    from executive.recording import read_recording

    frames = read_recording(default_recording).frames
    gun = ("contact", "nail_gun", "panel_0")
    runs, start = [], None
    for f in frames:
        if gun in f.relations and start is None:
            start = f.t
        elif gun not in f.relations and start is not None:
            runs.append(f.t - start)
            start = None
    assert len(runs) == 4 and max(runs) < DEFAULT_FLICKER_WINDOW, runs
    keys, _ = key_graphs_of(frames, DEFAULT_FLICKER_WINDOW)
    assert not any(gun in g.relations for _, g in keys)
    assert ("fixed", "nail_3", "panel_0") in keys[-1][1].relations


def test_with_overrides_checks_names() -> None:
    s = Subject.draw(0, 1).with_overrides(intrude_during="position", intrude_for=2.0)
    assert s.intrude_during == "position" and s.intrude_for == 2.0 and s.describe()["intrude_for"] == 2.0
    assert Subject.intruder(0, 1) == Subject.draw(0, 1).plain().with_overrides(intrude_during="position")
    with pytest.raises(ValueError, match="unknown subject parameter"):
        Subject.draw(0, 1).with_overrides(intrude_while="position")


def test_an_intruding_worker_walks_into_the_path_stands_and_carries_on(episode: Episode) -> None:
    """Told that the robot starts the behaviour, the worker drops what they do, stands in the robot's path for the
    given time, comes back to where they were and carries on with their program."""
    subject = Subject.intruder(0, 1, during="position", seconds=1.0).with_overrides(intrude_delay=0.0)
    episode.reset(subject, seed=1)
    episode.step_physics(240)  # walking towards the aisle
    episode.behaviour_started("grasp")  # not the one it waits for
    episode.step_physics(1)
    assert episode.worker.activity.startswith("walking to aisle")
    before = episode.worker.position()
    episode.behaviour_started("position", {"slot": 0})
    standing: list[float] = []
    while episode.time < 15.0 and "picking" not in episode.worker.activity:
        episode.step_physics(12)
        if episode.worker.activity == "standing in the robot's way":
            standing.append(episode.time)
            x, y = episode.worker.position()
            ix, iy, _ = episode.task.places["intrude"]
            assert abs(x - ix) < 0.01 and abs(y - (iy + episode.task.slots[0][1])) < 0.01
        if standing and standing[-1] != -1.0 and episode.worker.activity == "walking to aisle":
            assert math.dist(episode.worker.position(), before) < 0.1  # back where it left off
            standing.append(-1.0)
    assert standing[-1] == -1.0, "the worker never came back to carry on"
    assert 0.9 <= standing[-2] - standing[0] <= 1.1
    assert "picking" in episode.worker.activity  # and then carried on with its program
    episode.behaviour_started("position")  # once per episode
    episode.step_physics(1)
    assert episode.worker.activity != "walking to pre_present"
