"""Decisions checked against the truth: an oracle that decides beside the executive and never acts.

Each tick, the :class:`Oracle` takes the ground truth (every entity in view, every relation perceptible, no noise,
no blackout: ``World.truth()``), smooths it with the policy's own flicker window (the learned states are smoothed
graphs: the demonstrations were smoothed ground truth), and decides with its **own**
:class:`~executive.decision.DecisionMaker` of the same model — its own dynamic-matching history and patience clocks,
fed the truth every tick, and the robot's own last behaviour as the executive's decision maker had it that tick
(the robot knows what it did). It then compares that decision with the one the executive's decision maker produced
the same tick. Nothing of it reaches the tree, the context or the robot.

**What "agree" means.** The compared decision is the ``DecisionMaker``'s output of the tick (``context.decision``),
``wait`` included, *not* what the tree ran: while a behaviour owns the robot the tree keeps running it whatever the
decision says, and a decided behaviour may be held by a guard or blocked after it just ended; those ticks count by
the decision. A tick without a decision (nothing perceived yet) counts as ``wait``. Per episode
(:meth:`Oracle.summary`):

- ``agree``: ticks where both decided the same behaviour, or both wait, of ``ticks``;
- ``acted_where_oracle_waits``: ticks where the executive decided a behaviour and the oracle waits, per behaviour,
  with the behaviour's guards at each occurrence (a run of such ticks with one behaviour) as the tree's guard
  context had them; ``started``: how many of the behaviour's starts (or resumes) fell on such a tick, i.e. the
  robot took the robot on a decision the oracle would not have taken. Releases (behaviours whose learned change
  lets go of something attached to the robot) are counted apart in ``releases_where_oracle_waits`` (target 0);
- ``other_behaviour``: ticks where both act, with different behaviours;
- ``waited_where_oracle_acts``: ticks (and seconds: ticks x the tick period) where the executive waits and the
  oracle decides a behaviour, per the oracle's behaviour;
- ``patience``: ticks where the patience rule fired in the executive (it decided a behaviour where the plain rule,
  no candidate set aside as stale, would wait: ``Decision.plain``), how many separate times it began to fire
  (``onsets``), and on how many of its ticks the oracle decided the same behaviour (``oracle_agreed``).

Summaries of several episodes (or of several robots of one episode) add up with :func:`merge_summaries`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from executive.compiler import CompiledPolicy, releasing_behaviours
from executive.context import ExecutiveContext
from executive.decision import WAIT, Decision, DecisionMaker
from executive.guard_decorator import GuardCondition
from executive.guards import GuardSet
from executive.observability import Observability
from executive.observation import Observation
from executive.runlog import EventName
from executive.smoothing import RelationSmoother

MAX_OCCURRENCES = 50
"""Occurrences of "acted where the oracle waits" kept per summary (all are counted; the rest are left out)."""

_STARTS = (EventName.SKILL_STARTED.value, EventName.SKILL_RESUMED.value)


@dataclass(frozen=True)
class BehaviourGuards:
    """The guards the tree checks before a behaviour's skill leaf (one :class:`GuardCondition`)."""

    names: tuple[str, ...]
    only_for: Mapping[str, frozenset[str]]
    """Guard -> the transitions it is attached to alone: it counts only when the decision goes through one."""


@dataclass
class _Occurrence:
    behaviour: str
    t: float
    until: float
    ticks: int
    guards: dict[str, bool]
    """The behaviour's guards at its start if it started during the occurrence, else at the first tick."""
    started: bool = False

    def to_json(self) -> dict[str, Any]:
        return {"behaviour": self.behaviour, "t": round(self.t, 4), "until": round(self.until, 4),
                "ticks": self.ticks, "started": self.started, "guards": dict(self.guards),
                "guards_at": "start" if self.started else "first tick"}


