"""The core's pieces of a task: `sim.taskworld.TaskWorld` (clock, end, first failure, cached semantics) and
`sim.taskfile.read_task` (the keys every task file has, each problem at its line)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from executive.world import Category, Entity
from sim.outcome import Outcome
from sim.taskfile import TaskError, read_task
from sim.taskworld import TaskWorld


class Toy(TaskWorld):
    """A world without physics: its clock is set by hand, its relations counted when computed."""

    ENTITIES = (Entity("arm", Category.AGENT, "arm"), Entity("box", Category.MOVABLE, "box"))

    def __init__(self, now: float, timeout: float = 10.0) -> None:
        self.physics = SimpleNamespace(time=now)  # type: ignore[assignment]
        self.task = SimpleNamespace(timeout=timeout)
        self.computed = 0

    def _relations(self) -> set[tuple[str, str, str]]:
        self.computed += 1
        return {("contact", "arm", "box")}

    def _measure(self) -> dict[str, float]:
        return {"speed": float(self.computed)}


@pytest.mark.parametrize(("now", "done_at", "failed", "finished"), [
    (1.0, None, False, False),      # running
    (1.0, None, True, True),        # a failure ends it at once
    (1.4, 1.0, False, False),       # complete, settling
    (1.5, 1.0, False, True),        # complete and settled (SETTLE = 0.5 s)
    (10.0, None, False, True),      # the timeout
])
def test_a_world_is_finished_on_failure_after_settling_or_at_the_timeout(now: float, done_at: float | None,
                                                                          failed: bool, finished: bool) -> None:
    world = Toy(now)
    world._done_at = done_at
    if failed:
        world.fail("collision", entity="box")
    assert world.finished is finished


def test_the_first_failure_wins_and_is_an_outcome() -> None:
    world = Toy(2.0)
    world.fail("collision", entity="box")
    world.physics.time = 3.0  # type: ignore[misc]
    world.fail("box_dropped")
    assert world._failure == Outcome(False, "collision", 2.0, {"entity": "box"})
    assert world._failure.record_fields() == {"success": False, "reason": "collision", "entity": "box"}


def test_the_ground_truth_is_computed_once_per_physics_step() -> None:
    world = Toy(0.0)
    first = world.ground_truth()
    assert world.ground_truth() is first and world.computed == 1
    world._steps += 1
    assert world.ground_truth().relations == first.relations and world.computed == 2
    assert world.variables() == {"speed": 2.0} and world.entities == list(Toy.ENTITIES)


GOOD = ("name: toy\nscene: toy\nrates: {physics_hz: 240, solver_iterations: 15, record_hz: 10, tick_hz: 10}\n"
        "timeout: 40\ncontact_tolerance: 0.005\nspan: [1, 2]\n")


@pytest.mark.parametrize(("text", "problem"), [
    (GOOD, None),
    (GOOD.replace("scene: toy", "scene: other"), "2: key 'scene' must be 'toy' for this loader, got 'other'"),
    (GOOD.replace("timeout: 40", "timeout: 0"), "4: key 'timeout' must be > 0, got 0"),
    (GOOD.replace("tick_hz: 10", "tick_hz: x"), "3: key 'rates.tick_hz' must be a number, got 'x'"),
    (GOOD.replace("contact_tolerance: 0.005\n", ""), "1: missing key 'contact_tolerance'"),
    (GOOD.replace("span: [1, 2]", "span: [2, 1]"), "6: key 'span' needs lo <= hi, got [2.0, 1.0]"),
])
def test_read_task_reads_the_keys_of_every_task_file(tmp_path: Path, text: str, problem: str | None) -> None:
    path = tmp_path / "toy.yaml"
    path.write_text(text, encoding="utf-8")
    r, common = read_task(path, "toy", package="sim")
    span = r.range("span")
    if problem is None:
        r.problems.raise_if_any(TaskError, in_line_order=True)
        expected: dict[str, Any] = {"path": path, "name": "toy", "physics_hz": 240.0, "solver_iterations": 15,
                                    "record_hz": 10.0, "tick_hz": 10.0, "timeout": 40.0, "contact_tolerance": 0.005}
        assert common == expected and span == (1.0, 2.0)
        return
    with pytest.raises(TaskError) as raised:
        r.problems.raise_if_any(TaskError, in_line_order=True)
    assert f"toy.yaml:{problem}" in str(raised.value)
