"""The executive's share of an episode's wall time, and its decision latency in simulated time.

    python bench/bench_executive.py [--episodes N] [--panels K] [--camera segmentation|frustum]

Runs the shipped policy with its guards against simulated subjects and prints:
* wall time split into perception (camera + observation graph), decision (static + dynamic matching), the rest of
  the tree tick (guards, skill leaves), skill stepping, and physics + worker;
* decision latency: simulated time from the last change of the robot's perceptible state before a behaviour
  starts, to the tick that starts it (the camera refreshes at 10 Hz, the tree ticks at 30 Hz).
Targets: the executive (perception + decision + tree) under 10% of wall time; latency within one tree tick.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.matching import DecisionMaker  # noqa: E402
from executive.runtime import Runtime, SkillDriver  # noqa: E402
from sim.episode import Episode  # noqa: E402
from sim.run import SimWorld, compile_for, shipped  # noqa: E402
from sim.worker import Subject  # noqa: E402


class Timer:
    def __init__(self) -> None:
        self.total: dict[str, float] = {}

    def wrap(self, key: str, fn: Any) -> Any:
        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total[key] = self.total.get(key, 0.0) + time.perf_counter() - t0
        return timed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--panels", type=int, default=1)
    parser.add_argument("--camera", choices=("segmentation", "frustum"), default=None)
    args = parser.parse_args()
    compiled = compile_for(shipped("policy.yaml"), shipped("guards.yaml"), None)
    episode = Episode("panels", panels=args.panels, perception=args.camera)
    timer = Timer()
    latencies: list[float] = []
    wall_total = sim_total = 0.0
    successes = 0
    tick_period = 1.0 / 30.0
    for i in range(args.episodes):
        subject = Subject.draw(i, seed=100 + i)
        episode.reset(subject, seed=100 + i)
        compiled.maker.reset()
        world = SimWorld(episode, compiled.maker.observability)
        world.perceive = timer.wrap("perception", world.perceive)  # type: ignore[method-assign]
        world.step = timer.wrap("physics+worker", world.step)  # type: ignore[method-assign]
        maker: DecisionMaker = compiled.maker
        maker.decide = timer.wrap("decision", maker.decide)  # type: ignore[method-assign]
        changes: list[float] = []  # times the perceptible ground truth changed
        last: list[Any] = [None]

        def on_tick(rt: Runtime) -> None:
            obs = rt.compiled.context.observation
            truth = frozenset(r for r in episode.ground_truth().relations
                              if compiled.maker.observability.perceptible(r[0], world.vocabulary.type_of(r[1]),
                                                                          world.vocabulary.type_of(r[2])))
            if truth != last[0]:
                changes.append(rt.world.time)
                last[0] = truth
            del obs

        runtime = Runtime(compiled, world, tick_hz=30.0, on_tick=on_tick)
        runtime.driver.step = timer.wrap("skills", runtime.driver.step)  # type: ignore[method-assign]
        runtime.tick = timer.wrap("tree (all)", runtime.tick)  # type: ignore[method-assign]
        t0 = time.perf_counter()
        result = runtime.run()
        wall_total += time.perf_counter() - t0
        sim_total += result.sim_time
        successes += result.success
        for event in result.events:
            if event["event"] == "skill_started":
                before = [c for c in changes if c <= event["t"] + 1e-9]
                if before:
                    latencies.append(event["t"] - before[-1])
        del maker
    tree_only = timer.total.get("tree (all)", 0.0) - timer.total.get("perception", 0.0) - timer.total.get("decision", 0.0)
    print(f"{args.episodes} episode(s), {args.panels} panel(s), camera {args.camera or 'task default'}: "
          f"{successes} succeeded; {sim_total:.1f} s simulated in {wall_total:.2f} s ({sim_total / wall_total:.1f}x real time)")
    executive = timer.total.get("tree (all)", 0.0)
    for key, value in (("perception", timer.total.get("perception", 0.0)),
                       ("decision (matching)", timer.total.get("decision", 0.0)),
                       ("tree ticks (guards, leaves, log)", tree_only),
                       ("skills stepping", timer.total.get("skills", 0.0)),
                       ("physics + worker", timer.total.get("physics+worker", 0.0))):
        print(f"  {key:<34} {value:7.3f} s  {100 * value / wall_total:5.1f}%")
    print(f"  executive total (perception + decision + tree): {100 * executive / wall_total:.1f}% of wall time "
          "(target < 10%)")
    if latencies:
        print(f"  decision latency (simulated): median {1000 * statistics.median(latencies):.0f} ms, "
              f"max {1000 * max(latencies):.0f} ms over {len(latencies)} behaviour starts "
              f"(one tree tick = {1000 * tick_period:.0f} ms)")


if __name__ == "__main__":
    main()
