"""The box hand-over task file (``tasks/box_handover.yaml``): read whole and checked before use; every problem is
reported at its line (``box_handover.yaml:14: key 'box.mass' must be > 0, got 0``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sim.taskfile import TaskFile, read_task
from sim.taskplugin import TaskFileError

SCENE = "box_handover"


@dataclass(frozen=True)
class HandoverTask(TaskFile):
    """A loaded box hand-over task: the keys of every task file (:class:`sim.taskfile.TaskFile`) and its own.
    Lengths in m, times in s, ``yaw_jitter`` in degrees."""

    robot: str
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


def load_handover_task(name_or_path: str | Path = "box_handover") -> HandoverTask:
    """Load and check a hand-over task by shipped name or path; raises :class:`sim.taskplugin.TaskFileError` listing
    every problem at its line."""
    r, common = read_task(name_or_path, SCENE, package="box_handover", folder="tasks", error=TaskFileError)
    task = HandoverTask(
        **common, robot=r.string("robot"),
        arm_base=r.vector("arm.base", 3), arm_configuration=r.string("arm.configuration"),
        box_size=r.vector("box.size", 3), box_mass=r.number("box.mass", positive=True),
        shelf_centre=r.vector("shelf.centre", 2), shelf_size=r.vector("shelf.size", 2),
        shelf_height=r.number("shelf.height", positive=True), shelf_place=r.vector("shelf.place", 2),
        shelf_tolerance=r.number("shelf.tolerance", positive=True),
        handover_centre=r.vector("handover.centre", 3), workspace_radius=r.number("workspace.radius", positive=True),
        workspace_z=r.range("workspace.z"),
        start_y=r.number("worker.start_y"), start_x=r.range("worker.start_x"),
        reach=r.number("worker.reach", positive=True), walk_speed=r.range("worker.walk_speed"),
        present_time=r.range("worker.present_time"), pause_before=r.range("worker.pause_before"),
        pause_after=r.range("worker.pause_after"), jitter=r.vector("worker.jitter", 3),
        yaw_jitter=r.number("worker.yaw_jitter"),
    )
    r.raise_if_any(TaskFileError)
    return task
