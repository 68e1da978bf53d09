"""The window-installation task file (``sim/window_installation/window_installation.yaml``): checked whole before use.

Every problem is reported at its line (``window_installation.yaml:31: key 'window.mass' must be > 0, got 0``), with
the task file reader of :mod:`sim.taskfile`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from executive.datafiles import resolve
from executive.problems import Problems, brief_repr
from executive.yamlfile import load_mapping
from sim.taskfile import Reader, TaskError

SCENE = "window_installation"
"""The ``scene`` of the task files this module loads."""


@dataclass(frozen=True)
class WindowTask:
    """A loaded window-installation task. Lengths in m, angles in rad (degrees in the file), times in s."""

    path: Path
    name: str
    agents: Mapping[str, str]
    """Agent entity id -> robot model name (``ugv``, ``arm``)."""
    physics_hz: float
    solver_iterations: int
    record_hz: float
    tick_hz: float
    timeout: float
    contact_tolerance: float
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


def _range(r: Reader, key: str, degrees: bool = False) -> tuple[float, float]:
    lo, hi = r.vector(key, 2)
    if lo > hi:
        r.problem(key, f"needs lo <= hi, got {[lo, hi]}")
    return (math.radians(lo), math.radians(hi)) if degrees else (lo, hi)


def load_window_task(name_or_path: str | Path = "window_installation") -> WindowTask:
    """Load and check a window task by shipped name or path; raises :class:`sim.taskfile.TaskError` listing every
    problem at its line."""
    path = resolve(name_or_path, package="sim.window_installation", what="task", error=TaskError)
    data = load_mapping(path, TaskError, "the top level must be a mapping, got {found}")
    problems = Problems(path)
    r = Reader(data, problems)
    if r.string("scene") not in ("", SCENE):
        r.problem("scene", f"must be {SCENE!r} for this loader, got {brief_repr(data.get('scene'))}")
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
        path=path, name=r.string("name"), agents=agents,
        physics_hz=r.number("rates.physics_hz", positive=True),
        solver_iterations=int(r.number("rates.solver_iterations", positive=True)), record_hz=r.number("rates.record_hz", positive=True),
        tick_hz=r.number("rates.tick_hz", positive=True), timeout=r.number("timeout", positive=True),
        contact_tolerance=r.number("contact_tolerance", positive=True),
        arm_base=r.vector("arm.base", 3), arm_configuration=r.string("arm.configuration"),  # type: ignore[arg-type]
        ugv_place=r.string("ugv.place"), start_x=_range(r, "ugv.start_x"), start_y=_range(r, "ugv.start_y"),
        start_yaw=_range(r, "ugv.start_yaw", degrees=True),
        goal_centre=r.vector("goal.centre", 2), goal_radius=r.number("goal.radius", positive=True),  # type: ignore[arg-type]
        window_size=size, window_mass=r.number("window.mass", positive=True),  # type: ignore[arg-type]
        offset_x=_range(r, "window.offset_x"), offset_y=_range(r, "window.offset_y"),
        offset_yaw=_range(r, "window.yaw", degrees=True),
        wall_front_x=r.number("wall.front_x"), wall_thickness=r.number("wall.thickness", positive=True),
        wall_y=_range(r, "wall.y"), wall_height=r.number("wall.height", positive=True),
        opening_y=r.number("opening.centre_y"), opening_z=r.number("opening.centre_z", positive=True),
        clearance=r.number("opening.clearance", positive=True), lip=r.number("opening.lip", positive=True),
        install_tolerance=r.number("tolerance.install", positive=True),
        angle_tolerance=math.radians(r.number("tolerance.angle", positive=True)),
        latch_tolerance=r.number("tolerance.latch", positive=True),
        arrive_speed=r.number("tolerance.arrive_speed", positive=True),
    )
    problems.raise_if_any(TaskError, in_line_order=True)
    return task
