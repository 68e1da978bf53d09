"""The window-installation task file (``sim/window_installation/window_installation.yaml``): checked whole before use.

Every problem is reported at its line (``window_installation.yaml:31: key 'window.mass' must be > 0, got 0``), with
the task file reader of :mod:`sim.taskfile`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from executive.problems import brief_repr
from sim.taskfile import TaskError, TaskFile, read_task

SCENE = "window_installation"
"""The ``scene`` of the task files this module loads."""
FAULT_KINDS = ("suction_loss",)
"""The faults the window world injects (:mod:`sim.faults`): the iiwa's cup lets go."""


@dataclass(frozen=True)
class WindowTask(TaskFile):
    """A loaded window-installation task: the keys of every task file (:class:`sim.taskfile.TaskFile`) and its own.
    Lengths in m, angles in rad (degrees in the file), times in s."""

    agents: Mapping[str, str]
    """Agent entity id -> robot model name (``ugv``, ``arm``)."""
    arm_base: tuple[float, float, float]
    arm_configuration: str
    ugv_place: str
    start_x: tuple[float, float]
    start_y: tuple[float, float]
    start_yaw: tuple[float, float]
    goal_centre: tuple[float, float]
    goal_radius: float
    window_size: tuple[float, float, float]
    window_mass: float
    offset_x: tuple[float, float]
    offset_y: tuple[float, float]
    offset_yaw: tuple[float, float]
    wall_front_x: float
    wall_thickness: float
    wall_y: tuple[float, float]
    wall_height: float
    opening_y: float
    opening_z: float
    clearance: float
    lip: float
    install_tolerance: float
    angle_tolerance: float
    latch_tolerance: float
    arrive_speed: float

    @property
    def target(self) -> tuple[float, float, float]:
        """The window's centre when installed: seated 1 mm off the lip at the wall's far face."""
        return (self.wall_front_x + self.wall_thickness - self.lip / 2 - self.window_size[2] / 2 - 0.001,
                self.opening_y, self.opening_z)


def load_window_task(name_or_path: str | Path = "window_installation") -> WindowTask:
    """Load and check a window task by shipped name or path; raises :class:`sim.taskfile.TaskError` listing every
    problem at its line."""
    r, common = read_task(name_or_path, SCENE, package="sim.window_installation")
    data = r.data
    agents_raw = r.mapping("agents", "agent id to {robot: MODEL}")
    agents: dict[str, str] = {}
    for agent, spec in agents_raw.items():
        robot = spec.get("robot") if isinstance(spec, Mapping) else None
        if not isinstance(robot, str) or not robot:
            r.problem(f"agents.{agent}", f"must be {{robot: MODEL}}, got {brief_repr(spec)}")
            continue
        agents[str(agent)] = robot
    for needed in ("ugv", "arm"):
        if isinstance(data.get("agents"), Mapping) and needed not in agents_raw:
            r.problems.note(r.line("agents"), f"missing key 'agents.{needed}'")
    size = r.vector("window.size", 3)
    if min(size) <= 0 and any(size):
        r.problem("window.size", f"must be positive, got {list(size)}")
    task = WindowTask(
        **common, agents=agents,
        arm_base=r.vector("arm.base", 3), arm_configuration=r.string("arm.configuration"),  # type: ignore[arg-type]
        ugv_place=r.string("ugv.place"), start_x=r.range("ugv.start_x"), start_y=r.range("ugv.start_y"),
        start_yaw=r.range("ugv.start_yaw", degrees=True),
        goal_centre=r.vector("goal.centre", 2), goal_radius=r.number("goal.radius", positive=True),  # type: ignore[arg-type]
        window_size=size, window_mass=r.number("window.mass", positive=True),  # type: ignore[arg-type]
        offset_x=r.range("window.offset_x"), offset_y=r.range("window.offset_y"),
        offset_yaw=r.range("window.yaw", degrees=True),
        wall_front_x=r.number("wall.front_x"), wall_thickness=r.number("wall.thickness", positive=True),
        wall_y=r.range("wall.y"), wall_height=r.number("wall.height", positive=True),
        opening_y=r.number("opening.centre_y"), opening_z=r.number("opening.centre_z", positive=True),
        clearance=r.number("opening.clearance", positive=True), lip=r.number("opening.lip", positive=True),
        install_tolerance=r.number("tolerance.install", positive=True),
        angle_tolerance=math.radians(r.number("tolerance.angle", positive=True)),
        latch_tolerance=r.number("tolerance.latch", positive=True),
        arrive_speed=r.number("tolerance.arrive_speed", positive=True),
    )
    r.raise_if_any(TaskError)
    return task
