"""The CPU split of whole episodes under the executive: physics, camera, worker, robot, semantics, safety and
referee, executive; old and new code on the same machine in one run.

    python bench/bench_episode.py [--episodes one four window] [--camera MODE] [--baseline-venv /work/venv-base]

Each episode is ``wrc run`` (its run log written to a temporary folder, then deleted) in a fresh process (one panel: subject 4 seed 21; four panels: the same with
``--panels 4``; window: ``--task window_installation --seed 5``) with methods of the code at hand wrapped by a
light timer (``cputime.Sections``: process CPU time, exclusive of the wrapped calls nested inside; what is
computed is unchanged). The sections:

- physics: ``pybullet.stepSimulation``;
- camera: ``Perception.visible_entities`` (render or rays, and the nail-head test);
- worker: the simulated worker's step;
- robot: the skills' control cycles (``Skill.start``/``step``: trajectories, IK) and the simulated robot's
  joint commands and suction cup;
- semantics: contacts, distances, speeds, relations, monitored variables (``Semantics``, ``ground_truth``,
  ``variables``);
- safety and referee: the safety layer's guards and governor, the referee and the episode's monitor;
- executive: the behaviour tree's tick (matching, guards, decisions, its run log records);
- other: the rest of the process's CPU time in the episode (the run loop, the world adapters, what is not
  wrapped).

Ratios are to the physics (``total/physics`` is the issue's target figure). With ``--baseline-venv`` the same
script runs first under that venv's Python (its checkout's code) in a subprocess, and both splits print side by
side. CPU time, not wall time: on a shared machine it does not count the time the process waited.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

from cputime import Sections

EPISODES: dict[str, list[str]] = {
    "one": ["run", "--subject", "4", "--seed", "21", "--quiet"],
    "four": ["run", "--subject", "4", "--seed", "21", "--panels", "4", "--quiet"],
    "window": ["run", "--task", "window_installation", "--seed", "5", "--quiet"],
}
"""The benchmark episodes as ``wrc`` arguments."""

SECTIONS: dict[str, tuple[str, ...]] = {
    "camera": ("sim.panel_installation.perception:Perception.visible_entities",),
    "worker": ("sim.panel_installation.worker:Worker.update",),
    "robot": ("skills.skill:Skill.start", "skills.skill:Skill.step", "sim.physics:Physics.step",
              "sim.panel_installation.robot:SimRobot.set_joint_targets", "sim.arm:Joints.set_joint_targets",
              "sim.panel_installation.robot:SimRobot.tool_pose", "sim.panel_installation.robot:SimRobot.stopping"),
    "semantics": tuple(f"sim.panel_installation.semantics:Semantics.{m}" for m in (
        "contacts", "kinematic", "relations", "load_body", "load", "stop", "stop_now", "worker_robot_distance",
        "robot_speed", "variables")) + (
        "sim.panel_installation.episode:Episode.ground_truth", "sim.panel_installation.episode:Episode.variables",
        "sim.window_installation.world:WindowWorld.ground_truth",
        "sim.window_installation.world:WindowWorld.variables"),
    "safety and referee": ("executive.safety:Safeguarded.step", "executive.safety:SafetyLayer.failing",
                           "executive.safety:SafetyLayer.pick_speed", "sim.referee:Referee.check",
                           "sim.referee:Referee.contact", "sim.panel_installation.episode:Episode._monitor",
                           "sim.window_installation.world:WindowWorld._monitor"),
    "executive": ("executive.runtime:Runtime.tick",),
}
"""Section -> the ``module:Class.method`` whose calls it is charged (physics: ``pybullet.stepSimulation``)."""

ORDER = ("physics", "camera", "worker", "robot", "semantics", "safety and referee", "executive", "other")


def measure(name: str, camera: str | None) -> dict[str, Any]:
    """One benchmark episode: simulated seconds, total CPU seconds, the CPU split and the outcome line."""
    import pybullet

    from executive.cli import main as wrc

    sections = Sections()
    for section, targets in SECTIONS.items():
        for target in targets:
            sections.wrap_method(target, section)
    steps = {"n": 0}
    step_simulation = pybullet.stepSimulation
    timed_step = sections.wrap(step_simulation, "physics")

    def counted(*args: Any, **kwargs: Any) -> Any:
        steps["n"] += 1
        return timed_step(*args, **kwargs)

    pybullet.stepSimulation = counted
    folder = tempfile.mkdtemp(prefix="bench-episode-")
    argv = EPISODES[name] + ["--log", os.path.join(folder, "run.jsonl")] + (
        ["--camera", camera] if camera and name != "window" else [])
    out = io.StringIO()
    try:
        start = time.process_time()
        with contextlib.redirect_stdout(out):
            code = wrc(argv)
        total = time.process_time() - start
    finally:
        pybullet.stepSimulation = step_simulation
        shutil.rmtree(folder, ignore_errors=True)
    split = dict(sections.totals)
    split["other"] = total - sum(split.values())
    timestep = 1.0 / 240.0
    return {"episode": name, "python": sys.executable, "argv": argv, "exit": code,
            "simulated": steps["n"] * timestep, "total": total, "split": split, "missing": sections.missing,
            "outcome": out.getvalue().strip().splitlines()[-1:]}


def run_all(names: list[str], camera: str | None, repeat: int) -> list[dict[str, Any]]:
    """Each episode in its own fresh process (no wrapped method, cache or world carries over), ``repeat`` times;
    the median total's run is kept."""
    results = []
    for name in names:
        runs = []
        for _ in range(repeat):
            command = [sys.executable, os.path.abspath(__file__), "--one", name] + (
                ["--camera", camera] if camera else [])
            done = subprocess.run(command, capture_output=True, text=True, cwd="/tmp", check=False)
            if done.returncode != 0:
                raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
            runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
        median = statistics.median_low([r["total"] for r in runs])
        results.append(next(r for r in runs if r["total"] == median))
    return results


