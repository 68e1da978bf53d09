"""The runtime loop: tick the compiled tree at a fixed rate, step the skills every control cycle, log each tick.

The loop knows nothing of any simulator: it drives a :class:`World` (the simulator implements it, a real robot's
driver could too) and writes a run log with :class:`RunLogWriter` (JSON Lines, ``wrc-run/1``; the format, its event
names and its reader are :mod:`executive.runlog`)::

    {"kind": "runlog", "format": "wrc-run/1", ...}                 first line: what ran
    {"kind": "tick", "t": ..., "observed": [...], "relations": [...], "static": [...], "dynamic": [...],
     "decision": ..., "note": ..., "active": ..., "guards": {...}, "statuses": {...}, "feedback": ...,
     "worker": ...}                                               one per tree tick
    {"kind": "event", "t": ..., "event": "skill_started" | ..., "behaviour": ..., "detail": ...}
    {"kind": "oracle", "t": ..., "ticks": ..., "agree": ..., ...}  with an oracle: its summary (executive.oracle)
    {"kind": "outcome", "t": ..., "success": ..., "reason": ...}   last line

With an oracle (``Runtime(..., oracle=True)``; the world then has ``truth()``) every tick record also carries
``"oracle": {"decision": ..., "dynamic": [...], "agree": ...}``: the decision on the ground truth, beside the
executive's (:mod:`executive.oracle`); nothing else in the log changes.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import IO, Any, Protocol

import py_trees
from py_trees.common import Status

from executive.catalogue import LeafSkill, SkillHandle, SkillStatus
from executive.compiler import CompiledPolicy
from executive.events import EventName
from executive.observation import Observation
from executive.oracle import Oracle
from executive.runlog import FORMAT
from executive.safety import SafetyLayer
from executive.statuses import logged_nodes, logged_statuses, node_keys

STARTS = (EventName.SKILL_STARTED, EventName.SKILL_RESUMED)
"""The events after which the world is told a behaviour started (``World.behaviour_started``)."""


class World(Protocol):
    """What the runtime needs of the robot's world."""

    @property
    def robot(self) -> Any:
        """A ``skills.interface.RobotInterface``."""

    @property
    def time(self) -> float:
        """Seconds since the episode started."""

    @property
    def control_period(self) -> float:
        """Seconds per control cycle (one skill step)."""

    @property
    def finished(self) -> bool:
        """The episode has ended (success, failure or timeout)."""

    def perceive(self) -> tuple[Observation, Mapping[str, Any]]:
        """The robot's observation and the monitored variables now."""

    def step(self) -> None:
        """Advance one control cycle."""

    def outcome(self) -> Mapping[str, Any]:
        """How the episode ended (``success``, ``reason``, details)."""

    def activity(self) -> str | None:
        """What the other agents are doing, for the log (free text), or None."""

    # Optional: ``behaviour_started(name)`` is called when a behaviour starts or resumes (the world may react).
    # Optional: ``give_up(behaviour, goal, attempts, message)`` is called when the executive gives up on a behaviour
    # at its goal after ``attempts`` failures, the last saying ``message`` (event ``gave_up``, executive.attempts):
    # the world may end the episode (a simulator ends it as a skill failure).
    # Optional: ``truth()`` -> Observation: the whole ground truth now (every entity in view, every relation, no
    # noise, no blackout), which an oracle (``Runtime(..., oracle=True)``) decides on; the robot never sees it.


class SkillDriver:
    """Steps the skill that owns the robot once per control cycle, including while it brakes after a halt; under
    a :class:`~executive.safety.SafetyLayer` when one is given."""

    def __init__(self, safety: SafetyLayer | None = None) -> None:
        self.current: SkillHandle | None = None
        self.safety = safety

    @property
    def busy(self) -> bool:
        return self.current is not None

    def run(self, skill: LeafSkill, goal: Mapping[str, Any] | None = None) -> SkillHandle:
        """Take a started ``skill`` (towards ``goal``); returns what to poll and stop: the skill, or the skill under
        the safety layer."""
        if self.current is not None:
            raise RuntimeError(f"skill {self.current.name!r} still owns the robot; cannot start {skill.name!r}")
        self.current = skill if self.safety is None else self.safety.watch(skill, goal)
        return self.current

    def step(self) -> None:
        skill = self.current
        if skill is None:
            return
        if skill.status is SkillStatus.RUNNING:
            skill.step()
        if skill.status is None or (skill.status is not SkillStatus.RUNNING and skill.at_rest):
            self.current = None


