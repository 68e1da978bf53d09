"""Real-time factor of whole episodes (physics 240 Hz, frames 20 Hz, camera perception 10 Hz), 1 and 4 panels.

    python bench/bench_episode.py [--repeat N]

Prints, per run, the simulated time, the wall time and the process CPU time, and the real-time factors over both
(the CPU figure is the one to compare on a shared, busy machine: it does not count time the process waited).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from sim.episode import Episode
from sim.operator import ScriptedOperator
from sim.recorder import open_writer, record_episode
from sim.worker import Subject


def run(panels: int) -> tuple[float, float, float]:
    """One recorded scripted episode with camera perception; (simulated s, wall s, CPU s)."""
    with Episode("panels", panels=panels) as episode:
        episode.reset(Subject.draw(0, 1, "panel_first").plain(), seed=1)
        path = os.path.join(tempfile.mkdtemp(), "bench.jsonl")
        start, cpu = time.perf_counter(), time.process_time()
        outcome = record_episode(episode, open_writer(path, episode), ScriptedOperator, observe=True)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"{panels} panel(s): {episode.time:6.1f} s simulated in {wall:5.2f} s wall / {cpu:5.2f} s CPU -> "
          f"{episode.time / wall:5.1f}x / {episode.time / cpu:5.1f}x real time ({outcome.reason.value})")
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
