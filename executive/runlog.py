"""The run log format ``wrc-run/1``: what the executive saw, decided and did at every tick (JSON Lines).

The runtime writes it; :func:`read_runlog` reads it back for pictures (``wrc viz run``, ``wrc viz tree --runlog``)
and checks the whole file first, reporting every problem as ``FILE:LINE: field: expected ..., found ...`` like the
recording reader. A truncated last line (the run was interrupted) is a warning and the rest of the file is used.

::

    {"kind": "runlog", "format": "wrc-run/1", "policy": PATH, "guards": PATH, "task": ..., "subject": N, "seed": S,
     "tick_hz": 30}
    {"kind": "tick", "t": 1.23, "observed": [ids], "relations": [[type, a, b], ...], "static": [state ids],
     "dynamic": [state ids], "decision": "grasp" | "wait", "note": "...", "active": "grasp" | null,
     "guards": {"separation": true, ...}, "statuses": {"<node key>": "RUNNING" | "SUCCESS" | "FAILURE" | "INVALID"},
     "feedback": "...", "worker": "<what the worker is doing>" | null}
    {"kind": "event", "t": ..., "event": "skill_started" | "skill_succeeded" | "skill_failed" | "skill_halted"
     | "guard_false" | ..., "behaviour": ..., "detail": ...}
    {"kind": "oracle", "t": ..., "ticks": ..., "agree": ..., ...}   with an oracle (executive.oracle): its summary
    {"kind": "outcome", "t": ..., "success": true | false, "reason": ..., ...}

A node's key is its name, or its path from the root where another node has the same name (:mod:`executive.statuses`).
With an oracle, tick records also carry ``"oracle": {"decision": ..., "dynamic": [...], "agree": ...}``; the reader
keeps the summary record among ``others``.

Several robots in one episode (``executive.team``) write one log: the header lists them (``"agents": [...]``) and
every tick and event record carries its robot's ``"agent"``; :meth:`RunLog.agents` names them and
:meth:`RunLog.of` is one robot's part. A record without ``agent`` is the one robot's of a single-robot log.

With ``wrc run --log-poses`` the log also holds a ``scene`` record, ``poses`` records and ``image`` records (their
fields: docs/visualisation.md, "The run log"; written by ``sim.bodylog``), kept among ``others`` and read by
:attr:`RunLog.scene`, :attr:`RunLog.poses` and :attr:`RunLog.images`.
"""

from __future__ import annotations

import bisect
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from executive.events import EventName
from executive.problems import FileProblems, Problems
from executive.recording import TimedRecords, _is_number

FORMAT = "wrc-run/1"
"""The ``format`` of a run log's header (the runtime writes it, :func:`read_runlog` checks it)."""
STATUSES = ("RUNNING", "SUCCESS", "FAILURE", "INVALID")
"""The py_trees statuses a tick record may give a node."""


EVENTS = tuple(event.value for event in EventName)
"""The events the pictures know; other event names are read and kept, and drawn as plain marks."""


class RunLogError(FileProblems):
    """A run log that cannot be used; ``problems`` holds one ``FILE:LINE: field: ...`` line per problem."""

    what = "run log"


@dataclass(frozen=True)
class RunHeader:
    policy: str | None
    guards: str | None
    task: str | None
    tick_hz: float | None
    extra: Mapping[str, Any] = field(default_factory=dict)
    """Everything else in the header (subject, seed, ...), as read."""


@dataclass(frozen=True)
class Tick:
    t: float
    decision: str
    line: int
    note: str | None = None
    active: str | None = None
    guards: Mapping[str, bool] = field(default_factory=dict)
    statuses: Mapping[str, str] = field(default_factory=dict)
    feedback: str | None = None
    worker: str | None = None
    observed: tuple[str, ...] = ()
    relations: tuple[tuple[str, str, str], ...] = ()
    static: tuple[str, ...] = ()
    dynamic: tuple[str, ...] = ()
    agent: str | None = None
    """The robot whose executive ticked (several robots in one log); None in a single-robot log."""


@dataclass(frozen=True)
class Event:
    t: float
    event: str
    behaviour: str | None
    detail: str
    line: int
    agent: str | None = None
    """The robot it happened to (several robots in one log); None in a single-robot log."""


