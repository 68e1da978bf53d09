"""Realism check: 20 demonstrations by 10 subjects (two each), learned into ESEC models; how many states each.

The paper (section 4.1) reports between 14 and 28 states per demonstration. Run:
    python bench/realism.py [--subjects 10] [--seed 0] [--out DIR]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from executive.learning import learn_model
from executive.recording import read_recording
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import ScriptedOperator
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.worker import Subject


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subjects", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", help="keep the recordings here")
    args = parser.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="wrc-realism-"))
    out.mkdir(parents=True, exist_ok=True)
    counts: list[int] = []
    failures = 0
    with Episode("panel_installation", panels=1) as episode:
        for index in range(args.subjects):
            for demo in range(2):
                seed = args.seed + demo
                subject = Subject.draw(index, args.seed)
                episode.reset(subject, seed=seed)
                path = out / f"subject{index:02d}_demo{demo}.jsonl"
                outcome = record_episode(episode, open_writer(path, episode, seed=seed), ScriptedOperator,
                                         observe=False)
                model, _ = learn_model(read_recording(path))
                counts.append(len(model.states))
                failures += not outcome.success
                print(f"{path.name}: {subject.strategy:14s} {outcome.reason.value:14s} states={len(model.states):3d} "
                      f"behaviours={model.behaviours}")
    print(f"\n{len(counts)} demonstrations ({failures} not successful): states min {min(counts)}, "
          f"median {statistics.median(counts)}, max {max(counts)} (paper: 14..28)")


if __name__ == "__main__":
    main()