@dataclass
class Oracle:
    """Decides on the truth beside one executive and counts where the two differ (the module doc says how).

    Args:
        maker: A :class:`DecisionMaker` of the policy's model with every relation perceptible (the oracle's own,
            never the executive's).
        smoother: The policy's flicker smoothing, applied to the truth (None: no smoothing).
        guards: The tree's guard set (None: an unguarded tree), to say which guards held where the executive acted.
        behaviour_guards: Behaviour -> the guards its branch checks.
        releasing: The behaviours that let go (counted apart).
        tick_period: Seconds per tree tick (for the seconds waited).
    """

    maker: DecisionMaker
    smoother: RelationSmoother | None
    guards: GuardSet | None
    behaviour_guards: Mapping[str, BehaviourGuards]
    releasing: frozenset[str]
    tick_period: float
    decision: Decision | None = field(default=None, init=False)
    """The oracle's decision of the last tick."""
    _counts: dict[str, Any] = field(default_factory=dict, init=False)
    _occurrences: list[_Occurrence] = field(default_factory=list, init=False)
    _open: _Occurrence | None = field(default=None, init=False)
    _seen_events: int = field(default=0, init=False)
    _patience_before: bool = field(default=False, init=False)
    _record: dict[str, Any] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        if self.tick_period <= 0:
            raise ValueError(f"the oracle's tick period must be positive seconds, got {self.tick_period}")
        self.reset()

    @classmethod
    def beside(cls, compiled: CompiledPolicy, tick_period: float) -> Oracle:
        """An oracle for ``compiled``'s policy: the same model, every relation perceptible, the same smoothing
        window, the tree's guards."""
        model = compiled.model
        maker = DecisionMaker(model, Observability.everything(list(model.vocabulary.relation_kinds)),
                              patience_factor=compiled.maker.patience_factor,
                              patience_margin=compiled.maker.patience_margin)
        smoother = RelationSmoother(compiled.smoother.window) if compiled.smoother is not None else None
        return cls(maker, smoother, compiled.guards, guards_of_tree(compiled), releasing_behaviours(model),
                   tick_period)

    def reset(self) -> None:
        """Forget the episode (before the next one)."""
        self.maker.reset()
        if self.smoother is not None:
            self.smoother.reset()
        self.decision = None
        self._counts = {"ticks": 0, "agree": 0, "acted": {}, "started": {}, "releases": 0, "release_starts": 0,
                        "other": 0, "waited": {}, "patience": 0, "patience_onsets": 0, "patience_agreed": 0}
        self._occurrences = []
        self._open = None
        self._seen_events = 0
        self._patience_before = False
        self._record = {}

    # -- one tick ----------------------------------------------------------------------------------------------
    def tick(self, context: ExecutiveContext, truth: Observation, last_behaviour: str | None) -> dict[str, Any]:
        """Decide on ``truth`` and compare with the executive's decision of this tick (``context.decision``, taken
        with ``last_behaviour``, the robot's last behaviour before the tick); returns the tick's oracle fields for
        the run log (also :attr:`record`). Reads the context; changes nothing in it."""
        obs = self.smoother(truth) if self.smoother is not None else truth
        oracle = self.maker.decide(obs, last_behaviour)
        self.decision = oracle
        executive = context.decision
        ours = executive.behaviour if executive is not None else WAIT
        theirs = oracle.behaviour
        events = context.events[self._seen_events:]
        self._seen_events = len(context.events)
        starts = [e["behaviour"] for e in events if e.get("event") in _STARTS]
        c = self._counts
        c["ticks"] += 1
        agree = ours == theirs
        c["agree"] += agree
        t = truth.t
        if ours != WAIT and theirs == WAIT:
            c["acted"][ours] = c["acted"].get(ours, 0) + 1
            started = ours in starts
            if started:
                c["started"][ours] = c["started"].get(ours, 0) + 1
            if ours in self.releasing:
                c["releases"] += 1
                c["release_starts"] += started
            self._occurred(ours, t, context, executive, started)
        else:
            self._close()
            if ours == WAIT and theirs != WAIT:
                c["waited"][theirs] = c["waited"].get(theirs, 0) + 1
            elif not agree:
                c["other"] += 1
        fired = executive is not None and ours != WAIT and executive.plain == WAIT
        if fired:
            c["patience"] += 1
            c["patience_agreed"] += agree
            c["patience_onsets"] += not self._patience_before
        self._patience_before = fired
        record: dict[str, Any] = {"decision": theirs, "dynamic": list(oracle.dynamic), "agree": agree}
        if fired:
            record["patience"] = True
        self._record = record
        return record

    @property
    def record(self) -> dict[str, Any]:
        """The oracle fields of the last tick's run-log record."""
        return dict(self._record)

    def _occurred(self, behaviour: str, t: float, context: ExecutiveContext, decision: Decision | None,
                  started: bool) -> None:
        """One tick of "acted where the oracle waits": extends the open occurrence or opens one with the guards of
        ``behaviour`` now."""
        if self._open is not None and self._open.behaviour == behaviour:
            self._open.until = t
            self._open.ticks += 1
            if started and not self._open.started:
                self._open.started = True
                self._open.guards = self.guard_values(behaviour, context, decision)  # those at the start
            return
        self._close()
        self._open = _Occurrence(behaviour, t, t, 1, self.guard_values(behaviour, context, decision), started)

    def _close(self) -> None:
        if self._open is not None:
            self._occurrences.append(self._open)
            self._open = None

    def guard_values(self, behaviour: str, context: ExecutiveContext, decision: Decision | None) -> dict[str, bool]:
        """The guards the tree checks for ``behaviour`` at this tick, each with its value on the tree's guard context
        (the same observation and variables the tree's guard nodes read); a guard attached to transitions alone
        counts only when the decision goes through one of them, as in the tree."""
        spec = self.behaviour_guards.get(behaviour)
        if self.guards is None or spec is None:
            return {}
        through = set(decision.transitions) if decision is not None else set()
        gctx = context.guard_context()
        return {name: self.guards.evaluate(name, gctx) for name in spec.names
                if name not in spec.only_for or spec.only_for[name] & through}

    # -- the episode -------------------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The episode's figures so far (JSON-ready; :func:`merge_summaries` adds several up)."""
        c = self._counts
        occurrences = self._occurrences + ([self._open] if self._open is not None else [])
        return _summary(ticks=c["ticks"], agree=c["agree"], acted=dict(c["acted"]), started=dict(c["started"]),
                        releases=c["releases"], release_starts=c["release_starts"], other=c["other"],
                        waited=dict(c["waited"]), period=self.tick_period, patience=c["patience"],
                        onsets=c["patience_onsets"], agreed=c["patience_agreed"],
                        occurrences=[o.to_json() for o in occurrences], episodes=1)