class RunLogWriter:
    """Appends run-log records, flushing each (a crash keeps everything up to it).

    Args:
        path: The file to write (None: write nothing).
        sink: Also called with every record as it is written (e.g. to summarise a run without reading it back).
        header: Fields of the first record.
    """

    def __init__(self, path: str | os.PathLike[str] | None, *, sink: Callable[[Mapping[str, Any]], None] | None = None,
                 **header: Any) -> None:
        self._file: IO[str] | None = open(path, "w", encoding="utf-8") if path is not None else None
        self._sink = sink
        self.write({"kind": "runlog", "format": FORMAT, **header})

    @property
    def active(self) -> bool:
        """Whether records go anywhere (a file or a sink); a runtime builds no tick record otherwise."""
        return self._file is not None or self._sink is not None

    def write(self, record: Mapping[str, Any]) -> None:
        if self._sink is not None:
            self._sink(record)
        if self._file is not None:
            self._file.write(json.dumps(record, separators=(",", ":"), default=str) + "\n")
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


@dataclass
class RunResult:
    success: bool
    outcome: Mapping[str, Any]
    ticks: int
    sim_time: float
    tree_status: str
    events: list[dict[str, Any]] = field(default_factory=list)
    oracle: dict[str, Any] | None = None
    """With an oracle: its summary of the episode (``executive.oracle.Oracle.summary``)."""
    takeovers: list[dict[str, Any]] = field(default_factory=list)
    """With a takeover hook (the sim's ``wrc run --takeover``): each takeover's start, reason, operator, end."""
    correction: str | None = None
    """The correction recording written after the run, if any."""


UNGUARDED = "no guards (--no-guards): every motion of this run is unguarded; the robot may move near a person"


