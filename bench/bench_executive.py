"""The executive's share of an episode's wall time, and its decision latency in simulated time.

    python bench/bench_executive.py [--episodes N] [--panels K] [--camera segmentation|frustum]

Runs the shipped policy with its guards against simulated subjects and prints:
* wall time split into the simulated sensors (camera render, contact queries, monitored variables: what a real
  robot's sensors would do), the executive (building the observation graph, static + dynamic matching, the rest
  of the tree tick: guards, skill leaves, run log), skill stepping, and physics + worker;
* decision latency: simulated time from a behaviour's precondition becoming true to the tick that starts it. The
  precondition is judged on perfect information: a second decision maker fed the whole ground truth (every entity
  in view) decides that behaviour and its guards hold. The robot itself sees through its camera (10 Hz).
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

from executive.compiler import behaviour_moves  # noqa: E402
from executive.decision import DecisionMaker  # noqa: E402
from executive.observation import Observation  # noqa: E402
from executive.runtime import Runtime  # noqa: E402
from sim.panel_installation.episode import Episode  # noqa: E402
from sim.panel_installation.run import SimWorld, compile_for, shipped  # noqa: E402
from sim.panel_installation.safety import safety_layer  # noqa: E402
from sim.panel_installation.worker import Subject  # noqa: E402
from skills.registry import SkillRegistry  # noqa: E402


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
    skills = SkillRegistry()
    episode = Episode("panel_installation", panels=args.panels, perception=args.camera)
    timer = Timer()
    build = Observation.build.__func__  # type: ignore[attr-defined]
    Observation.build = classmethod(timer.wrap("observation graph", build))  # type: ignore[method-assign]
    latencies: list[float] = []
    wall_total = sim_total = 0.0
    successes = 0
    unmatched = 0
    tick_period = 1.0 / 30.0
    for i in range(args.episodes):
        subject = Subject.draw(i, seed=100 + i)
        episode.reset(subject, seed=100 + i)
        compiled.reset()
        world = SimWorld(episode, compiled.maker.observability)
        world.perceive = timer.wrap("perception", world.perceive)  # type: ignore[method-assign]
        world.step = timer.wrap("physics+worker", world.step)  # type: ignore[method-assign]
        maker: DecisionMaker = compiled.maker
        maker.decide = timer.wrap("decision", maker.decide)  # type: ignore[method-assign]
        oracle = DecisionMaker(compiled.model, compiled.maker.observability)
        ready_since: dict[str, float] = {}  # behaviour -> time its precondition has held since

        def on_tick(rt: Runtime) -> None:
            truth = episode.ground_truth().relations
            full = build(Observation, rt.world.time, truth, world.vocabulary, compiled.maker.observability,
                         [e.id for e in episode.entities])
            decided = oracle.decide(full).behaviour
            ctx = rt.compiled.context
            guards = compiled.guards
            calls = compiled.branches[decided][0].calls if decided in compiled.branches else ()
            holds = guards is None or all(guards.evaluate(g, ctx.guard_context())
                                          for g in guards.attached(decided, moves=behaviour_moves(calls, skills)))
            for b in list(ready_since):
                if b != decided or not holds:
                    del ready_since[b]
            if decided != "wait" and holds:
                ready_since.setdefault(decided, rt.world.time)
            for event in ctx.events:
                if event["event"] == "skill_started" and event not in seen_starts:
                    seen_starts.append(event)
                    if event["behaviour"] in ready_since:
                        latencies.append(max(0.0, event["t"] - ready_since[event["behaviour"]]))
                    else:  # the robot started before perfect information agreed: no delay to measure
                        early.append(event["behaviour"])
                        latencies.append(0.0)

        seen_starts: list[dict[str, Any]] = []
        early: list[str] = []

        safety = safety_layer(episode, compiled.guards)
        safety.failing = timer.wrap("safety layer", safety.failing)  # type: ignore[method-assign]
        # What the layer reads (the monitored variables, the true contacts) is the robot's safety sensors: sensor
        # time, as the camera's is, not the executive's.
        safety.context = timer.wrap("safety sensors", safety.context)  # type: ignore[method-assign]
        runtime = Runtime(compiled, world, tick_hz=30.0, on_tick=timer.wrap("bench bookkeeping", on_tick),
                          safety=safety)
        runtime.driver.step = timer.wrap("skills", runtime.driver.step)  # type: ignore[method-assign]
        runtime.tick = timer.wrap("tree (all)", runtime.tick)  # type: ignore[method-assign]
        t0 = time.perf_counter()
        result = runtime.run()
        wall_total += time.perf_counter() - t0
        sim_total += result.sim_time
        successes += result.success
        print(f"  episode {i}: subject {i} ({subject.strategy}), seed {100 + i}: {result.outcome.get('reason')} "
              f"at {result.sim_time:.1f} s")
        unmatched += len(early)
        del maker
    graph = timer.total.get("observation graph", 0.0)
    safety_sensors = timer.total.get("safety sensors", 0.0)
    sensors = timer.total.get("perception", 0.0) - graph + safety_sensors
    bookkeeping = timer.total.get("bench bookkeeping", 0.0)
    wall_total -= bookkeeping
    tree_only = (timer.total.get("tree (all)", 0.0) - timer.total.get("perception", 0.0)
                 - timer.total.get("decision", 0.0) - bookkeeping)
    print("(wall time below excludes this benchmark's own bookkeeping: the perfect-information decision maker)")
    print(f"{args.episodes} episode(s), {args.panels} panel(s), camera {args.camera or 'task default'}: "
          f"{successes} succeeded; {sim_total:.1f} s simulated in {wall_total:.2f} s ({sim_total / wall_total:.1f}x real time)")
    layer = timer.total.get("safety layer", 0.0) - safety_sensors
    executive = graph + timer.total.get("decision", 0.0) + tree_only + layer
    for key, value in (("sensors (camera, contacts, safety sensors; sim)", sensors),
                       ("observation graph", graph),
                       ("decision (matching)", timer.total.get("decision", 0.0)),
                       ("tree ticks (guards, leaves, log)", tree_only),
                       ("safety layer (motion guards)", layer),
                       ("skills stepping, without the layer", timer.total.get("skills", 0.0) - layer - safety_sensors),
                       ("physics + worker", timer.total.get("physics+worker", 0.0))):
        print(f"  {key:<34} {value:7.3f} s  {100 * value / wall_total:5.1f}%")
    print(f"  executive (observation graph + decision + tree + safety layer): {100 * executive / wall_total:.1f}% of wall time "
          "(target < 10%)")
    if latencies:
        within = sum(1 for x in latencies if x <= tick_period + 1e-9)
        print(f"  decision latency (simulated): median {1000 * statistics.median(latencies):.0f} ms, "
              f"max {1000 * max(latencies):.0f} ms over {len(latencies)} behaviour starts; {within} within one "
              f"tree tick ({1000 * tick_period:.0f} ms); {unmatched} of them started before perfect information agreed (counted as 0)")


if __name__ == "__main__":
    main()