def guards_of_tree(compiled: CompiledPolicy) -> dict[str, BehaviourGuards]:
    """Behaviour -> the guards its branch of the compiled tree checks (none for an unguarded branch)."""
    out: dict[str, BehaviourGuards] = {}
    for node in compiled.root.iterate():
        if isinstance(node, GuardCondition):
            out[node.behaviour] = BehaviourGuards(node.names, {k: frozenset(v) for k, v in node.only_for.items()})
    return out


def _summary(*, ticks: int, agree: int, acted: Mapping[str, int], started: Mapping[str, int], releases: int,
             release_starts: int, other: int, waited: Mapping[str, int], period: float | None, patience: int,
             onsets: int, agreed: int, occurrences: Sequence[Mapping[str, Any]], episodes: int,
             waited_seconds: float | None = None, acted_episodes: int | None = None,
             release_episodes: int | None = None, more: int = 0) -> dict[str, Any]:
    acted_ticks = sum(acted.values())
    waited_ticks = sum(waited.values())
    seconds = waited_seconds if waited_seconds is not None else waited_ticks * float(period or 0.0)
    kept = list(occurrences)[:MAX_OCCURRENCES]
    return {
        "episodes": episodes,
        "ticks": ticks,
        "agree": agree,
        "agree_rate": round(agree / ticks, 6) if ticks else None,
        "acted_where_oracle_waits": {
            "ticks": acted_ticks, "started": sum(started.values()),
            "episodes": acted_episodes if acted_episodes is not None else int(acted_ticks > 0),
            "by_behaviour": {b: {"ticks": n, "started": started.get(b, 0)} for b, n in sorted(acted.items())},
            "occurrences": kept, "occurrences_left_out": more + len(occurrences) - len(kept)},
        "releases_where_oracle_waits": {
            "ticks": releases, "started": release_starts,
            "episodes": release_episodes if release_episodes is not None else int(releases > 0)},
        "other_behaviour": {"ticks": other},
        "waited_where_oracle_acts": {"ticks": waited_ticks, "seconds": round(seconds, 4),
                                     "by_behaviour": dict(sorted(waited.items()))},
        "patience": {"fired": patience, "onsets": onsets, "oracle_agreed": agreed},
    }