class Runtime:
    """Runs a compiled policy in a world: tree at ``tick_hz``, skills at the world's control rate."""

    def __init__(self, compiled: CompiledPolicy, world: World, *, tick_hz: float = 30.0,
                 log: RunLogWriter | None = None, on_tick: Callable[[Runtime], None] | None = None,
                 skill_factory: Callable[[str, str], LeafSkill] | None = None, safety: SafetyLayer | None = None,
                 oracle: bool = False) -> None:
        """``safety``: the layer under every skill this runtime runs (its holds and resumes become events).
        ``oracle``: also decide on the world's ground truth every tick (``World.truth()``) and compare
        (:mod:`executive.oracle`); it only observes."""
        if tick_hz <= 0:
            raise ValueError(f"tick rate must be positive, got {tick_hz}")
        self.compiled = compiled
        self.world = world
        self.tick_hz = tick_hz
        self.steps_per_tick = max(1, int(round(1.0 / (tick_hz * world.control_period))))
        self.log = log or RunLogWriter(None)
        self.on_tick = on_tick
        if safety is not None and safety.on_event is None:
            context = compiled.context
            safety.on_event = lambda kind, skill, detail: context.event(kind, context.active or skill, detail)
        self.driver = SkillDriver(safety)
        self.ticks = 0
        self._logged_events = 0
        self.oracle: Oracle | None = None
        if oracle:
            if not callable(getattr(world, "truth", None)):
                raise ValueError(f"an oracle needs the world's ground truth, but {type(world).__name__} has no "
                                 "truth() method")
            self.oracle = Oracle.beside(compiled, self.steps_per_tick * world.control_period)
        if compiled.guards is None:
            compiled.context.event(EventName.UNGUARDED, None, UNGUARDED + (
                "; only the safety layer's motion guards hold it" if safety is not None else ""))
        self._keys = node_keys(compiled.root)
        self._nodes = logged_nodes(compiled.root, self._keys)
        """Each node's key in the tick records' ``statuses`` (:mod:`executive.statuses`)."""
        compiled.root.setup_with_descendants()
        for node in compiled.root.iterate():
            node.setup(robot=world.robot, driver=self.driver, perceive=world.perceive, skill_factory=skill_factory)

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        return self.compiled.root

    def tick(self) -> Status:
        """One tree tick, logged."""
        ctx = self.compiled.context
        last_behaviour = ctx.last_behaviour  # what the tick's decision is taken with
        self.root.tick_once()
        self.ticks += 1
        if self.oracle is not None:
            self.oracle.tick(ctx, self.world.truth(), last_behaviour)  # type: ignore[attr-defined]
        if self.log.active:
            self._log_tick(ctx)
        self._write_events(ctx)
        if self.on_tick is not None:
            self.on_tick(self)
            self._write_events(ctx)  # what the hook emitted (a takeover, a hand-back) goes out with its tick
        return self.root.status

    def _write_events(self, ctx: Any) -> None:
        """Log the context's events not yet logged; tell the world of every start."""
        notify = getattr(self.world, "behaviour_started", None)
        give_up = getattr(self.world, "give_up", None)
        for event in ctx.events[self._logged_events:]:
            self.log.write(event)
            if notify is not None and event["event"] in STARTS:
                notify(event["behaviour"])
            if give_up is not None and event["event"] == EventName.GAVE_UP:
                give_up(event["behaviour"], event["goal"], event["attempts"], event["message"])
        self._logged_events = len(ctx.events)

    def _log_tick(self, ctx: Any) -> None:
        d = ctx.decision
        obs = ctx.observation
        record: dict[str, Any] = {
            "kind": "tick",
            "t": round(self.world.time, 4),
            "observed": sorted(obs.graph.entities) if obs is not None else [],
            "relations": [list(r) for r in sorted(obs.graph.relations)] if obs is not None else [],
            "static": list(d.static) if d else [],
            "dynamic": list(d.dynamic) if d else [],
            "decision": d.behaviour if d else None,
            "note": d.note if d else "",
            "active": ctx.active,
            "guards": dict(ctx.guard_values),
            "variables": {k: v for k, v in ctx.variables.items() if isinstance(v, (int, float))},
            "statuses": logged_statuses(self.root, self._keys, self._nodes),
            "feedback": self._feedback(),
            "worker": self.world.activity(),
        }
        if ctx.operator is not None:
            record["operator"] = ctx.operator  # a takeover: who drives the robot (absent while the executive does)
        if self.oracle is not None:
            record["oracle"] = self.oracle.record
        self.log.write(record)

    def _feedback(self) -> str:
        tip = self.root.tip()
        return f"{tip.name}: {tip.feedback_message}" if tip is not None else ""

    def run(self, max_time: float | None = None) -> RunResult:
        """Tick until the world's episode ends (or ``max_time`` simulated seconds): :func:`run_lockstep` of this
        runtime alone."""
        world = self.world
        try:
            run_lockstep([self], step=world.step, finished=lambda: world.finished, clock=lambda: world.time,
                         max_time=max_time)
            return self.finish()
        finally:
            self.log.close()

    def finish(self, *, log_outcome: bool = True) -> RunResult:
        """The run's result now (the world's outcome), written to the run log as its ``outcome`` record unless
        ``log_outcome`` is False (several robots' runtimes sharing one log write one outcome:
        :class:`executive.team.Team`)."""
        outcome = dict(self.world.outcome())
        oracle = self.oracle.summary() if self.oracle is not None else None
        if oracle is not None:
            self.log.write({"kind": "oracle", "t": round(self.world.time, 4), **oracle})
        if log_outcome:
            self.log.write({"kind": "outcome", "t": round(self.world.time, 4), **outcome})
        return RunResult(bool(outcome.get("success")), outcome, self.ticks, self.world.time, self.root.status.value,
                         list(self.compiled.context.events), oracle)


def run_lockstep(runtimes: Sequence[Runtime], *, step: Callable[[], None], finished: Callable[[], bool],
                 clock: Callable[[], float], max_time: float | None = None) -> None:
    """The run loop, for one robot's runtime or several in one world (:class:`executive.team.Team`): tick every
    runtime's tree, then for each control cycle of a tick step every runtime's skill and the world once, until the
    world's episode ends (``finished``) or its ``clock`` reaches ``max_time`` simulated seconds. The runtimes tick
    at one rate (the first one's control cycles per tick)."""
    steps_per_tick = runtimes[0].steps_per_tick
    while not finished() and (max_time is None or clock() < max_time):
        for rt in runtimes:
            rt.tick()
        for _ in range(steps_per_tick):
            for rt in runtimes:
                rt.driver.step()
            step()
            if finished():
                break
