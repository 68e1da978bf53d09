"""Run the executive against the simulated world: ``wrc run``.

:class:`SimWorld` adapts an :class:`~sim.panel_installation.episode.Episode` to the runtime's
:class:`executive.runtime.World`: the robot's observation (tool camera + force sensor, refreshed at the camera rate),
the monitored variables, one physics step per control cycle, and the episode's outcome.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from executive.attempts import DEFAULT_MAX_ATTEMPTS
from executive.commands.output import writing
from executive.commands.viewer_options import log_poses, viewing
from executive.compiler import CompiledPolicy, compile_tree
from executive.datafiles import policy_default, shipped_policy
from executive.debounce import Debounce
from executive.esec import ESECModel
from executive.events import EventName
from executive.guards import load_guards
from executive.learning import DEFAULT_FLICKER_WINDOW
from executive.observability import Observability, load_observability
from executive.observation import Observation
from executive.policy import load_policy
from executive.runtime import RunLogWriter, RunResult, Runtime
from executive.world import Vocabulary
from sim.faults import Fault, FaultInjector, out_of_reach
from sim.outcome import Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.perception import Noise
from sim.panel_installation.safety import safety_layer
from sim.panel_installation.takeover import DEFAULT_AFTER, DEFAULT_CONTEXT, Span, Takeover, correction_path, summary
from sim.panel_installation.task import load_task
from sim.panel_installation.worker import Subject, load_strategy
from sim.runreport import report_run
from sim.siteview import skill_failure
from skills.registry import SkillRegistry

DEFAULT_TICK_HZ = 30.0
"""The executive's tick rate in this task without ``--tick-hz`` (the plugin's ``TaskInfo.tick_hz``)."""


def shipped(name: str) -> Path:
    """A file of the shipped policy's folder (policy.yaml, guards.yaml, perception.yaml): the default policy of every
    command (``executive.datafiles.shipped_policy``), here the panel-installation one."""
    return shipped_policy().with_name(name)


class SimWorld:
    """An episode as the runtime sees it."""

    def __init__(self, episode: Episode, observability: Observability, *, camera_hz: float = 10.0) -> None:
        self.episode = episode
        self.observability = observability
        self.vocabulary = Vocabulary.build(episode.entities, episode.relation_kinds)
        self._camera_period = 1.0 / camera_hz
        self._next_camera = 0.0
        self._view: frozenset[str] = frozenset()
        self._missed: frozenset[tuple[str, str, str]] = frozenset()
        self._false: frozenset[tuple[str, str, str]] = frozenset()
        self._everything = Observability.everything(list(episode.relation_kinds))
        self._ids = [e.id for e in episode.entities]

    @property
    def robot(self) -> Any:
        return self.episode.robot

    @property
    def time(self) -> float:
        return self.episode.time

    @property
    def control_period(self) -> float:
        return float(self.episode.robot.control_period)

    @property
    def finished(self) -> bool:
        return self.episode.finished

    def perceive(self) -> tuple[Observation, Mapping[str, Any]]:
        t = self.episode.time
        truth = self.episode.ground_truth().relations
        blackout = self.episode.faults.active("blackout", t)
        if blackout:
            self._view, self._missed, self._false = frozenset(), frozenset(), frozenset()
            self._next_camera = t  # the first render after the blackout is at once
        elif t >= self._next_camera:
            # The camera renders at its own rate; between renders the same entities are taken as in view, and the
            # same perception errors (missed and false relations of that render) persist.
            self._view, perceived = self.episode.observe_graph()
            self._next_camera = t + self._camera_period
            if self.episode.perception.noise.miss or self.episode.perception.noise.false:
                seen = set(self._view) | {"robot"}
                spatial = {r for r in truth if self.episode.relation_kinds.get(r[0]) == "spatial"
                           and r[1] in seen and r[2] in seen}
                self._missed = frozenset(spatial - perceived)
                self._false = frozenset(r for r in perceived - truth if r[0] != "attached")
        view = set(self._view) | {"robot"}
        relations = [r for r in truth if r[1] in view and r[2] in view and r not in self._missed]
        relations.extend(r for r in self._false if r not in truth)
        if self.episode.robot.suction_holding():
            held = self.episode.scene.entity_of.get(self.episode.robot.held_body)
            if held is not None:
                view.add(held)
                relations.append(("attached", "robot", held))
        obs = Observation.build(t, relations, self.vocabulary, self.observability, view)
        return obs, self.episode.variables()

    def truth(self) -> Observation:
        """The whole ground truth now, for the oracle (``executive.oracle``): every entity in view, every relation
        perceptible, no noise, no blackout. The robot never sees it."""
        return Observation.build(self.episode.time, self.episode.ground_truth().relations, self.vocabulary,
                                 self._everything, self._ids)

    def step(self) -> None:
        self.episode.step_physics(1)

    def outcome(self) -> Mapping[str, Any]:
        return self.episode.outcome().record_fields()

    def activity(self) -> str | None:
        doing = getattr(self.episode.worker, "activity", None)
        return str(doing) if doing else None

    def behaviour_started(self, name: str) -> None:
        self.episode.behaviour_started(name)

    def give_up(self, behaviour: str, goal: Mapping[str, Any], attempts: int, message: str) -> None:
        """The executive gave up on ``behaviour`` at ``goal`` (``executive.attempts``): the episode ends at once as
        a ``skill_failure`` naming the skill, its goal, the attempts and the last failure's message."""
        details = skill_failure(behaviour, goal, attempts, message)
        self.episode.report_skill_failure(details.pop("skill"), details.pop("message"), **details)