def merge_summaries(summaries: Iterable[Mapping[str, Any]], *, one_episode: bool = False) -> dict[str, Any]:
    """Several summaries added up: counts and seconds summed, occurrences kept in order up to
    :data:`MAX_OCCURRENCES`, ``episodes`` counted (a summary that is itself a merge counts its own) — or, with
    ``one_episode`` (the robots of one episode), the result is one episode, and it acted where the oracle waits if
    any robot did. Raises ``ValueError`` naming a summary that lacks a field."""
    acted: dict[str, int] = {}
    started: dict[str, int] = {}
    waited: dict[str, int] = {}
    totals = {"ticks": 0, "agree": 0, "releases": 0, "release_starts": 0, "other": 0, "patience": 0, "onsets": 0,
              "agreed": 0, "episodes": 0, "acted_episodes": 0, "release_episodes": 0, "more": 0}
    seconds = 0.0
    occurrences: list[Mapping[str, Any]] = []
    for i, s in enumerate(summaries):
        try:
            a, r = s["acted_where_oracle_waits"], s["releases_where_oracle_waits"]
            w, p = s["waited_where_oracle_acts"], s["patience"]
            totals["ticks"] += int(s["ticks"])
            totals["agree"] += int(s["agree"])
            totals["episodes"] += int(s.get("episodes", 1))
            for b, row in a["by_behaviour"].items():
                acted[b] = acted.get(b, 0) + int(row["ticks"])
                started[b] = started.get(b, 0) + int(row["started"])
            totals["acted_episodes"] += int(a["episodes"])
            totals["releases"] += int(r["ticks"])
            totals["release_starts"] += int(r["started"])
            totals["release_episodes"] += int(r["episodes"])
            totals["other"] += int(s["other_behaviour"]["ticks"])
            for b, n in w["by_behaviour"].items():
                waited[b] = waited.get(b, 0) + int(n)
            seconds += float(w["seconds"])
            totals["patience"] += int(p["fired"])
            totals["onsets"] += int(p["onsets"])
            totals["agreed"] += int(p["oracle_agreed"])
            occurrences.extend(a["occurrences"])
            totals["more"] += int(a.get("occurrences_left_out", 0))
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"oracle summary {i}: expected the fields of Oracle.summary(), {err!r} in "
                             f"{dict(s) if isinstance(s, Mapping) else s!r:.200}") from err
    if one_episode:
        totals["episodes"] = 1
        totals["acted_episodes"] = int(totals["acted_episodes"] > 0)
        totals["release_episodes"] = int(totals["release_episodes"] > 0)
    return _summary(ticks=totals["ticks"], agree=totals["agree"], acted=acted, started=started,
                    releases=totals["releases"], release_starts=totals["release_starts"], other=totals["other"],
                    waited=waited, period=None, patience=totals["patience"], onsets=totals["onsets"],
                    agreed=totals["agreed"], occurrences=occurrences, episodes=totals["episodes"],
                    waited_seconds=seconds, acted_episodes=totals["acted_episodes"],
                    release_episodes=totals["release_episodes"], more=totals["more"])


def summary_line(summary: Mapping[str, Any]) -> str:
    """An oracle summary in one line, for the terminal."""
    acted, waited = summary["acted_where_oracle_waits"], summary["waited_where_oracle_acts"]
    releases, patience = summary["releases_where_oracle_waits"], summary["patience"]
    rate = summary["agree_rate"]
    return (f"oracle: {summary['agree']}/{summary['ticks']} ticks agree ({100 * rate if rate is not None else 0:.1f}%); "
            f"acted where it waits {acted['ticks']} ticks ({acted['started']} starts; releases {releases['ticks']} "
            f"ticks, {releases['started']} starts); waited where it acts {waited['ticks']} ticks "
            f"({waited['seconds']:.1f} s); patience fired {patience['fired']} ticks, oracle agreed "
            f"{patience['oracle_agreed']}")
