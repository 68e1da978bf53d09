"""Real-time factor of whole episodes (physics 240 Hz, frames 20 Hz, camera perception 10 Hz), 1 and 4 panels.

    python bench/bench_episode.py
"""

from __future__ import annotations

import os
import tempfile
import time

from sim.episode import Episode
from sim.operator import ScriptedOperator
from sim.recorder import open_writer, record_episode
from sim.worker import Subject


def run(panels: int) -> None:
    with Episode("panels", panels=panels) as episode:
        episode.reset(Subject.draw(0, 1, "panel_first").plain(), seed=1)
        path = os.path.join(tempfile.mkdtemp(), "bench.jsonl")
        start = time.perf_counter()
        outcome = record_episode(episode, open_writer(path, episode), ScriptedOperator, observe=True)
        wall = time.perf_counter() - start
    print(f"{panels} panel(s): {episode.time:6.1f} s simulated in {wall:5.2f} s -> {episode.time / wall:5.1f}x real "
          f"time ({outcome.reason.value})")


if __name__ == "__main__":
    for k in (1, 4):
        run(k)
