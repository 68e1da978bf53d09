"""The task file: loaded by name or path, every problem reported at its line."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.panel_installation.task import TaskError, load_task

SHIPPED = Path(load_task().path).read_text()


def write(tmp_path: Path, *edits: tuple[str, str]) -> Path:
    text = SHIPPED
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


def line_of(text: str, needle: str) -> int:
    return text[:text.index(needle)].count("\n") + 1


def test_the_shipped_task_loads_by_name_and_by_path() -> None:
    task = load_task("panel_installation")
    assert task.name == "panel_installation" and task.panels == 1 and len(task.slots) == 4
    assert load_task(task.path) == task


def test_every_problem_is_reported_at_its_line(tmp_path: Path) -> None:
    path = write(tmp_path, ("front_x: 3.0", "front_x: three"), ("  mass: 8.0", "  mass: -1"),
                 ("  table: [0.42, -1.93, -90.0]\n", ""), ("mode: segmentation", "mode: lidar"))
    with pytest.raises(TaskError) as info:
        load_task(path)
    text = path.read_text()
    assert info.value.problems == [  # in the file's order
        f"{path}:{line_of(text, 'front_x: three')}: key 'wall.front_x' must be a number, got 'three'",
        f"{path}:{line_of(text, 'mass: -1')}: key 'panel.mass' must be > 0, got -1",
        f"{path}:{line_of(text, 'places:')}: missing key 'places.table'",
        f"{path}:{line_of(text, 'mode: lidar')}: key 'camera.mode' must be one of segmentation, frustum, got 'lidar'",
    ]
    assert str(info.value) == "\n".join([f"{path}: 4 problem(s) in task:", *info.value.problems])


def test_values_no_number_can_hold_are_problems(tmp_path: Path) -> None:
    path = write(tmp_path, ("width: 64", "width: .inf"), ("stack_xy: 0.02", "stack_xy: [1, 0]"),
                 ("panels: 1 ", "panels: 9 "), ("  height: 0.75", "  height: " + "9" * 400))
    with pytest.raises(TaskError) as info:
        load_task(path)
    message = str(info.value)
    assert "integer smaller than 2**63" in message and len(message) < 1000
    path = write(tmp_path, ("width: 64", "width: .inf"), ("stack_xy: 0.02", "stack_xy: [1, 0]"),
                 ("panels: 1 ", "panels: 9 "))
    with pytest.raises(TaskError) as info:
        load_task(path)
    assert [p.split(": ", 1)[1] for p in info.value.problems] == [
        "key 'panels' must be an integer 1..4, got 9",
        "key 'camera.width' must be a number, got inf",
        "key 'randomness.stack_xy' needs lo <= hi, got [1, 0]",
    ]


def test_a_missing_file_or_name_says_so() -> None:
    with pytest.raises(TaskError, match=r"^task file /nowhere/task\.yaml does not exist$"):
        load_task("/nowhere/task.yaml")
    with pytest.raises(TaskError, match=r"^unknown task 'nope'; known: panel_installation \(or pass a path to a YAML\)$"):
        load_task("nope")


def test_with_panels_checks_the_count() -> None:
    with pytest.raises(TaskError, match=r"panels must be 1\.\.4 \(one per slot\), got 5"):
        load_task().with_panels(5)
