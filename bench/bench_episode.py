"""Real-time factor of whole episodes (physics 240 Hz, frames 20 Hz, camera perception 10 Hz), 1 and 4 panels.

    python bench/bench_episode.py [--repeat N]

Prints, per run, the simulated time, the wall time and the process CPU time, and the real-time factors over both
(the CPU figure is the one to compare on a shared, busy machine: it does not count time the process waited), then
the CPU time split into the physics steps (``Physics.step``: ``stepSimulation`` and the suction cup's check after
it), the camera renders (``Perception.capture``: ``getCameraImage``) and the rest (worker, semantics, monitor,
skills, recording: the Python side).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from cputime import timed
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import ScriptedOperator
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.worker import Subject


def run(panels: int) -> tuple[float, float, float]:
    """One recorded scripted episode with camera perception; (simulated s, wall s, CPU s)."""
    with Episode("panel_installation", panels=panels) as episode:
        episode.reset(Subject.draw(0, 1, "panel_first").plain(), seed=1)
        totals = {"physics": 0.0, "camera": 0.0}
        episode.physics.step = timed(episode.physics.step, totals, "physics")  # type: ignore[method-assign]
        episode.perception.capture = timed(episode.perception.capture, totals, "camera")  # type: ignore[method-assign]
        path = os.path.join(tempfile.mkdtemp(), "bench.jsonl")
        start, cpu = time.perf_counter(), time.process_time()
        outcome = record_episode(episode, open_writer(path, episode), ScriptedOperator, observe=True)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"{panels} panel(s): {episode.time:6.1f} s simulated in {wall:5.2f} s wall / {cpu:5.2f} s CPU -> "
          f"{episode.time / wall:5.1f}x / {episode.time / cpu:5.1f}x real time ({outcome.reason.value})")
    rest = cpu - totals["physics"] - totals["camera"]
    print(f"  CPU: physics steps {totals['physics']:5.2f} s ({100 * totals['physics'] / cpu:2.0f}%), camera renders "
          f"{totals['camera']:5.2f} s ({100 * totals['camera'] / cpu:2.0f}%), the rest {rest:5.2f} s "
          f"({100 * rest / cpu:2.0f}%)")
    return episode.time, wall, cpu


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="runs per panel count (the median is printed)")
    parser.add_argument("--panels", type=int, nargs="*", default=[1, 4])
    args = parser.parse_args()
    for k in args.panels:
        runs = [run(k) for _ in range(args.repeat)]
        if args.repeat > 1:
            print(f"  median over {args.repeat}: {statistics.median(s / w for s, w, _ in runs):5.1f}x wall, "
                  f"{statistics.median(s / c for s, _, c in runs):5.1f}x CPU")