def compile_for(policy: str | Path, guards: str | Path | None, perception: str | Path | None,
                model: str | None = None, *, max_attempts: int = DEFAULT_MAX_ATTEMPTS) -> CompiledPolicy:
    """Compile a model of a policy file with a guard file (None: no guards) and a perception file (None: the
    policy's default, ``executive.datafiles.policy_default``); the executive gives up on a behaviour after
    ``max_attempts`` failures in a row at one goal (``executive.attempts``)."""
    return compile_model(load_policy(policy).model(model), policy, guards, perception, max_attempts=max_attempts)


def compile_model(esec: ESECModel, policy: str | Path, guards: str | Path | None,
                  perception: str | Path | None, *, max_attempts: int = DEFAULT_MAX_ATTEMPTS) -> CompiledPolicy:
    """:func:`compile_for` with the model already read from ``policy``."""
    if perception is None:
        perception = policy_default(policy, esec.task, "perception.yaml")
    observability = (load_observability(perception) if perception
                     else Observability.everything(list(esec.vocabulary.relation_kinds)))
    guard_set = load_guards(guards) if guards else None
    # Observations are smoothed with the window the demonstrations were smoothed with when learning.
    return compile_tree(esec, guard_set, observability, skills=SkillRegistry(), smoothing=DEFAULT_FLICKER_WINDOW,
                        max_attempts=max_attempts)


class IdleStop:
    """Ends an episode as a ``deadlock`` once both agents have been idle for ``seconds`` of simulated time.

    Idle means: the robot owns no behaviour (nothing started, running or halted) or the one it owns is held at rest
    (a guard keeps it still: nothing is commanded to move), the worker is in a ``wait`` step (or has finished its
    program), and the true semantic graph has not changed. Nothing in such a world moves, so
    without perception noise it would stay so until the task's timeout; stopping saves that time and names the
    state the robot was stuck in. Call it after every tree tick (the runtime's ``on_tick``).
    """

    def __init__(self, seconds: float) -> None:
        if seconds <= 0:
            raise ValueError(f"idle stop must be a positive number of seconds, got {seconds}")
        self.seconds = seconds
        self._idle = Debounce(seconds, at_once=False)

    def __call__(self, rt: Runtime) -> None:
        world = rt.world
        episode: Episode = world.episode  # type: ignore[attr-defined]
        ctx = rt.compiled.context
        activity = str(getattr(episode.worker, "activity", ""))
        graph = episode.ground_truth().relations
        at_rest = ctx.active is None or (not episode.robot.commanded_motion
                                         and episode.semantics.robot_speed() <= episode.task.referee.moving_speed)
        idle = at_rest and (activity.startswith("waiting") or activity == "done")
        if self._idle.update(idle, episode.time, graph):
            d = ctx.decision
            episode.fail(Reason.DEADLOCK, idle_for=round(self._idle.held_for(episode.time), 3),
                         candidates=list(d.dynamic) if d else [], decision=d.behaviour if d else None,
                         note=d.note if d else "", worker=activity)