def table(columns: list[tuple[str, dict[str, Any]]]) -> str:
    """The split of one episode under each code (``columns``: label, result) as text."""
    head = f"  {'section':20s}" + "".join(f" {label[:22]:>22s}" for label, _ in columns)
    lines = [head, f"  {'':20s}" + "".join(f" {'CPU s  (x physics)':>22s}" for _ in columns)]
    for section in ORDER:
        cells = []
        for _, r in columns:
            value, physics = r["split"].get(section, 0.0), r["split"]["physics"]
            cells.append(f" {value:11.3f} s ({value / physics:5.2f}x)")
        lines.append(f"  {section:20s}" + "".join(cells))
    lines.append(f"  {'total':20s}" + "".join(f" {r['total']:11.3f} s ({r['total'] / r['split']['physics']:5.2f}x)"
                                             for _, r in columns))
    lines.append(f"  {'simulated':20s}" + "".join(f" {r['simulated']:11.1f} s ({r['simulated'] / r['total']:5.1f}x RT)"
                                                 for _, r in columns))
    for label, r in columns:
        lines.append(f"  {label} ({r['python']}): wrc {' '.join(r['argv'])} -> exit {r['exit']}: "
                     f"{' '.join(r['outcome'])[:200]}")
        if r["missing"]:
            lines.append(f"    (not in this code, not timed: {', '.join(r['missing'])})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", nargs="*", default=list(EPISODES), choices=list(EPISODES))
    parser.add_argument("--camera", help="the camera model of this code's panel episodes (default: the task's)")
    parser.add_argument("--baseline-venv", help="also run this script under that venv's Python (its checkout)")
    parser.add_argument("--baseline-camera", help="the camera model of the baseline's panel episodes")
    parser.add_argument("--repeat", type=int, default=1, help="runs per episode (the median total is shown)")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON line")
    parser.add_argument("--one", choices=list(EPISODES), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(measure(args.one, args.camera)))
        return 0
    ours = run_all(args.episodes, args.camera, args.repeat)
    if args.json:
        print(json.dumps(ours))
        return 0
    theirs: list[dict[str, Any]] | None = None
    if args.baseline_venv:
        command = [os.path.join(args.baseline_venv, "bin", "python"), os.path.abspath(__file__), "--json",
                   "--repeat", str(args.repeat), "--episodes", *args.episodes] + (
            ["--camera", args.baseline_camera] if args.baseline_camera else [])
        done = subprocess.run(command, capture_output=True, text=True, cwd="/tmp", check=False)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
        theirs = json.loads(done.stdout.strip().splitlines()[-1])
    for i, r in enumerate(ours):
        print(f"{r['episode']} episode:")
        columns = [("baseline", theirs[i])] if theirs else []
        columns.append(("this code", r))
        print(table(columns))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