@dataclass(frozen=True)
class RunOutcome:
    """The run log's ``outcome`` record: how the run ended (``sim.outcome.Outcome`` is what an episode returns)."""

    t: float
    success: bool
    reason: str
    line: int
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunLog:
    """A run log as read by :func:`read_runlog` (the runtime writes one with ``executive.runtime.RunLogWriter``)."""

    path: str
    header: RunHeader
    ticks: list[Tick]
    events: list[Event]
    outcome: RunOutcome | None
    others: list[dict[str, Any]]
    """Records of other kinds, kept as read."""
    warnings: list[str]

    @property
    def start(self) -> float:
        times = [x.t for x in self.ticks] + [e.t for e in self.events]
        return min(times) if times else 0.0

    @property
    def end(self) -> float:
        times = [x.t for x in self.ticks] + [e.t for e in self.events]
        if self.outcome is not None:
            times.append(self.outcome.t)
        return max(times) if times else 0.0

    def tick_at(self, t: float) -> Tick:
        """The last tick at or before ``t`` (the first tick when ``t`` is earlier); raises ``ValueError`` for a run
        log without ticks."""
        if not self.ticks:
            raise ValueError(f"{self.path}: the run log has no tick records")
        times = [x.t for x in self.ticks]
        index = bisect.bisect_right(times, t) - 1
        return self.ticks[max(index, 0)]

    def agents(self) -> list[str]:
        """The robots whose records the log holds, in order of first appearance (the header's ``agents`` first);
        empty for a single-robot log (no record names its agent)."""
        seen: dict[str, None] = {}
        named = [x.agent for x in self.ticks] + [e.agent for e in self.events]
        if any(a is not None for a in named):
            listed = self.header.extra.get("agents")
            for name in listed if isinstance(listed, list) else []:
                if isinstance(name, str):
                    seen.setdefault(name, None)
            for name in named:
                if name is not None:
                    seen.setdefault(name, None)
        return list(seen)

    def of(self, agent: str) -> RunLog:
        """One robot's part of the log: its ticks and events (the header, outcome and other records are shared)."""
        return replace(self, ticks=[x for x in self.ticks if x.agent == agent],
                       events=[e for e in self.events if e.agent == agent])

    @property
    def scene(self) -> dict[str, Any] | None:
        """The ``scene`` record (``wrc run --log-poses``: every body's shape, every camera's model), or None."""
        return next((r for r in self.others if r.get("kind") == "scene"), None)

    @property
    def poses(self) -> list[dict[str, Any]]:
        """The ``poses`` records (``wrc run --log-poses``: the poses that changed, after every tick), in order."""
        return [r for r in self.others if r.get("kind") == "poses"]

    @property
    def images(self) -> list[dict[str, Any]]:
        """The ``image`` records (``wrc run --log-poses``: the camera's segmentation image at its rate), in order."""
        return [r for r in self.others if r.get("kind") == "image"]

    def guard_names(self) -> list[str]:
        """Every guard named in any tick, in order of first appearance."""
        seen: dict[str, None] = {}
        for tick in self.ticks:
            for name in tick.guards:
                seen.setdefault(name, None)
        return list(seen)


# --------------------------------------------------------------------------------------------------- reading


def _optional_str(rec: Mapping[str, Any], key: str, line: int, problems: Problems) -> str | None:
    value = rec.get(key)
    if value is not None and not isinstance(value, str):
        problems.add(line, key, "a string or null", value)
        return None
    return value


def _str_list(rec: Mapping[str, Any], key: str, line: int, problems: Problems) -> tuple[str, ...]:
    value = rec.get(key, [])
    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        problems.add(line, key, "a list of strings", value)
        return ()
    return tuple(value)


def _parse_header(rec: Mapping[str, Any], line: int, problems: Problems) -> RunHeader | None:
    n = len(problems.items)
    if rec.get("format") != FORMAT:
        problems.add(line, "format", f'"{FORMAT}"', rec.get("format"))
    policy = _optional_str(rec, "policy", line, problems)
    guards = _optional_str(rec, "guards", line, problems)
    task = _optional_str(rec, "task", line, problems)
    tick_hz = rec.get("tick_hz")
    if tick_hz is not None and not (_is_number(tick_hz) and tick_hz > 0):
        problems.add(line, "tick_hz", "a positive number of ticks per second", tick_hz)
    if len(problems.items) > n:
        return None
    extra = {k: v for k, v in rec.items() if k not in ("kind", "format", "policy", "guards", "task", "tick_hz")}
    return RunHeader(policy, guards, task, float(tick_hz) if tick_hz is not None else None, extra)


