"""What the oracle (``executive.oracle``) costs: the same episodes with and without it, CPU time per episode.

    python bench/bench_oracle.py [--episodes N] [--panels K] [--window N]

Runs the shipped panel policy with its guards on subjects 0..N-1 (seed 100 + i), each episode twice — without the
oracle, then with it — and prints the process CPU time of each and the oracle's share of the episode with it; then
the same for N window episodes (two robots, an oracle each). The oracle only observes, so both runs of an episode
are the same episode (same ticks, same outcome); the script checks that too. The share printed is the CPU time
inside ``World.truth`` and ``Oracle.tick`` over the episode's (the difference of the two runs is printed too; on a shared machine it is
noisier). Target: under 15% of an episode (then
experiments run with it by default).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.oracle import Oracle  # noqa: E402
from sim.panel_installation.run import SimWorld, compile_for, run_episode, shipped  # noqa: E402
from sim.panel_installation.worker import Subject  # noqa: E402
from sim.window_installation.run import AgentWorld  # noqa: E402


SPENT = [0.0]
"""CPU seconds the oracle took: ``World.truth()`` (the truth as an observation) and ``Oracle.tick`` (deciding on it
and comparing)."""


def _timed(fn: Any) -> Any:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            SPENT[0] += time.process_time() - start
    return wrapper


Oracle.tick = _timed(Oracle.tick)  # type: ignore[method-assign]
SimWorld.truth = _timed(SimWorld.truth)  # type: ignore[method-assign]
AgentWorld.truth = _timed(AgentWorld.truth)  # type: ignore[method-assign]


def timed(run: Any) -> tuple[float, Any]:
    start = time.process_time()
    result = run()
    return time.process_time() - start, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--panels", type=int, default=1)
    parser.add_argument("--window", type=int, default=1, help="window episodes (0: none)")
    args = parser.parse_args()
    compiled = compile_for(shipped("policy.yaml"), shipped("guards.yaml"), None)
    shares = []
    for i in range(args.episodes):
        def run(oracle: bool, i: int = i) -> Any:
            return run_episode(compiled, subject=Subject.draw(i, 100 + i), seed=100 + i, panels=args.panels,
                               idle_stop=20.0, oracle=oracle)
        off, a = timed(lambda: run(False))
        SPENT[0] = 0.0
        on, b = timed(lambda: run(True))
        same = (a.ticks, a.outcome) == (b.ticks, b.outcome)
        shares.append(SPENT[0] / on)
        print(f"panels {args.panels}, subject {i}, seed {100 + i}: {a.ticks} ticks, {a.sim_time:.1f} s simulated; CPU "
              f"{off:.2f} s without, {on:.2f} s with the oracle ({100 * (on - off) / on:+.1f}%), of which "
              f"{SPENT[0]:.2f} s in the oracle ({100 * SPENT[0] / on:.1f}%); same episode: {same}; "
              f"agree {b.oracle['agree']}/{b.oracle['ticks']}")
    if args.window:
        from sim.window_installation.run import load_agents, run_window
        from sim.window_installation.run import shipped as window_shipped
        from sim.window_installation.world import WindowWorld

        with WindowWorld("window_installation") as world:
            agents = load_agents({"ugv": window_shipped("ugv.yaml"), "arm": window_shipped("arm.yaml")},
                                 window_shipped("guards.yaml"), None, world.task.agents)
            for seed in range(args.window):
                off, (oa, ra) = timed(lambda: run_window(agents, seed=seed, world=world, oracle=False))
                SPENT[0] = 0.0
                on, (ob, rb) = timed(lambda: run_window(agents, seed=seed, world=world, oracle=True))
                shares.append(SPENT[0] / on)
                print(f"window, seed {seed}: {sum(r.ticks for r in ra.values())} ticks; CPU {off:.2f} s without, "
                      f"{on:.2f} s with ({100 * (on - off) / on:+.1f}%), of which {SPENT[0]:.2f} s in the oracles "
                      f"({100 * SPENT[0] / on:.1f}%); same outcome: {oa.record_fields() == ob.record_fields()}")
    print(f"oracle's share (World.truth + Oracle.tick) of an episode's CPU time: median {100 * statistics.median(shares):.1f}%, "
          f"max {100 * max(shares):.1f}% over {len(shares)} episodes (target < 15%)")


if __name__ == "__main__":
    main()
