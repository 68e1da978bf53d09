"""The window task with both robots: a demonstration recorded with a scripted two-robot operator, and an episode run
by two executives (the UGV's policy and the arm's), each robot its own runtime, one world (``executive.team``).

``wrc record --task window_installation -o demo.jsonl [--seed S]`` and ``wrc run --task window_installation
[--seed S] [--log run.jsonl]`` land here (``sim.panel_installation.task.scene_of`` says which world a task file builds).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from executive.commands.output import writing
from executive.commands.viewer_options import log_poses, viewing
from executive.compiler import CompiledPolicy, compile_tree
from executive.datafiles import policy_default, policy_folders
from executive.esec import ESECModel
from executive.guards import GuardSet, load_guards
from executive.learning import DEFAULT_FLICKER_WINDOW
from executive.observability import Observability, load_observability
from executive.oracle import summary_line
from executive.policy import guard_schema, load_policy
from executive.recording import RecordingWriter
from executive.runtime import RunLogWriter, Runtime
from executive.team import AgentLog, Team
from sim.demonstrator import demonstrate
from sim.faults import Fault, FaultInjector
from sim.siteview import SiteView
from sim.window_installation.task import SCENE
from sim.window_installation.world import RELATION_KINDS, VARIABLES, Outcome, WindowWorld, check_faults
from skills import registry
from skills.suction_arm import LOST_OBJECT

TASK = "window_installation"

SCRIPT: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("ugv", "drive_to", {"location": "goal"}),
    ("arm", "pick", {"object": "window"}),
    ("arm", "install", {"object": "window", "target": "opening"}),
    ("arm", "release", {}),
    ("arm", "retract", {}),
)
"""The scripted operator's calls, in order: each starts once the one before it has ended (and the UGV is at rest)."""
MAX_RECOVERIES = 2
"""Lost grips the scripted operator recovers from in one demonstration; the next ends it (``skill_failure``)."""


def shipped(name: str) -> Path:
    """A file of the task's shipped policy folder, as every command finds it (``policies/window_installation/``:
    ``ugv.yaml`` and ``arm.yaml``, learned from ``demonstration.jsonl``, and the ``guards.yaml`` and
    ``perception.yaml`` both use)."""
    return Path(str(policy_folders()[TASK])) / name


# ------------------------------------------------------------------------------------------------ demonstration


def record(world: WindowWorld, path: str | Path, *, seed: int, faults: Sequence[Fault] = (),
           sink: Any = None) -> Outcome:
    """Reset ``world`` to ``seed``, let the scripted operator drive both robots through the task and write the
    demonstration (``wrc-demo/1``: frames at the task's record rate, every call with its ``agent``); ``faults``:
    what the world injects (:mod:`sim.faults`); ``sink``: also given every record as it is written (a live
    viewer: :class:`sim.bodylog.RecordingFeed`)."""
    world.reset(seed)
    world.faults = FaultInjector.of(check_faults(faults))
    writer = RecordingWriter(path, task=TASK, robot="arm", entities=world.entities, relations=RELATION_KINDS,
                             variables=VARIABLES, sink=sink, agents=list(world.robots), scene=SCENE, seed=seed)
    recovered: list[str] = []

    def recover(agent: str, skill: str, message: str) -> list[tuple[str, str, dict[str, Any]]]:
        """After a lost grip (the window not on the floor: the episode goes on), pick it again from where it lies
        and make the calls from the pick to the one that failed again (at most :data:`MAX_RECOVERIES` times)."""
        if agent != "arm" or LOST_OBJECT not in message or len(recovered) >= MAX_RECOVERIES:
            return []
        recovered.append(skill)
        names = [name for _, name, _ in SCRIPT]
        return [(a, n, dict(g)) for a, n, g in SCRIPT[names.index("pick"):names.index(skill) + 1]]

    return demonstrate(world, writer, SCRIPT, robots=world.robots, models=world.models,
                       cue=lambda behaviour: world.variables()["ugv_speed"] <= world.task.arrive_speed
                       and not world.window_falling, started=world.behaviour_started, recover=recover)


# ------------------------------------------------------------------------------------------------ executives