def run_episode(compiled: CompiledPolicy, *, subject: Subject, seed: int, panels: int = 1,
                task: str = "panel_installation",
                tick_hz: float = 30.0, camera_hz: float = 10.0, log_path: str | Path | None = None,
                gui: bool = False, perception: str | None = None, noise: Noise | None = None,
                episode: Episode | None = None, max_time: float | None = None, idle_stop: float | None = None,
                on_tick: Any = None, log_sink: Any = None, faults: Sequence[Fault] = (), oracle: bool = False,
                stop_scale: float | None = None, takeover: TakeoverRun | None = None, log_poses: bool = False,
                **log_header: Any) -> RunResult:
    """One episode of the executive in the sim (a given ``episode`` is reset and reused).

    ``idle_stop``: end the episode as a deadlock after this many seconds of both agents idle (:class:`IdleStop`).
    ``log_sink``: called with every run-log record as it is written.
    ``faults``: what the world injects (:mod:`sim.faults`); logged in the outcome record.
    ``oracle``: decide on the ground truth beside the executive and compare (``executive.oracle``; it only observes:
    the run log gains its fields, the result its summary).
    ``stop_scale``: the robot's stop limits at this multiple of its motion limits, for the simulated robot and the
    skills alike (``Episode(stop_scale=...)``; a given ``episode`` must have been built with it).
    ``takeover``: an operator takes the robot when the executive is stuck and hands it back
    (:mod:`sim.panel_installation.takeover`); the correction recording is written when a takeover happened (its
    path is the result's ``correction``, its takeovers the result's ``takeovers``).
    ``log_poses``: the run log also holds the scene, the poses at the tick rate and the camera's segmentation image
    at the camera rate (:mod:`sim.bodylog`).
    """
    own = episode is None
    ep = episode or Episode(task, panels=panels, gui=gui, perception=perception, noise=noise, stop_scale=stop_scale)
    if ep.model.stop_scale != stop_scale:
        raise ValueError(f"run_episode: the episode's robot has stop limits scale {ep.model.stop_scale}, not "
                         f"{stop_scale}")
    try:
        ep.reset(subject, seed=seed)
        ep.faults = FaultInjector.of(faults)
        world = SimWorld(ep, compiled.maker.observability, camera_hz=camera_hz)
        compiled.reset()
        def sink(record: Mapping[str, Any]) -> None:
            if record.get("event") == EventName.GUARD_FALSE:
                ep.protective_stop("guard_false")  # the tree halts its behaviour: a protective stop
            if log_sink is not None:
                log_sink(record)

        if stop_scale is not None:
            log_header = {**log_header, "stop_limits_scale": stop_scale}
        log = RunLogWriter(log_path, sink=sink, task=task, panels=ep.task.panels, subject=subject.index,
                           seed=seed, strategy=subject.strategy, tick_hz=tick_hz, **log_header)
        controller = takeover.start(ep, compiled.model) if takeover is not None else None
        hooks = [h for h in (on_tick, IdleStop(idle_stop) if idle_stop else None, controller) if h is not None]
        if log_poses:
            hooks.append(pose_logger(ep, log.write, camera_hz))

        def tick_hooks(rt: Runtime) -> None:
            for hook in hooks:
                hook(rt)

        runtime = Runtime(compiled, world, tick_hz=tick_hz, log=log, on_tick=tick_hooks if hooks else None,
                          skill_factory=_skill_factory(ep.faults, ep.model) if stop_scale is not None or any(
                              f.kind == "unreachable" for f in ep.faults.faults) else None,
                          safety=safety_layer(ep, compiled.guards), oracle=oracle)
        result = runtime.run(max_time=max_time)
        if controller is not None and takeover is not None:
            takeover.finish(controller, result, seed=seed)
        return result
    finally:
        if own:
            ep.close()


def pose_logger(ep: Episode, write: Any, camera_hz: float) -> Any:
    """The episode's scene now, then its poses every tick and the tool camera's image at ``camera_hz`` (none in a
    blackout), given to ``write`` (a run log's, a live viewer's: :mod:`sim.bodylog`)."""
    from sim.bodylog import BodyLog, PoseLogger

    bodies = BodyLog(ep.physics.client, ep.scene.entity_of, {"robot": (ep.robot.body_id, ep.model.urdf_path)},
                     {"robot": ep.perception})
    return PoseLogger(bodies, write, lambda: ep.time, camera_hz=camera_hz,
                      blind=lambda t: ep.faults.active("blackout", t))


@dataclass(frozen=True)
class TakeoverRun:
    """``wrc run --takeover``: which operator, after how long stuck, how much context, and where the correction
    recording goes (``correction`` None: nowhere)."""

    kind: str
    after: float = DEFAULT_AFTER
    context: float = DEFAULT_CONTEXT
    correction: Path | None = None
    stream: TextIO | None = None
    out: TextIO | None = None

    def start(self, episode: Episode, model: ESECModel) -> Takeover:
        return Takeover(self.kind, episode, model, after=self.after, context=self.context, stream=self.stream,
                        out=self.out)

    def finish(self, controller: Takeover, result: RunResult, **header: Any) -> None:
        """Write the correction recording (when a takeover happened) and note it in the result."""
        result.takeovers = [vars(span) for span in controller.spans]
        if self.correction is not None and controller.spans:
            with writing(self.correction, streamed=True) as path:
                controller.write_correction(path, result.outcome, **header)
            result.correction = str(self.correction)


