"""A scripted, simulator-free panel-installation demonstration for tests and examples.

It writes a ``wrc-demo/1`` recording the way the simulator would: frames at a fixed rate with the whole relation
set, robot behaviour calls at their start times. The learner and matcher must not care that it is a panel task.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from executive.recording import RecordingWriter
from executive.world import Category, Entity

RELATIONS = {"contact": "spatial", "holding": "kinematic", "attached": "kinematic", "fixed": "kinematic"}
VARIABLES = {"worker_robot_distance": "m", "robot_speed": "m/s", "worker_speed": "m/s", "approach_speed": "m/s",
             "stopping_time": "s", "stopping_distance": "m", "robot_speed_ahead": "m/s", "stopping_time_ahead": "s",
             "stopping_distance_ahead": "m", "nails_on_held_panel": "count"}


def entities(panels: int = 1, nails: int = 4) -> list[Entity]:
    out = [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot")]
    out += [Entity(f"panel_{i}", Category.MOVABLE, "panel") for i in range(panels)]
    out += [Entity("nail_gun", Category.MOVABLE, "nail_gun")]
    out += [Entity(f"nail_{i}", Category.MOVABLE, "nail") for i in range(nails)]
    out += [Entity(n, Category.STATIC, n) for n in ("table", "wall", "floor")]
    return out


BASE = {
    ("contact", "floor", "table"),
    ("contact", "floor", "wall"),
    ("contact", "floor", "worker"),
    ("contact", "floor", "robot"),
    ("contact", "panel_0", "table"),
    ("contact", "nail_gun", "table"),
}

# (event, relations added, relations removed, robot call or None)
Step = tuple[str, set[tuple[str, str, str]], set[tuple[str, str, str]], str | None]


def nail(i: int) -> Step:
    return (f"nail {i}", {("fixed", f"nail_{i}", "panel_0"), ("fixed", f"nail_{i}", "wall"),
                          ("contact", f"nail_{i}", "panel_0")}, set(), None)


PANEL_FIRST: list[Step] = [
    ("worker grabs panel", {("holding", "worker", "panel_0"), ("contact", "panel_0", "worker")}, set(), None),
    ("panel lifted", set(), {("contact", "panel_0", "table")}, None),
    ("panel at the cup", {("contact", "panel_0", "robot")}, set(), None),
    ("grasp", {("attached", "robot", "panel_0")}, set(), "grasp"),
    ("worker lets go", set(), {("holding", "worker", "panel_0"), ("contact", "panel_0", "worker")}, None),
    ("position", {("contact", "panel_0", "wall")}, set(), "position"),
    ("worker takes the gun", {("holding", "worker", "nail_gun"), ("contact", "nail_gun", "worker")}, set(), None),
    ("gun lifted", set(), {("contact", "nail_gun", "table")}, None),
    nail(0), nail(1), nail(2), nail(3),
    ("release", set(), {("attached", "robot", "panel_0")}, "release"),
    ("reposition", set(), {("contact", "panel_0", "robot")}, "reposition"),
    ("gun down", {("contact", "nail_gun", "table")}, set(), None),
    ("worker lets go of the gun", set(), {("holding", "worker", "nail_gun"), ("contact", "nail_gun", "worker")}, None),
]


def write_demo(
    path: str | Path,
    steps: Iterable[Step] = PANEL_FIRST,
    *,
    dt: float = 0.1,
    hold: float = 1.0,
    flicker: bool = True,
    call_lead: float = 0.5,
) -> Path:
    """Write the demonstration: each step's relations hold for ``hold`` seconds; a robot call starts
    ``call_lead`` seconds before the change it causes. With ``flicker`` a worker-floor contact drops for one
    frame now and then, as contact sensing does."""
    path = Path(path)
    rels = set(BASE)
    t = 0.0
    with RecordingWriter(path, task="panel_installation", robot="robot", entities=entities(),
                         relations=RELATIONS, variables=VARIABLES) as rec:
        frame_no = 0

        def frames(duration: float) -> None:
            nonlocal t, frame_no
            end = t + duration
            while t < end - 1e-9:
                shown = set(rels)
                if flicker and frame_no % 17 == 5:
                    shown.discard(("contact", "floor", "worker"))
                nails = sum(1 for r in rels if r[0] == "fixed" and r[2] == "panel_0")
                rec.frame(t, shown, {"worker_robot_distance": 1.5, "robot_speed": 0.0, "approach_speed": 0.0,
                                     "nails_on_held_panel": nails})
                t = round(t + dt, 6)
                frame_no += 1

        frames(hold)
        for _event, added, removed, call in steps:
            if call is not None:
                frames(hold - call_lead)
                rec.behaviour(t, call, {"slot": 0} if call == "position" else {})
                frames(call_lead)
            else:
                frames(hold)
            rels |= added
            rels -= removed
        frames(hold)
    return path
