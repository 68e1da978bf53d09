"""Correction at run time: when the executive is stuck an operator takes the robot, drives it until the executive's
observation matches a learned state again, and hands it back; the episode around it is saved as a correction
recording that ``wrc learn`` merges with demonstrations (``wrc run --takeover scripted|interactive``).

The executive is **stuck** (:func:`stuck_reason`) when it owns no behaviour and its decision is a wait that no guard
explains — no learned state matches, dynamic matching filtered out every candidate, every candidate is stale, or a
fault (a lost grip) was seen and the decision since is a wait, or every candidate is a dead end (a state no
learned transition leaves that is not final) — for ``after`` seconds of simulated time without a
break (:class:`StuckDetector`). The categories are those of the experiment results' "Where the robot waited"
(:func:`sim.experiment.classify.wait_reason`) plus the stale and fault cases. A guard wait is never stuck: the
decision is then a behaviour, held on purpose.

A **takeover** (:class:`Takeover`, a runtime ``on_tick`` hook) sets the context's ``operator``: the tree still
perceives and decides every tick, but no behaviour starts (``executive.leaves.Decided``). The operator's calls go
through a :class:`~sim.panel_installation.operator.SkillRunner` under the episode's safety layer, as in recordings.
``scripted`` is :class:`TakeoverScriptedOperator` (a ``ScriptedOperator`` whose phase is inferred from the world at
each takeover: :func:`infer_phase`), ``interactive`` is :class:`TakeoverInteractiveOperator` (stdin keys). The
operator **hands back** once it is idle (no skill running or queued) and the executive's decision is a behaviour or
has a candidate with a learned robot behaviour (:func:`handback_state`). Both are run-log events (``takeover``,
``handback``); several takeovers per episode are allowed.

The **correction recording** (:class:`CorrectionRecorder`) is a ``wrc-demo/1`` recording whose header says
``"purpose": "correction"``: the frames (ground truth and monitored variables, at the task's record rate) from
``context`` seconds before the first takeover to the last hand-back (or the episode's end, then with its outcome),
and the skill calls in that window — the executive's own starts and the operator's — as behaviour records. Before
the first takeover only a ring buffer of the last ``context`` seconds of frames is kept.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from executive.context import ExecutiveContext
from executive.debounce import Debounce
from executive.decision import WAIT, Decision
from executive.esec import ESECModel
from executive.events import EventName
from executive.learning import CORRECTION
from executive.leaves import SkillLeaf
from executive.runtime import Runtime
from executive.world import Relation
from sim.experiment.classify import wait_reason
from sim.outcome import Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import InteractiveOperator, OnCall, ScriptedOperator
from sim.panel_installation.recorder import open_writer

OPERATORS = ("scripted", "interactive")
"""The operators ``--takeover`` names."""

DEFAULT_AFTER = 10.0
"""Seconds of simulated time the executive must be stuck before the operator takes over."""

DEFAULT_CONTEXT = 5.0
"""Seconds of frames before the first takeover the correction recording starts with."""


STUCK_WAITS = ("no match", "dynamic filter")
"""The wait categories of :func:`sim.experiment.classify.wait_reason` that are stuck by themselves."""


def stale(decision: Decision) -> bool:
    """Whether the decision has candidates and every one was set aside as stale (``executive.decision``)."""
    return bool(decision.dynamic) and all(
        str(decision.reasons.get(sid, "")).startswith("stale:") for sid in decision.dynamic)


def dead_ends(model: ESECModel) -> frozenset[str]:
    """The states no learned transition leaves that are not final: nothing the demonstrations did goes on from
    there."""
    left = {t.source for t in model.transitions}
    return frozenset(sid for sid in model.states if sid not in left and sid not in model.final_states)


def stuck_reason(decision: Decision | None, *, active: str | None, fault: bool = False,
                 ends: frozenset[str] = frozenset()) -> str | None:
    """Why the executive is stuck on this decision ("no match", "dynamic filter", "stale", "dead end", "fault"), or
    None when it is not: it owns a behaviour, the decision is a behaviour (a guard may hold it: on purpose), or the
    wait has a learned reason (the worker acts next, the candidates disagree). ``fault``: a fault was seen since the
    executive's last start. ``ends``: the model's :func:`dead_ends` (every candidate one of them: no learned way
    on)."""
    if decision is None or active is not None or decision.behaviour != WAIT:
        return None
    category = wait_reason(decision.note)
    if category in STUCK_WAITS:
        return category
    if stale(decision):
        return "stale"
    if decision.dynamic and ends.issuperset(decision.dynamic):
        return "dead end"
    if fault:
        return "fault"
    return None


class StuckDetector:
    """Whether the executive has been stuck (:func:`stuck_reason`) for ``seconds`` without a break (the reason may
    change among the stuck ones); it remembers a fault event until the executive starts a behaviour again."""

    def __init__(self, seconds: float = DEFAULT_AFTER, ends: frozenset[str] = frozenset()) -> None:
        if not seconds > 0:
            raise ValueError(f"--takeover-after: expected a positive number of seconds, found {seconds}")
        self.seconds = seconds
        self.ends = ends
        self._held = Debounce(seconds, at_once=False)
        self.fault = False
        self.reason: str | None = None
        """The reason of the last update (None: not stuck)."""

    def event(self, name: str) -> None:
        """Take one run-log event name: a fault is remembered, a start forgets it."""
        if name == EventName.FAULT:
            self.fault = True
        elif name in (EventName.SKILL_STARTED, EventName.SKILL_RESUMED):
            self.fault = False

    def update(self, decision: Decision | None, active: str | None, now: float) -> bool:
        """Whether the executive, deciding ``decision`` with ``active`` owning the robot at ``now``, has been stuck
        for ``seconds``."""
        self.reason = stuck_reason(decision, active=active, fault=self.fault, ends=self.ends)
        return self._held.update(self.reason is not None, now)

    def held_for(self, now: float) -> float:
        return self._held.held_for(now)

    def reset(self) -> None:
        self._held.reset()
        self.reason = None


def robot_sources(model: ESECModel) -> frozenset[str]:
    """The states a learned robot behaviour starts from."""
    return frozenset(t.source for t in model.robot_transitions)


def handback_state(decision: Decision | None, sources: frozenset[str],
                   ends: frozenset[str] = frozenset()) -> str | None:
    """What the executive recognises, when it may take the robot back ("decision B on [s..]" or "candidates [s..]
    with a robot behaviour"), else None: the decision must be a behaviour, or a wait with a candidate some learned
    robot behaviour starts from, and the executive must not be stuck on it."""
    if decision is None or not decision.dynamic or stuck_reason(decision, active=None, ends=ends) is not None:
        return None
    if decision.behaviour != WAIT:
        return f"decision {decision.behaviour} on [{', '.join(decision.dynamic)}]"
    if sources.intersection(decision.dynamic):
        return f"candidates [{', '.join(decision.dynamic)}] with a learned robot behaviour"
    return None


# ------------------------------------------------------------------------------------------------ operators


def infer_phase(episode: Episode) -> tuple[str, int, bool]:
    """The scripted operator's phase and panel from the world, and whether it is recovering: the robot holds panel
    k → ``release`` when k has nails (it is at its slot), else ``position``; empty at receiving → ``grasp`` of the
    next panel; empty and away from receiving → ``reposition``: after the last panel that holds nails, or, when the
    next panel was dropped (``Episode.drops``), to receive that panel again (recovering)."""
    scene, robot = episode.scene, episode.robot
    held = robot.held_body
    if held in scene.panel_ids:
        k = scene.panel_ids.index(held)
        return ("release" if scene.nails_in(k) > 0 else "position"), k, False
    nxt = episode.next_slot()
    if episode.robot_at_receiving():
        return "grasp", nxt, False
    if any(d["panel"] == f"panel_{nxt}" for d in episode.drops):
        return "reposition", nxt, True
    return "reposition", nxt - 1, False  # the operator counts the panel on once it has repositioned


class TakeoverScriptedOperator(ScriptedOperator):
    """A :class:`ScriptedOperator` that joins mid-episode: at every takeover its phase and panel are inferred from the
    world (:func:`infer_phase`)."""

    name = "scripted"

    def take_over(self) -> None:
        self.phase, self.panel, self._recovering = infer_phase(self.episode)
        self._wanted.reset()

    def describe(self) -> str:
        return f"scripted operator, {self.phase} (panel {self.panel})"


class TakeoverInteractiveOperator(InteractiveOperator):
    """An :class:`InteractiveOperator` (stdin keys) that only has the robot during takeovers: keys typed while the
    executive has it are dropped."""

    name = "interactive"

    def take_over(self) -> None:
        while not self._lines.empty():
            self._lines.get_nowait()
        print(f"[{self.episode.time:7.2f}] takeover: you have the robot (g grasp, p position, r release, "
              "b reposition, q quit)", file=self.out, flush=True)

    def describe(self) -> str:
        return "interactive operator (stdin)"


def make_operator(kind: str, episode: Episode, on_call: OnCall, stream: TextIO | None = None,
                  out: TextIO | None = None) -> TakeoverScriptedOperator | TakeoverInteractiveOperator:
    """The ``--takeover`` operator ``kind`` for this (reset) episode."""
    if kind == "scripted":
        return TakeoverScriptedOperator(episode, on_call)
    if kind == "interactive":
        return TakeoverInteractiveOperator(episode, on_call, stream=stream, out=out)
    raise ValueError(f"--takeover: expected one of {', '.join(OPERATORS)}, found {kind!r}")


# ------------------------------------------------------------------------------------------------ recording


@dataclass(frozen=True)
class _Frame:
    t: float
    relations: frozenset[Relation]
    variables: Mapping[str, Any]


@dataclass
class CorrectionRecorder:
    """Frames at ``record_hz`` and the skill calls of an episode, kept for a correction recording: a ring buffer of
    the last ``context`` seconds until the first takeover, then everything from there."""

    context: float
    record_hz: float
    frames: deque[_Frame] = field(init=False)
    """Frames at least one record period apart (as near the record rate as the tree's ticks allow)."""
    calls: list[tuple[float, str, dict[str, Any]]] = field(default_factory=list)
    safety: list[tuple[float, str, str, str]] = field(default_factory=list)
    """(t, event, skill, detail) of the safety layer's holds and resumes."""
    recording: bool = False
    """True from the first takeover on: the ring no longer drops old frames."""
    _next: float = field(default=-math.inf, init=False)

    def __post_init__(self) -> None:
        if self.context < 0:
            raise ValueError(f"--context: expected a number of seconds >= 0, found {self.context}")
        self.frames = deque()

    def frame(self, t: float, relations: frozenset[Relation], variables: Mapping[str, Any]) -> None:
        """Keep a frame if one is due at the record rate."""
        if t + 1e-9 < self._next:
            return
        self._next = t + 1.0 / self.record_hz
        self.frames.append(_Frame(t, relations, variables))
        if not self.recording:
            while self.frames[0].t < t - self.context - 1e-9:  # the ring: the last ``context`` seconds only
                self.frames.popleft()
            first = self.frames[0].t
            self.calls = [c for c in self.calls if c[0] >= first]
            self.safety = [s for s in self.safety if s[0] >= first]

    def start_recording(self) -> None:
        self.recording = True

    def write(self, path: str | Path, episode: Episode, *, end: float | None, outcome: Mapping[str, Any] | None,
              **header: Any) -> int:
        """Write the recording of the window (up to ``end``; None: everything kept) to ``path``; with ``outcome``
        (the window reaches the episode's end) its outcome record too. Returns the number of frames written."""
        frames = [f for f in self.frames if end is None or f.t <= end + 1e-9]
        if not frames:
            raise ValueError(f"{path}: no frame to write in the correction recording")
        start, stop = frames[0].t, frames[-1].t
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        writer = open_writer(path, episode, purpose=CORRECTION, **header)
        try:
            records: list[tuple[float, int, Any]] = [(f.t, 0, f) for f in frames]
            records += [(c[0], 1, c) for c in self.calls if start <= c[0] <= stop]
            records += [(s[0], 2, s) for s in self.safety if start <= s[0] <= stop]
            for t, kind, item in sorted(records, key=lambda r: (r[0], r[1])):
                if kind == 0:
                    writer.frame(t, item.relations, item.variables)
                elif kind == 1:
                    writer.behaviour(t, item[1], item[2])
                else:
                    writer.record("safety", t, event=item[1], skill=item[2], detail=item[3])
            if outcome is not None:
                writer.record("outcome", stop, **outcome)
        finally:
            writer.close()
        return len(frames)

    @property
    def ring_frames(self) -> int:
        """How many frames the ring holds at most before the first takeover (they are at least one record period
        apart)."""
        return int(math.floor(self.context * self.record_hz + 1e-9)) + 1


# ------------------------------------------------------------------------------------------------ the hook


@dataclass
class Span:
    """One takeover: when, why, by whom, and how it ended."""

    start: float
    why: str
    operator: str
    end: float | None = None
    matched: str = ""


class Takeover:
    """The takeover of one episode (a runtime ``on_tick`` hook): detects that the executive is stuck, hands the robot
    to the operator, hands it back, and keeps what the correction recording needs (:meth:`write_correction`)."""

    def __init__(self, kind: str, episode: Episode, model: ESECModel, *, after: float = DEFAULT_AFTER,
                 context: float = DEFAULT_CONTEXT, stream: TextIO | None = None, out: TextIO | None = None) -> None:
        if kind not in OPERATORS:
            raise ValueError(f"--takeover: expected one of {', '.join(OPERATORS)}, found {kind!r}")
        self.kind = kind
        self.episode = episode
        self.detector = StuckDetector(after, dead_ends(model))
        self.sources = robot_sources(model)
        self.recorder = CorrectionRecorder(context, episode.task.record_hz)
        self.spans: list[Span] = []
        self._stream, self._out = stream, out
        self._operator: TakeoverScriptedOperator | TakeoverInteractiveOperator | None = None
        self._seen_events = 0

    @property
    def operator(self) -> TakeoverScriptedOperator | TakeoverInteractiveOperator | None:
        """The operator (made at the first takeover)."""
        return self._operator

    @property
    def active(self) -> bool:
        """An operator has the robot now."""
        return bool(self.spans) and self.spans[-1].end is None

    def _on_call(self, t: float, name: str, params: dict[str, Any]) -> None:
        self.recorder.calls.append((t, name, dict(params)))

    def _on_safety(self, kind: Any, skill: str, detail: str) -> None:
        name = getattr(kind, "value", str(kind))
        self.recorder.safety.append((self.episode.time, name, skill, detail))

    def __call__(self, rt: Runtime) -> None:
        ctx = rt.compiled.context
        ep = self.episode
        t = ep.time
        self.recorder.frame(t, ep.ground_truth().relations, ep.variables())
        self._take_events(ctx, rt)
        if ep.finished:
            return
        if self.active:
            operator = self._operator
            assert operator is not None
            operator.tick(ep.ground_truth())
            if getattr(operator, "quit", False):
                ep.fail(Reason.INTERRUPTED, by="operator")
                return
            matched = handback_state(ctx.decision, self.sources, self.detector.ends)
            if matched is not None and not operator.runner.busy:
                self._hand_back(ctx, t, matched)
            return
        stuck = self.detector.update(ctx.decision, ctx.active, t)
        if stuck and not rt.driver.busy:
            self._take_over(ctx, t)

    def _take_events(self, ctx: ExecutiveContext, rt: Runtime) -> None:
        """The executive's own starts become calls of the recording; faults and starts reach the detector."""
        for event in ctx.events[self._seen_events:]:
            name = event["event"]
            self.detector.event(name)
            if name == EventName.SKILL_STARTED:
                for skill, params in _leaf_calls(rt, event["behaviour"], ctx.variables):
                    self.recorder.calls.append((float(event["t"]), skill, params))
            elif name in (EventName.SAFETY_HOLD, EventName.SAFETY_RESUME) and ctx.operator is None:
                self.recorder.safety.append((float(event["t"]), name, str(event["behaviour"]), event["detail"]))
        self._seen_events = len(ctx.events)

    def _take_over(self, ctx: ExecutiveContext, t: float) -> None:
        why = self.detector.reason or "stuck"
        note = ctx.decision.note if ctx.decision is not None else ""
        held = self.detector.held_for(t)
        if self._operator is None:
            self._operator = make_operator(self.kind, self.episode, self._on_call, self._stream, self._out)
            safety = self._operator.runner.safety
            if safety is not None:
                safety.on_event = self._on_safety
        self._operator.take_over()
        self.recorder.start_recording()
        ctx.operator = f"{self.kind} operator"
        span = Span(t, f"{why} for {held:.1f} s ({note})", self._operator.describe())
        self.spans.append(span)
        ctx.event(EventName.TAKEOVER, None, f"stuck: {span.why}; {span.operator} takes over")
        self.detector.reset()

    def _hand_back(self, ctx: ExecutiveContext, t: float, matched: str) -> None:
        span = self.spans[-1]
        span.end, span.matched = t, matched
        ctx.operator = None
        ctx.event(EventName.HANDBACK, None, f"{self.kind} operator hands back: {matched}")
        self.detector.reset()

    def write_correction(self, path: str | Path, outcome: Mapping[str, Any], **header: Any) -> int | None:
        """Write the correction recording (None when no takeover happened: nothing is written). The window ends at
        the last hand-back, or at the episode's end (with its outcome) when the operator still had the robot."""
        if not self.spans:
            return None
        last = self.spans[-1]
        takeovers = [{"t": round(s.start, 4), "why": s.why, "operator": s.operator,
                      "handback": round(s.end, 4) if s.end is not None else None, "matched": s.matched}
                     for s in self.spans]
        return self.recorder.write(path, self.episode, end=last.end, outcome=None if last.end is not None else outcome,
                                   takeovers=takeovers, **header)


def _leaf_calls(rt: Runtime, behaviour: str, variables: Mapping[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """The skill calls behaviour's leaf makes, with parameters named like a monitored variable filled in (as the leaf
    does when it starts them; a place ``name_{variable}`` stays a template, which learning keeps as it is)."""
    for node in rt.root.iterate():
        if isinstance(node, SkillLeaf) and node.behaviour == behaviour:
            return [(c.name, {k: variables.get(k, v) if k in variables else v for k, v in c.params.items()})
                    for c in node.calls]
    return []


def correction_path(log: str | Path) -> Path:
    """The default correction recording beside a run log: ``<log stem>.correction.jsonl``."""
    log = Path(log)
    return log.with_name(f"{log.stem}.correction.jsonl")


def summary(spans: Sequence[Span]) -> str:
    """One line per takeover, for ``wrc run``'s report."""
    return "; ".join(f"takeover at t={s.start:.1f} s ({s.why}) by the {s.operator}, "
                     + (f"hand-back at t={s.end:.1f} s ({s.matched})" if s.end is not None else "until the end")
                     for s in spans)


__all__ = ["CORRECTION", "DEFAULT_AFTER", "DEFAULT_CONTEXT", "OPERATORS", "CorrectionRecorder", "Span",
           "StuckDetector", "Takeover", "TakeoverInteractiveOperator", "TakeoverScriptedOperator", "correction_path",
           "handback_state", "infer_phase", "make_operator", "robot_sources", "stale", "stuck_reason", "summary"]
