"""The box hand-over task file (``tasks/box_handover.yaml``): read whole and checked before use; every problem is
reported at its line (``box_handover.yaml:14: key 'box.mass' must be > 0, got 0``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from executive.datafiles import resolve
from executive.problems import Problems, brief_repr
from executive.yamlfile import line_of, load_mapping
from sim.taskplugin import TaskFileError

SCENE = "box_handover"


@dataclass(frozen=True)
class HandoverTask:
    """A loaded box hand-over task. Lengths in m, times in s, ``yaw_jitter`` in degrees."""

    path: Path
    name: str
    robot: str
    physics_hz: float
    solver_iterations: int
    record_hz: float
    tick_hz: float
    timeout: float
    contact_tolerance: float
    arm_base: tuple[float, ...]
    arm_configuration: str
    box_size: tuple[float, ...]
    box_mass: float
    shelf_centre: tuple[float, ...]
    shelf_size: tuple[float, ...]
    shelf_height: float
    shelf_place: tuple[float, ...]
    shelf_tolerance: float
    handover_centre: tuple[float, ...]
    workspace_radius: float
    workspace_z: tuple[float, ...]
    start_y: float
    start_x: tuple[float, ...]
    reach: float
    walk_speed: tuple[float, ...]
    present_time: tuple[float, ...]
    pause_before: tuple[float, ...]
    pause_after: tuple[float, ...]
    jitter: tuple[float, ...]
    yaw_jitter: float


class _Reader:
    """Dotted keys of the loaded file; a bad or missing key is a problem at its line and reading goes on."""

    def __init__(self, data: Mapping[str, Any], problems: Problems) -> None:
        self.data, self.problems = data, problems

    def get(self, key: str) -> Any:
        node: Any = self.data
        line = line_of(node) or 1
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                self.problems.note(line, f"missing key '{key}'")
                return None
            line, node = line_of(node, part) or line, node[part]
        return node, line

    def number(self, key: str, positive: bool = False) -> float:
        got = self.get(key)
        if got is None:
            return 1.0
        value, line = got
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (positive and value <= 0):
            self.problems.note(line, f"key '{key}' must be {'> 0' if positive else 'a number'}, got "
                                     f"{brief_repr(value)}")
            return 1.0
        return float(value)

    def vector(self, key: str, n: int, ordered: bool = False) -> tuple[float, ...]:
        got = self.get(key)
        if got is None:
            return (1.0,) * n
        value, line = got
        if not (isinstance(value, list) and len(value) == n and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            self.problems.note(line, f"key '{key}' must be a list of {n} numbers, got {brief_repr(value)}")
            return (1.0,) * n
        if ordered and value[0] > value[1]:
            self.problems.note(line, f"key '{key}' needs lo <= hi, got {brief_repr(value)}")
        return tuple(float(v) for v in value)

    def string(self, key: str) -> str:
        got = self.get(key)
        if got is None:
            return ""
        if not isinstance(got[0], str) or not got[0]:
            self.problems.note(got[1], f"key '{key}' must be a string, got {brief_repr(got[0])}")
            return ""
        return got[0]


def load_handover_task(name_or_path: str | Path = "box_handover") -> HandoverTask:
    """Load and check a hand-over task by shipped name or path; raises :class:`sim.taskplugin.TaskFileError` listing
    every problem at its line."""
    path = resolve(name_or_path, package="box_handover", folder="tasks", what="task", error=TaskFileError)
    data = load_mapping(path, TaskFileError, "the top level must be a mapping, got {found}")
    problems = Problems(path)
    r = _Reader(data, problems)
    if r.string("scene") != SCENE:
        problems.note(line_of(data, "scene"), f"key 'scene' must be {SCENE!r} for this loader")
    task = HandoverTask(
        path=path, name=r.string("name"), robot=r.string("robot"),
        physics_hz=r.number("rates.physics_hz", True), solver_iterations=int(r.number("rates.solver_iterations", True)),
        record_hz=r.number("rates.record_hz", True), tick_hz=r.number("rates.tick_hz", True),
        timeout=r.number("timeout", True), contact_tolerance=r.number("contact_tolerance", True),
        arm_base=r.vector("arm.base", 3), arm_configuration=r.string("arm.configuration"),
        box_size=r.vector("box.size", 3), box_mass=r.number("box.mass", True),
        shelf_centre=r.vector("shelf.centre", 2), shelf_size=r.vector("shelf.size", 2),
        shelf_height=r.number("shelf.height", True), shelf_place=r.vector("shelf.place", 2),
        shelf_tolerance=r.number("shelf.tolerance", True),
        handover_centre=r.vector("handover.centre", 3), workspace_radius=r.number("workspace.radius", True), workspace_z=r.vector("workspace.z", 2, True),
        start_y=r.number("worker.start_y"), start_x=r.vector("worker.start_x", 2, True),
        reach=r.number("worker.reach", True), walk_speed=r.vector("worker.walk_speed", 2, True),
        present_time=r.vector("worker.present_time", 2, True), pause_before=r.vector("worker.pause_before", 2, True),
        pause_after=r.vector("worker.pause_after", 2, True), jitter=r.vector("worker.jitter", 3),
        yaw_jitter=r.number("worker.yaw_jitter"),
    )
    problems.raise_if_any(TaskFileError, in_line_order=True)
    return task