class AgentWorld(SiteView):
    """The world as one robot's runtime sees it (``executive.runtime.World``): its robot, every relation of the
    site's perception (cameras and the arm's force sensor), the monitored variables. The team steps the world."""

    def __init__(self, world: WindowWorld, agent: str, observability: Observability) -> None:
        super().__init__(world, observability, RELATION_KINDS)
        self.agent = agent

    @property
    def robot(self) -> Any:
        return self.world.robots[self.agent]

    def step(self) -> None:
        """Nothing: the team steps the shared world once per control cycle."""

    def behaviour_started(self, name: str) -> None:
        self.world.behaviour_started(self.agent, name)


def compile_agent(model: ESECModel, robot_model: str, guards: GuardSet | None,
                  observability: Observability) -> CompiledPolicy:
    return compile_tree(model, guards, observability, skills=registry.SkillRegistry(), robot_model=robot_model,
                        smoothing=DEFAULT_FLICKER_WINDOW)


def load_agents(policies: Mapping[str, str | Path], guards: str | Path | None, perception: str | Path | None,
                task_agents: Mapping[str, str]) -> dict[str, CompiledPolicy]:
    """Each robot's compiled policy (its model is the one learned for it: ``robot`` = the agent)."""
    out: dict[str, CompiledPolicy] = {}
    for agent, path in policies.items():
        model = next((m for m in load_policy(path).models if m.robot == agent), None)
        if model is None:
            raise ValueError(f"{path}: no model of the policy is learned for {agent!r} (wrc learn --agent {agent})")
        where = perception or policy_default(path, model.task, "perception.yaml") or shipped("perception.yaml")
        observability = load_observability(where)
        guard_set = load_guards(guards, guard_schema(model, registry.available())) if guards else None
        out[agent] = compile_agent(model, task_agents[agent], guard_set, observability)
    return out


def run_window(compiled: Mapping[str, CompiledPolicy], *, seed: int, world: WindowWorld | None = None,
               log_path: str | Path | None = None, tick_hz: float | None = None,
               log_sink: Any = None, oracle: bool = False, faults: Sequence[Fault] = (), log_poses: bool = False,
               **log_header: Any) -> tuple[Outcome, dict[str, Any]]:
    """One episode with every robot run by its own executive; returns the world's outcome and each runtime's
    result. ``oracle``: an oracle per robot decides on the ground truth beside its executive (``executive.oracle``;
    each runtime's result carries its summary). ``faults``: what the world injects (:mod:`sim.faults`; the
    outcome lists them, and any drop). ``log_poses``: the run log also holds the scene and, every tick, the poses
    (:mod:`sim.bodylog`; the site has no camera image)."""
    own = world is None
    w = world or WindowWorld(TASK)
    try:
        w.reset(seed)
        w.faults = FaultInjector.of(check_faults(faults))
        hz = tick_hz or w.task.tick_hz
        log = RunLogWriter(log_path, sink=log_sink, task=TASK, agents=list(compiled), seed=seed, tick_hz=hz,
                           **log_header)
        runtimes = {}
        poses = pose_logger(w, log.write) if log_poses else None
        for agent, policy in compiled.items():
            policy.reset()
            view = AgentWorld(w, agent, policy.maker.observability)
            runtimes[agent] = Runtime(policy, view, tick_hz=hz, log=AgentLog(log, agent), oracle=oracle,
                                      on_tick=poses if not runtimes else None)
        team = Team(runtimes, step=w.step, finished=lambda: w.finished, clock=lambda: w.time, log=log)
        results = team.run()
        return w.outcome(), results
    finally:
        if own:
            w.close()


def pose_logger(w: WindowWorld, write: Any) -> Any:
    """The site's scene now, then its poses every time it is called (the first robot's ticks, a recording's
    frames), given to ``write`` (a run log's, a live viewer's)."""
    from sim.bodylog import BodyLog, PoseLogger

    named = ((w.physics.floor_id, "floor"), (w.wall_id, "wall"), (w.window_id, "window"))
    names = {body: name for body, name in named if body is not None}
    robots = {agent: (robot.body_id, w.models[agent].urdf_path) for agent, robot in w.robots.items()}
    return PoseLogger(BodyLog(w.physics.client, names, robots), write, lambda: w.time)


# ------------------------------------------------------------------------------------------------ CLI