def _skill_factory(faults: FaultInjector, robot: Any = None) -> Any:
    """Skills from the registry, those an ``unreachable`` fault names with every goal out of reach; a skill for the
    episode's robot (``robot``, a RobotModel) gets that very model (its stop limits as the episode's robot has them)."""
    from robot_models.model import load
    from skills import registry

    def make(name: str, robot_model: str) -> Any:
        model = robot if robot is not None and robot_model == robot.name else load(robot_model)
        return registry.make(name, model=out_of_reach(model) if faults.unreachable_for(name) else model)

    return make


def check_strategy(name_or_path: str | None, task: str = "panel_installation") -> str | None:
    """A ``--strategy`` value checked up front: a shipped name or a strategy YAML path (its problems are reported
    before any episode starts). Returns it unchanged."""
    if name_or_path is not None:
        load_strategy(name_or_path, places=list(load_task(task).places))
    return name_or_path


# ------------------------------------------------------------------------------------------------ CLI


def run_main(args: argparse.Namespace) -> int:
    """``wrc run`` for the panel task, reached through its plugin (``sim.panel_installation.plugin``; options:
    ``sim.commands.add_run``). Exit 0 when the task succeeded, 1 when it did not, 2 on bad
    input."""
    import py_trees

    policy = args.policy or shipped_policy()
    esec = load_policy(policy).model(args.model)
    guards = None if args.no_guards else (args.guards or policy_default(policy, esec.task, "guards.yaml"))
    if guards is None and not args.no_guards:
        raise ValueError(f"no guards: none beside the policy, none shipped for task {esec.task!r}; give --guards "
                         "FILE (or --no-guards to run without: unsafe)")
    compiled = compile_model(esec, policy, guards, args.perception,
                             max_attempts=getattr(args, "max_attempts", DEFAULT_MAX_ATTEMPTS))
    if compiled.guards is not None:
        from sim.referee import laxity

        for line in laxity(compiled.guards, load_task(args.task).referee):
            print(f"warning: {line}", file=sys.stderr)
    if guards is None:
        from executive.runtime import UNGUARDED

        print(f"warning: {UNGUARDED} (event 'unguarded' in {args.log})", file=sys.stderr)
    subject = Subject.draw(args.subject, args.seed, check_strategy(args.strategy, args.task))
    if args.plain:
        subject = subject.plain()
    panels = args.panels if args.panels is not None else load_task(args.task).panels
    last_line = [""]
    last_decision: list[Any] = [None]
    start = time.perf_counter()

    def on_tick(rt: Runtime) -> None:
        ctx = rt.compiled.context
        d = ctx.decision
        if args.tree and d is not None and (d.behaviour, ctx.active) != last_decision[0]:
            last_decision[0] = (d.behaviour, ctx.active)
            print(py_trees.display.unicode_tree(rt.root, show_status=True))
        if not args.quiet and sys.stderr.isatty() and rt.ticks % 5 == 0:  # progress: standard error
            line = (f"\rt={rt.world.time:6.1f}s  decision={d.behaviour if d else '-':<11} "
                    f"active={ctx.active or '-':<11} {rt._feedback()[:60]:<60}")
            if line != last_line[0]:
                sys.stderr.write(line)
                sys.stderr.flush()
                last_line[0] = line

    with viewing(args, name=f"wrc run: subject {args.subject}, seed {args.seed}") as viewer:
        with writing(args.log, streamed=True) as log_path:
            result = run_episode(compiled, subject=subject, seed=args.seed, panels=panels, task=args.task,
                                 tick_hz=args.tick_hz or DEFAULT_TICK_HZ, log_path=log_path, gui=args.gui,
                                 perception=args.camera, on_tick=on_tick,
                                 noise=Noise(*args.noise) if args.noise else None, idle_stop=args.idle_stop,
                                 oracle=not getattr(args, "no_oracle", False), takeover=_takeover_of(args),
                                 faults=getattr(args, "fault", None) or (), log_poses=log_poses(args),
                                 log_sink=viewer.add if viewer is not None else None,
                                 policy=str(policy), guards=str(guards) if guards else None)
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    if getattr(args, "takeover", None):
        spans = [Span(**s) for s in result.takeovers]
        print(f"takeover: {summary(spans) or 'none (the executive was never stuck)'}"
              + (f"; correction recording {result.correction}" if result.correction else ""))
    return report_run(result, f"{panels} panel(s), subject {args.subject} ({subject.strategy}), seed {args.seed}",
                      started=start, log=args.log, root=compiled.root, picture=args.picture)


def _takeover_of(args: argparse.Namespace) -> TakeoverRun | None:
    """The ``--takeover`` options of ``wrc run`` (None without ``--takeover``)."""
    kind = getattr(args, "takeover", None)
    if not kind:
        return None
    correction = Path(args.correction) if args.correction else correction_path(args.log)
    return TakeoverRun(kind, after=args.takeover_after, context=args.context, correction=correction)