def _parse_tick(rec: Mapping[str, Any], t: float, line: int, problems: Problems) -> Tick | None:
    n = len(problems.items)
    decision = rec.get("decision")
    if not isinstance(decision, str) or not decision:
        problems.add(line, "decision", 'a behaviour name or "wait"', decision)
    note = _optional_str(rec, "note", line, problems)
    active = _optional_str(rec, "active", line, problems)
    feedback = _optional_str(rec, "feedback", line, problems)
    worker = _optional_str(rec, "worker", line, problems)
    agent = _optional_str(rec, "agent", line, problems)
    guards = rec.get("guards", {})
    if not isinstance(guards, dict) or not all(isinstance(v, bool) for v in guards.values()):
        problems.add(line, "guards", "an object {guard name: true | false}", guards)
        guards = {}
    statuses = rec.get("statuses", {})
    if not isinstance(statuses, dict):
        problems.add(line, "statuses", f"an object {{node name: {' | '.join(STATUSES)}}}", statuses)
        statuses = {}
    for name, status in statuses.items():
        if status not in STATUSES:
            problems.add(line, f"statuses.{name}", f"one of {', '.join(STATUSES)}", status)
    relations: list[tuple[str, str, str]] = []
    raw_relations = rec.get("relations", [])
    if not isinstance(raw_relations, list):
        problems.add(line, "relations", "a list of [type, entity a, entity b]", raw_relations)
        raw_relations = []
    for i, item in enumerate(raw_relations):
        if not (isinstance(item, list) and len(item) == 3 and all(isinstance(x, str) for x in item)):
            problems.add(line, f"relations[{i}]", "[type, entity a, entity b] as three strings", item)
            continue
        relations.append((item[0], item[1], item[2]))
    observed = _str_list(rec, "observed", line, problems)
    static = _str_list(rec, "static", line, problems)
    dynamic = _str_list(rec, "dynamic", line, problems)
    if len(problems.items) > n:
        return None
    return Tick(t, decision, line, note, active, dict(guards), dict(statuses), feedback, worker, observed,
                tuple(relations), static, dynamic, agent)


def _parse_event(rec: Mapping[str, Any], t: float, line: int, problems: Problems) -> Event | None:
    n = len(problems.items)
    name = rec.get("event")
    if not isinstance(name, str) or not name:
        problems.add(line, "event", f"an event name ({', '.join(EVENTS)})", name)
    behaviour = _optional_str(rec, "behaviour", line, problems)
    agent = _optional_str(rec, "agent", line, problems)
    detail = rec.get("detail")
    if detail is not None and not isinstance(detail, str):
        detail = json.dumps(detail)
    if len(problems.items) > n:
        return None
    return Event(t, name, behaviour, detail or "", line, agent)


def _parse_outcome(rec: Mapping[str, Any], t: float, line: int, problems: Problems) -> RunOutcome | None:
    n = len(problems.items)
    success = rec.get("success")
    if not isinstance(success, bool):
        problems.add(line, "success", "true or false", success)
    reason = rec.get("reason")
    if reason is not None and not isinstance(reason, str):
        problems.add(line, "reason", "a string", reason)
    if len(problems.items) > n:
        return None
    extra = {k: v for k, v in rec.items() if k not in ("kind", "t", "success", "reason")}
    return RunOutcome(t, bool(success), reason or "", line, extra)


def read_runlog(path: str | os.PathLike[str]) -> RunLog:
    """Read and check a whole run log; raises :class:`RunLogError` listing every problem, ``FileNotFoundError``
    when there is no such file."""
    path_str = str(path)
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path_str}: no such run log")
    reader = TimedRecords(path, RunLogError, header_kind="runlog", header_name="runlog header",
                          parse_header=_parse_header, interrupted="the run was interrupted")
    problems = reader.problems
    ticks: list[Tick] = []
    events: list[Event] = []
    outcome: RunOutcome | None = None
    others: list[dict[str, Any]] = []
    for number, rec, kind, t in reader:
        if kind == "tick":
            tick = _parse_tick(rec, t, number, problems)
            if tick is not None:
                ticks.append(tick)
        elif kind == "event":
            event = _parse_event(rec, t, number, problems)
            if event is not None:
                events.append(event)
        elif kind == "outcome":
            if outcome is not None:
                problems.add(number, "kind", f"a single outcome (the first is on line {outcome.line})", kind)
                continue
            outcome = _parse_outcome(rec, t, number, problems)
        else:
            others.append(rec)
    reader.finish()
    return RunLog(path_str, reader.header, ticks, events, outcome, others, reader.warnings)
