"""Real-time factor of the two-robot window task (both shipped executives, physics 240 Hz, trees at 10 Hz).

    python bench/bench_window.py [--seeds 0 1 2] [--no-split]

Per seed, two figures over wall and process CPU time (the CPU figure is the one to compare on a shared, busy
machine: it does not count time the process waited):
* the episode: ``run_window`` on a built world with compiled policies (the target: >= 30x on one core);
* the experiment job: ``sim.experiment.jobs.run_job`` of ``experiments/drl_table1.yaml``'s kind (a fresh world,
  the policies compiled from their text, a run log written and summarised), after one warm-up job as in a worker.
Then the medians, what 1,000 such jobs (Table I) take on 2 cores at the median CPU time, and the CPU time of one
episode split into the physics steps (``stepSimulation`` and the cup's check), the world's monitor (collisions,
latch, stages: at the tick rate), the skills' control cycles (both robots, 240 Hz), the two trees' ticks (with the
skills' planning when they start: the arm's IK) and the rest.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cputime import timed  # noqa: E402
from executive.runtime import Runtime, SkillDriver  # noqa: E402
from sim.experiment.jobs import run_job  # noqa: E402
from sim.physics import Physics  # noqa: E402
from sim.window_installation.run import load_agents, run_window, shipped  # noqa: E402
from sim.window_installation.world import WindowWorld  # noqa: E402

TASK = "window_installation"
AGENTS = ("ugv", "arm")


def episode(seed: int) -> tuple[float, float, float]:
    """One episode on a built world; (simulated s, wall s, CPU s) of ``run_window`` alone."""
    with WindowWorld(TASK) as world:
        compiled = load_agents({a: shipped(f"{a}.yaml") for a in AGENTS}, shipped("guards.yaml"), None,
                               world.task.agents)
        start, cpu = time.perf_counter(), time.process_time()
        outcome, _ = run_window(compiled, seed=seed, world=world)
        return outcome.t, time.perf_counter() - start, time.process_time() - cpu


def job(seed: int, folder: Path) -> dict[str, Any]:
    """An experiment job of the window task, as ``wrc experiment experiments/drl_table1.yaml`` sends a worker."""
    return {"kind": "episode", "id": f"bench/{seed}", "scene": "window_installation", "task": TASK, "seed": seed,
            "policy": "executives", "subject": 0, "tick_hz": 10.0, "keep_runlogs": "none", "perception": None,
            "policy_text": json.dumps({a: shipped(f"{a}.yaml").read_text(encoding="utf-8") for a in AGENTS}),
            "guards": str(shipped("guards.yaml")), "runlog": str(folder / f"run_{seed}.jsonl")}


def timed_job(seed: int, folder: Path) -> tuple[float, float, float]:
    start, cpu = time.perf_counter(), time.process_time()
    result = run_job(job(seed, folder))
    if "sim_time" not in result:
        raise RuntimeError(f"seed {seed}: the job failed: {result.get('why')}")
    return float(result["sim_time"]), time.perf_counter() - start, time.process_time() - cpu


def split(seed: int) -> None:
    """One episode with the CPU time of its parts counted (the counting itself costs a little)."""
    totals = {"physics": 0.0, "monitor": 0.0, "skills": 0.0, "trees": 0.0}
    patched: list[tuple[type, str, Callable[..., Any]]] = []

    def count(cls: type, name: str, key: str) -> None:
        original = getattr(cls, name)
        patched.append((cls, name, original))
        setattr(cls, name, timed(original, totals, key))

    count(Physics, "step", "physics")
    count(WindowWorld, "_monitor", "monitor")
    count(SkillDriver, "step", "skills")
    count(Runtime, "tick", "trees")
    try:
        sim, _, cpu = episode(seed)
    finally:
        for cls, name, original in patched:
            setattr(cls, name, original)
    rest = cpu - sum(totals.values())
    parts = ", ".join(f"{k} {v:4.2f} s ({100 * v / cpu:2.0f}%)" for k, v in {**totals, "rest": rest}.items())
    print(f"CPU of seed {seed}'s episode ({sim:.1f} s simulated, {cpu:.2f} s CPU): {parts}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    parser.add_argument("--no-split", action="store_true", help="skip the CPU split of one episode")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="bench_window_"))
    timed_job(1000, folder)  # a worker's first job reads and parses what the later ones reuse
    episodes, jobs = [], []
    for seed in args.seeds:
        sim, wall, cpu = episode(seed)
        episodes.append((sim, wall, cpu))
        jsim, jwall, jcpu = timed_job(seed, folder)
        jobs.append((jsim, jwall, jcpu))
        print(f"seed {seed}: episode {sim:5.1f} s simulated in {wall:5.2f} s wall / {cpu:5.2f} s CPU -> "
              f"{sim / wall:5.1f}x / {sim / cpu:5.1f}x real time; job {jwall:5.2f} s wall / {jcpu:5.2f} s CPU -> "
              f"{jsim / jwall:5.1f}x / {jsim / jcpu:5.1f}x")
    print(f"median: episode {statistics.median(s / w for s, w, _ in episodes):5.1f}x wall, "
          f"{statistics.median(s / c for s, _, c in episodes):5.1f}x CPU; job "
          f"{statistics.median(s / w for s, w, _ in jobs):5.1f}x wall, {statistics.median(s / c for s, _, c in jobs):5.1f}x "
          f"CPU")
    per_job = statistics.median(c for _, _, c in jobs)
    print(f"Table I (1,000 jobs) on 2 free cores at {per_job:.2f} s CPU a job: {1000 * per_job / 2 / 60:4.1f} min")
    if not args.no_split:
        split(args.seeds[0])


if __name__ == "__main__":
    main()
