"""Why an episode failed: a failure class and a one-line reason, from its run log and outcome.

:class:`RunSummary` reads run-log records (``wrc-run/1``) one at a time — as the runtime writes them (a
``RunLogWriter`` sink) or from a file (:func:`summarise_runlog`) — and keeps what the classes need: how long the robot
waited and why, how long it acted, lost grips, and the state it was last stuck in. :meth:`RunSummary.classify`
turns that and the outcome into a class (``docs/experiments.md`` lists them):

``success``, ``collision``, ``safety_violation``, ``skill_failure``, ``lost_grip``, ``panel_dropped``,
``nailed_off_slot`` (the worker nailed a panel before it reached its slot), ``deadlock`` (both agents waiting), ``guard_blocked`` (a behaviour was decided but its guard held it for good),
``timeout_acting`` (the robot was still acting when time ran out), ``timeout`` (anything else that ran out of
time), a task's own failure reason as its own class (``box_dropped``), and, set by the experiment engine, ``policy_error``, ``error``, ``crashed`` and ``hung``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.debounce import Debounce
from executive.events import EventName

FAILURE_CLASSES = ("collision", "safety_violation", "skill_failure", "lost_grip", "panel_dropped",
                   "nailed_off_slot", "deadlock", "guard_blocked", "timeout_acting", "timeout", "policy_error", "error", "crashed", "hung")
"""Every failure class, most specific first."""

RAN_OUT = ("timeout", "deadlock", "incomplete", "interrupted", "?")
"""Outcome reasons of an episode that ran out (of time, of change, of the user's patience) rather than failed in a
way of its own; any other failure reason a task's world gives is a class of its own."""

WAIT_REASONS = ("ambiguous", "no robot behaviour", "no match", "dynamic filter", "guard", "other")
"""Why the robot waited, as the results count it (seconds of waiting per reason)."""

OTHER_WAITS = (("another agent's state, none acting", "every candidate is a state where another agent acts"),
               ("candidates set aside as stale", "set aside as stale"),
               ("gave up on a behaviour", "gave up on"),
               ("a behaviour just ended", "just ended; waiting for the observation to change"))
"""The waits counted as ``other``, told apart: (label, the text of the decision note it is named by)."""

_RELEASING = ("release", "detach")


def wait_reason(note: str) -> str:
    """The wait category of a decision note (see ``executive.decision``)."""
    if "different behaviours" in note:
        return "ambiguous"
    if "no robot behaviour" in note:
        return "no robot behaviour"
    if "no learned state" in note:
        return "no match"
    if "dynamic matching" in note:
        return "dynamic filter"
    return "other"


def other_wait(note: str) -> str:
    """What an ``other`` wait was (:data:`OTHER_WAITS`): its label, ``no note`` for an empty note, else the note as
    written, cut to 60 characters."""
    for label, text in OTHER_WAITS:
        if text in note:
            return label
    if not note.strip():
        return "no note"
    return note if len(note) <= 60 else note[:59] + "…"


@dataclass
class RunSummary:
    """What a run log says, reduced to what classification and the results need."""

    waited: dict[str, float] = field(default_factory=dict)
    """Seconds the robot spent waiting, per :data:`WAIT_REASONS` entry."""
    waited_other: dict[str, float] = field(default_factory=dict)
    """The ``other`` seconds of :attr:`waited`, per :func:`other_wait` label."""
    acting: float = 0.0
    """Seconds a behaviour owned the robot."""
    lost_grips: list[dict[str, Any]] = field(default_factory=list)
    """Times ``attached(robot, X)`` vanished while no release-like behaviour was active."""
    events: dict[str, int] = field(default_factory=dict)
    outcome: dict[str, Any] = field(default_factory=dict)
    ticks: int = 0
    _t: float | None = None
    _attached: frozenset[str] = frozenset()
    _letting_go: bool = False
    """A release-like behaviour started since the robot last gained a grip."""
    _last: dict[str, Any] = field(default_factory=dict)
    _stuck: Debounce = field(default_factory=Debounce)
    """How long the (decision, active, candidates, note, false guards) of the ticks has stayed the same."""
    _last_started: str | None = None
    skill_failures: list[dict[str, Any]] = field(default_factory=list)
    """The executive's ``skill_failed`` events: t, behaviour, detail."""

    def __call__(self, record: Mapping[str, Any]) -> None:
        """Take one run-log record."""
        kind = record.get("kind")
        if kind == "tick":
            self._tick(record)
        elif kind == "event":
            name = str(record.get("event"))
            self.events[name] = self.events.get(name, 0) + 1
            if name in (EventName.SKILL_STARTED, EventName.SKILL_RESUMED):
                self._last_started = record.get("behaviour")
                if any(word in str(self._last_started or "") for word in _RELEASING):
                    self._letting_go = True
            elif name == EventName.SKILL_FAILED:
                self.skill_failures.append({"t": record.get("t"), "behaviour": record.get("behaviour"),
                                            "detail": record.get("detail", "")})
        elif kind == "outcome":
            self.outcome = {k: v for k, v in record.items() if k != "kind"}

    def _tick(self, rec: Mapping[str, Any]) -> None:
        t = float(rec.get("t", 0.0))
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        last = self._last
        if last:
            if last.get("active"):
                self.acting += dt
            else:
                reason = self._wait_reason(last)
                if reason is not None:
                    self.waited[reason] = self.waited.get(reason, 0.0) + dt
                if reason == "other":
                    label = other_wait(str(last.get("note") or ""))
                    self.waited_other[label] = self.waited_other.get(label, 0.0) + dt
        self._t = t
        self.ticks += 1
        attached = frozenset(b for r, a, b in (tuple(x) for x in rec.get("relations", [])) if r == "attached"
                             and a == "robot")
        active = rec.get("active")
        if attached - self._attached:
            self._letting_go = False  # a new grip: a release before it does not account for losing this one
        for gone in sorted(self._attached - attached):
            doing = str(active or self._last_started or "")
            # A release that ran since the grip accounts for it even if the relation (smoothed, as logged) vanishes
            # only once the next behaviour has started.
            if not self._letting_go and not any(word in doing for word in _RELEASING):
                during = active or (f"after {self._last_started}" if self._last_started else None)
                self.lost_grips.append({"t": t, "entity": gone, "during": during})
        self._attached = attached
        key = (rec.get("decision"), active, tuple(rec.get("dynamic", ())), rec.get("note", ""),
               tuple(sorted(k for k, v in dict(rec.get("guards", {})).items() if not v)))
        self._stuck.update(True, t, key)
        self._last = dict(rec)

    @staticmethod
    def _wait_reason(rec: Mapping[str, Any]) -> str | None:
        decision = rec.get("decision")
        if decision in (None, "wait"):
            return wait_reason(str(rec.get("note") or ""))
        false = [k for k, v in dict(rec.get("guards", {})).items() if not v]
        return "guard" if false else None

    @property
    def stuck_for(self) -> float:
        """Seconds the last (decision, active, candidates, note, false guards) had lasted at the end."""
        return 0.0 if self._t is None else self._stuck.held_for(self._t)

    def classify(self, outcome: Mapping[str, Any] | None = None) -> tuple[str, str]:
        """``(class, one-line reason)`` of the episode (``success`` when it succeeded)."""
        out = dict(outcome if outcome is not None else self.outcome)
        reason = str(out.get("reason", "?"))
        t = out.get("t", self._t)
        if out.get("success"):
            return "success", f"done at t={_num(t)} s"
        if reason == "collision":
            return "collision", f"robot touched the {out.get('entity', '?')} at t={_num(t)} s"
        if reason == "safety_stop":
            first = out.get("first_violation", t)
            return "safety_violation", (f"{out.get('safety_violations', '?')} SSM violation(s), first at "
                                        f"t={_num(first)} s, margin {out.get('min_safety_margin', '?')} m")
        if reason == "skill_failure":
            if out.get("attempts"):  # the executive gave up on it (executive.attempts)
                goal = dict(out.get("goal") or {})
                what = f"{out.get('skill', '?')}({', '.join(f'{k}={goal[k]}' for k in sorted(goal))})"
                return "skill_failure", (f"gave up on {what} after {out['attempts']} failed attempt(s), at "
                                         f"t={_num(t)} s: {out.get('message', '')}")
            return "skill_failure", f"{out.get('skill', '?')} failed at t={_num(t)} s: {out.get('message', '')}"
        if self.lost_grips:
            g = self.lost_grips[-1]
            more = f" (the last of {len(self.lost_grips)})" if len(self.lost_grips) > 1 else ""
            return "lost_grip", (f"attached(robot, {g['entity']}) vanished at t={_num(g['t'])} s "
                                 f"({g['during'] or 'before any behaviour'}), without a release{more}; ended {reason}")
        if reason == "panel_dropped":
            return "panel_dropped", f"{out.get('panel', 'a panel')} fell at t={_num(t)} s"
        if reason not in RAN_OUT:  # a task's own ending (``box_dropped``, ...): its own class
            return reason, f"{reason} at t={_num(t)} s" + (f" ({out['entity']})" if out.get("entity") else "")
        last = self._last
        worker = out.get("worker") or last.get("worker") or "?"
        stuck = f"{self.stuck_for:.1f} s"
        off = [p for p in out.get("panels", ()) if isinstance(p, Mapping) and not p.get("ok")
               and p.get("nails") and float(p.get("error", 0.0) or 0.0) > 0.0]
        if off and reason in ("deadlock", "timeout"):
            # Not a wait the robot could have ended: the panel is fixed where it is (a worker who did not wait for it
            # at the slot, nailing it while the robot was held by a guard).
            p = off[0]
            return "nailed_off_slot", (f"{p.get('panel', 'a panel')} was nailed {_num(p.get('error'), 2)} m off its slot "
                                       f"({p.get('nails')} nail(s)) before the robot had placed it; ended {reason}; "
                                       f"worker: {worker}")
        if last.get("active") and reason in ("timeout", "deadlock"):
            return "timeout_acting", (f"time ran out while {last['active']} was active "
                                      f"({last.get('feedback', '')}); worker: {worker}")
        false = sorted(k for k, v in dict(last.get("guards", {})).items() if not v)
        decision = last.get("decision")
        failed = [f for f in self.skill_failures if f["behaviour"] == decision]
        if reason in ("deadlock", "timeout") and decision not in (None, "wait") and failed:
            return "skill_failure", (f"{decision} failed {len(failed)} time(s), last at t={_num(failed[-1]['t'])} s: "
                                     f"{failed[-1]['detail']}; ended {reason}; worker: {worker}")
        if decision not in (None, "wait") and false:
            return "guard_blocked", (f"decided {decision} but guard {', '.join(false)} held it for {stuck} "
                                     f"(until t={_num(t)} s); worker: {worker}")
        if reason in ("deadlock", "timeout") and decision in (None, "wait"):
            candidates = ", ".join(last.get("dynamic", ())) or "none"
            note = last.get("note") or "waiting"
            return "deadlock", (f"robot waited {stuck} between [{candidates}] ({note}); worker: {worker}"
                                + (f"; stopped after {out.get('idle_for')} s idle" if reason == "deadlock" else ""))
        return "timeout", f"{reason} at t={_num(t)} s; last decision {decision}; worker: {worker}"

    def to_json(self) -> dict[str, Any]:
        out = {"waited": {k: round(v, 2) for k, v in sorted(self.waited.items())}, "acting": round(self.acting, 2),
               "lost_grips": self.lost_grips, "events": dict(sorted(self.events.items())), "ticks": self.ticks}
        if self.waited_other:
            out["waited_other"] = {k: round(v, 2) for k, v in sorted(self.waited_other.items())}
        return out


def _num(value: Any, digits: int = 1) -> str:
    try:
        return f"{float(value):.{digits}f}"
    except (TypeError, ValueError):
        return "?"


def summarise_records(records: Iterable[Mapping[str, Any]]) -> RunSummary:
    summary = RunSummary()
    for record in records:
        summary(record)
    return summary


def summarise_runlog(path: str | Path) -> RunSummary:
    """A summary of a run-log file (lines that are not JSON objects, e.g. a truncated last line, are skipped)."""
    def records() -> Iterable[Mapping[str, Any]]:
        with open(path, encoding="utf-8", errors="replace") as handle:
            for line in handle:
                try:
                    rec = json.loads(line)
                except ValueError:
                    continue
                if isinstance(rec, dict):
                    yield rec
    return summarise_records(records())