def record_main(args: argparse.Namespace) -> int:
    """``wrc record --task window_installation``."""
    from sim.bodylog import RecordingFeed

    with WindowWorld(args.task, gui=getattr(args, "gui", False)) as world:
        with viewing(args, name=f"wrc record --task {TASK}: seed {args.seed}", agents=list(world.robots),
                     camera=False) as viewer:
            feed = RecordingFeed(viewer, lambda write: pose_logger(world, write)) if viewer is not None else None
            with writing(args.output, streamed=True) as path:
                outcome = record(world, path, seed=args.seed, faults=getattr(args, "fault", None) or (), sink=feed)
    verdict = "success" if outcome.success else f"failure ({outcome.reason})"
    stages = ", ".join(f"{k} {'yes' if v is not None else 'no'}" for k, v in outcome.stages.items())
    print(f"{args.output}: window installation, seed {args.seed}: {verdict} at t={outcome.t:.2f} s ({stages})")
    _print_drops(outcome)
    return 0 if outcome.success else 1


def _print_drops(outcome: Outcome) -> None:
    """One line per injected fault and per drop of the window (nothing when there was none)."""
    for fault in outcome.details.get("faults", ()):
        print(f"fault: {fault['fault']} at t={fault['t']:.2f} s for {fault['seconds']:g} s (during {fault['during']})")
    for drop in outcome.details.get("drops", ()):
        x, y, z = drop["at"]
        print(f"drop: the {drop['entity']} left the cup at t={drop['t']:.2f} s ({drop['how']}) and landed on the "
              f"{drop['on']} at t={drop['landed']:.2f} s, centre ({x:.3f}, {y:.3f}, {z:.3f}) m, tilted "
              f"{drop['tilt']:.1f} deg")


def run_main(args: argparse.Namespace) -> int:
    """``wrc run --task window_installation``: both robots' shipped policies (``--policy AGENT=FILE`` to give
    others). Exit 0 when the window is installed."""
    policies: dict[str, str | Path] = {"ugv": shipped("ugv.yaml"), "arm": shipped("arm.yaml")}
    for item in getattr(args, "agent_policy", None) or []:
        agent, _, path = item.partition("=")
        if agent not in policies or not path:
            raise ValueError(f"--agent-policy {item!r}: expected AGENT=FILE with AGENT one of {', '.join(policies)}")
        policies[agent] = path
    guards = None if args.no_guards else (args.guards or shipped("guards.yaml"))
    start = time.perf_counter()
    with WindowWorld(args.task, gui=args.gui) as world:
        compiled = load_agents(policies, guards, args.perception, world.task.agents)
        with viewing(args, name=f"wrc run --task {TASK}: seed {args.seed}", agents=list(policies),
                     camera=False) as viewer:
            with writing(args.log, streamed=True) as log_path:
                outcome, results = run_window(compiled, seed=args.seed, world=world, log_path=log_path,
                                              tick_hz=getattr(args, "tick_hz", None),
                                              oracle=not getattr(args, "no_oracle", False),
                                              faults=getattr(args, "fault", None) or (), log_poses=log_poses(args),
                                              log_sink=viewer.add if viewer is not None else None,
                                              policies={k: str(v) for k, v in policies.items()},
                                              guards=str(guards) if guards else None)
    wall = time.perf_counter() - start
    verdict = "success" if outcome.success else f"failure ({outcome.reason})"
    stages = ", ".join(f"{k} {'yes' if v is not None else 'no'}" for k, v in outcome.stages.items())
    ticks = sum(r.ticks for r in results.values())
    print(f"{verdict}: window installation, seed {args.seed} ({stages}), {outcome.t:.1f} s simulated in {wall:.1f} s "
          f"({outcome.t / wall:.0f}x real time), {ticks} ticks of {len(results)} executives; run log {args.log}")
    _print_drops(outcome)
    for agent, result in results.items():
        if result.oracle is not None:
            print(f"{agent} {summary_line(result.oracle)}")
    if args.picture:
        from executive.display import render_tree

        for agent, policy in compiled.items():
            target = Path(args.picture)
            written = render_tree(policy.root, target.with_name(f"{target.stem}_{agent}{target.suffix}"))
            print(f"tree picture ({agent}) {written}")
    return 0 if outcome.success else 1
