"""Deciding who acts on a stream of observations, for one ESEC model (paper section 3.3.2): dynamic matching,
patience and the choice of a behaviour.

**Dynamic matching** keeps a current static match s (:mod:`executive.matching`) only when some static match p of
the previous key observation leads to it: either p = s and the observation's semantic difference is empty, or a
transition p → s exists and the difference between the observations equals the states' difference. Differences are
compared under one binding, the current static match's, relation for relation, on the bound entities in view and the
relations the robot can perceive (an entity that has just come into view is taken as p says it was; a learned change
the robot cannot see now is not taken). When dynamic matching filters out every static match, the decision at that
key observation is ``wait`` and the next key observation is matched statically only.

**Patience** (this project's rule beside the paper's, docs/matching.md). A candidate state in which only another
agent was seen to act is set aside as *stale* once it has been a candidate for longer than the demonstrations stayed
in it before that agent acted (with a factor and a margin: :data:`PATIENCE_FACTOR`, :data:`PATIENCE_MARGIN`).

**Deciding.** Each candidate state maps to its robot behaviour; a state with no robot transition maps to
``wait`` (another agent acts there). One behaviour for every candidate is the decision; several, or no
candidate, is ``wait``.
"""

from __future__ import annotations

from collections import ChainMap
from collections.abc import Callable, Iterable, Iterator, Mapping, MutableMapping
from dataclasses import dataclass, field

from executive.esec import ESECModel, Transition
from executive.matching import StaticMatcher, StaticMatches, StaticResult
from executive.observability import Observability
from executive.observation import Observation
from executive.world import Relation, RelationKind

WAIT = "wait"
"""The decision that no robot behaviour runs now."""


class Reasons(MutableMapping[str, str]):
    """State -> why it is not a candidate, in the order the states were rejected. The static reasons are written
    only when read."""

    def __init__(self, static: StaticMatches) -> None:
        self._static = static
        self._items: dict[str, str | None] = dict.fromkeys(static.rejected())
        """State -> its reason, None for a static one not yet read."""

    def __getitem__(self, state: str) -> str:
        item = self._items[state]
        return f"static: {self._static.reason(state)}" if item is None else item

    def __setitem__(self, state: str, reason: str) -> None:
        self._items[state] = reason

    def __delitem__(self, state: str) -> None:
        del self._items[state]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"Reasons({dict(self)!r})"


def _overlay(base: Mapping[str, str], extra: dict[str, str]) -> Mapping[str, str]:
    """``base`` with ``extra`` over it, without writing the reasons of ``base`` that are written only when read."""
    return ChainMap(extra, base if isinstance(base, MutableMapping) else dict(base))


@dataclass(frozen=True)
class Decision:
    """One decision, explaining itself."""

    t: float
    static: tuple[str, ...]
    dynamic: tuple[str, ...]
    behaviour: str
    """The behaviour to run, or ``"wait"``."""
    transitions: tuple[str, ...]
    """Robot transitions that lead to the behaviour (for guards attached to one transition)."""
    reasons: Mapping[str, str]
    """Why each non-candidate state was rejected."""
    bindings: Mapping[str, Mapping[str, str]]
    note: str = ""
    keyframe: bool = True
    reached: frozenset[str] = frozenset()
    """Robot behaviours whose learned transitions lead to every dynamic candidate: the candidates are what that
    behaviour brings about (the robot's own progress while it runs, not a new situation)."""
    plain: str | None = None
    """The decision the plain rule would take, with no candidate set aside as stale, when the patience rule changed
    it (``behaviour`` is then the patience rule's); None when patience changed nothing. ``behaviour != "wait"`` and
    ``plain == "wait"``: the robot acts because of patience where the paper's rule would wait."""

    @property
    def is_wait(self) -> bool:
        return self.behaviour == WAIT

    def to_json(self) -> dict[str, object]:
        return {
            "t": self.t,
            "static": list(self.static),
            "dynamic": list(self.dynamic),
            "decision": self.behaviour,
            "transitions": list(self.transitions),
            "note": self.note,
            "keyframe": self.keyframe,
            "reached": sorted(self.reached),
            "rejected": dict(self.reasons),
        }


PATIENCE_FACTOR = 1.5
PATIENCE_MARGIN = 2.0
"""A candidate state in which only another agent was seen to act is *stale* once it has been a candidate for longer
than ``PATIENCE_FACTOR`` x the longest time the demonstrations stayed in it before that agent acted, plus
``PATIENCE_MARGIN`` seconds: the worker is not doing what that state says they do."""


@dataclass
class DecisionMaker:
    """Static then dynamic matching over a stream of observations, for one ESEC model, and who acts."""

    model: ESECModel
    observability: Observability
    patience_factor: float = PATIENCE_FACTOR
    patience_margin: float = PATIENCE_MARGIN
    matcher: StaticMatcher = field(init=False)
    _prev_obs: Observation | None = field(default=None, init=False)
    _prev_static: dict[str, StaticResult] = field(default_factory=dict, init=False)
    _skip_dynamic: bool = field(default=False, init=False)
    _last: Decision | None = field(default=None, init=False)
    _watched: dict[str, float] = field(default_factory=dict, init=False)
    """Candidate -> seconds it has been a candidate while the only question was whether the robot acts (at most one
    robot behaviour among the candidates)."""
    _clock: float | None = field(default=None, init=False)
    _match_note: str = field(default="", init=False)
    _match_reasons: Mapping[str, str] = field(default_factory=dict, init=False)
    _last_behaviour: str | None = field(default=None, init=False)
    _back: tuple[tuple[frozenset[str], frozenset[Relation]], tuple[str, ...]] | None = field(default=None, init=False)
    """The key frame before the previous one: its observation's key and its candidates (a rollback returns there)."""
    _changed: frozenset[Relation] = field(default=frozenset(), init=False)
    """While deciding on a key frame: the relations that differ from the previous key frame's."""

    def __post_init__(self) -> None:
        self.matcher = StaticMatcher(self.model, self.observability)
        self._learned_types = {e.id: e.type for e in self.model.vocabulary.entities.values()}
        self._kinds = self.model.vocabulary.relation_kinds
        self._sources: dict[str, set[str]] = {sid: {sid} for sid in self.model.states}
        """State -> the states it can follow: itself, and the sources of the transitions into it."""
        for t in self.model.transitions:
            self._sources.setdefault(t.target, {t.target}).add(t.source)
        self._changes: dict[tuple[str, str], tuple[Relation, ...]] = {}
        """(p, s) -> the perceptible relations of the learned change from p to s (computed when first needed)."""
        self._seen_relations: dict[str, tuple[Relation, ...]] = {}
        """State -> its perceptible relations (computed when first needed)."""
        self._effects: dict[str, frozenset[tuple[str, str, str, str]]] = {}
        self._robot_from: dict[str, list[Transition]] = {}
        self._leads_to: dict[str, set[str]] = {}
        """Robot behaviour -> the states its learned transitions enter."""
        for t in self.model.robot_transitions:
            self._robot_from.setdefault(t.source, []).append(t)
            if t.behaviour:
                self._leads_to.setdefault(t.behaviour, set()).add(t.target)
        self.patience: dict[str, float] = {}
        """State -> seconds after which it is stale (states where only another agent acts, with dwell times)."""
        for sid in self.model.states:
            if sid in self._robot_from:
                continue
            dwell = [d for t in self.model.transitions_from(sid) for d in t.dwell]
            if dwell:
                self.patience[sid] = self.patience_factor * max(dwell) + self.patience_margin

    def reset(self) -> None:
        self._prev_obs = None
        self._prev_static = {}
        self._skip_dynamic = False
        self._last = None
        self._watched = {}
        self._clock = None
        self._back = None

    def decide(self, obs: Observation, last_behaviour: str | None = None) -> Decision:
        """The decision on ``obs``. ``last_behaviour``: the robot's own last behaviour ("" for none yet; None: not
        known), which it knows without perceiving it: among candidates that disagree, those the demonstrations
        entered after that behaviour are preferred."""
        self._last_behaviour = last_behaviour
        self._watch(obs)
        if self._last is not None and self._prev_obs is not None and obs.key() == self._prev_obs.key():
            last = self._last
            return self._choose(obs.t, last.static, last.dynamic, self._match_reasons, last.bindings,
                                self._match_note, keyframe=False)
        matches = self.matcher.matches(obs)
        static = matches.matched
        reasons = Reasons(matches)
        note = ""
        if self._prev_obs is None or self._skip_dynamic or not self._prev_static:
            # Nothing to reason from: the first observation, one after dynamic matching filtered out every
            # candidate, or one after an observation that matched no state at all.
            dynamic = list(static)
            if self._skip_dynamic:
                note = "dynamic matching skipped after it filtered out every candidate"
            self._skip_dynamic = False
        else:
            dynamic, tracked, untracked = [], [], {}
            back = self._back
            # The last change undone: back where the robot was (a rollback, as in learning).
            undone = back[1] if back is not None and back[0] == obs.key() else ()
            self._changed = self._prev_obs.graph.relations ^ obs.graph.relations
            last_bindings = self._last.bindings if self._last is not None else {}
            in_view = obs.graph.entities
            for sid, res in static.items():
                # A last candidate leads to sid only if sid's binding still explains every entity in view that the
                # candidate's binding explained (interchangeable ones may swap): a state does not stand by leaving
                # the panel it was about unbound while that panel is in view.
                images = set(res.binding.values())
                same = frozenset(p for p, b in last_bindings.items() if images >= in_view.intersection(b.values()))
                why, source = (None, "") if sid in undone else self._dynamic_reason(sid, res, obs, first=same)
                if why is None:
                    dynamic.append(sid)
                    if not source or source in same:
                        tracked.append(sid)
                    else:
                        untracked[sid] = source
                else:
                    reasons[sid] = f"dynamic: {why}"
            if tracked and len(tracked) < len(dynamic):
                # Tracking: of the states the observed change leads to, those that follow from the last candidates
                # (not only from any static match of the last key observation) are the candidates.
                for sid, source in untracked.items():
                    reasons[sid] = (f"dynamic: no successor of the last candidates ({', '.join(last_bindings)}) "
                                    f"under a binding that keeps what they bound in view (follows only from "
                                    f"{source} as a static match)")
                dynamic = tracked
            if static and not dynamic:
                self._skip_dynamic = True
                note = "dynamic matching filtered out every static match; matching statically at the next key frame"
        self._watched = {sid: self._watched.get(sid, 0.0) for sid in dynamic}
        self._match_note, self._match_reasons = note, reasons
        decision = self._choose(obs.t, tuple(static), tuple(dynamic), reasons,
                                {sid: static[sid].binding for sid in dynamic}, note, keyframe=True)
        if self._prev_obs is not None and self._last is not None:
            self._back = (self._prev_obs.key(), self._last.dynamic)
        self._prev_obs = obs
        self._prev_static = static
        self._last = decision
        return decision

    def _watch(self, obs: Observation) -> None:
        """Advance the candidates' watched time, but only while the candidates ask one question: does the robot do
        its one behaviour, or does the worker act first? When they map to several robot behaviours the observation
        does not say what the robot would do, and no waiting time can tell (an empty view matches every state)."""
        dt = 0.0 if self._clock is None else max(0.0, obs.t - self._clock)
        self._clock = obs.t
        if dt and len(self._intents(self._watched)) <= 1:
            for sid in self._watched:
                self._watched[sid] += dt

    def _choose(self, t: float, static: tuple[str, ...], dynamic: tuple[str, ...], reasons: Mapping[str, str],
                bindings: Mapping[str, Mapping[str, str]], match_note: str, *, keyframe: bool) -> Decision:
        """Who acts: the behaviour of the live candidates (stale ones set aside), or wait."""
        stale = [sid for sid in dynamic if sid in self.patience and self._watched.get(sid, 0.0) > self.patience[sid]]
        live = [sid for sid in dynamic if sid not in stale]
        behaviour, transitions, preferred_note = self._select(live)
        note = match_note or preferred_note
        plain = None
        if stale and (without := self._select(list(dynamic))[0]) != behaviour:
            plain = without
        if not dynamic and not note:
            note = "no learned state matches the observation"
        elif dynamic and not live:
            note = (f"every candidate is a state where another agent acts, and none has acted for longer than "
                    f"the demonstrations took ({', '.join(stale)} stale)")
        elif behaviour == WAIT and live and not note:
            note = "candidates map to different behaviours" if transitions else "no robot behaviour from the candidates"
        elif stale and not note:
            note = f"set aside as stale (no other agent acted as there): {', '.join(stale)}"
        if stale:
            reasons = _overlay(reasons, {sid: (f"stale: a candidate for {self._watched[sid]:.1f} s, longer than the "
                                               f"worker took there ({self.patience[sid]:.1f} s with margin)")
                                         for sid in stale})
        candidates = set(dynamic)
        reached = frozenset(b for b, targets in self._leads_to.items() if candidates <= targets) if candidates \
            else frozenset()
        return Decision(t, static, dynamic, behaviour, tuple(transitions), reasons, bindings, note, keyframe=keyframe,
                        reached=reached, plain=plain)

    def _select(self, candidates: list[str]) -> tuple[str, list[str], str]:
        """The behaviour of ``candidates`` (or wait), its transitions, and a note when the robot's own last behaviour
        broke a tie: among candidates that disagree, those the demonstrations entered after it are preferred."""
        behaviour, transitions = self._behaviour_of(candidates)
        last = self._last_behaviour
        if behaviour == WAIT and len(candidates) > 1 and last is not None:
            after = [sid for sid in candidates if last in self.model.states[sid].after]
            if after and len(after) < len(candidates):
                preferred, preferred_transitions = self._behaviour_of(after)
                if preferred != WAIT:
                    return preferred, preferred_transitions, (f"preferred {', '.join(after)}: the demonstrations "
                                                              f"were there after the robot's {last or 'start'}")
        return behaviour, transitions, ""

    def _dynamic_reason(self, sid: str, res: StaticResult, obs: Observation,
                        first: frozenset[str] = frozenset()) -> tuple[str | None, str]:
        """Why ``sid`` cannot follow any previous static match (None: it can), under one binding, the current one,
        and the previous state it follows from (states in ``first``, the last candidates, are tried first, so the
        one returned is among them if any of them leads to ``sid``).

        The previous observation must fit the previous state under that binding, and the observed change must be the
        states' change. What the previous observation did not see (an entity that has just come into view) is taken
        as the previous state says it was, so the worker walking back into view is no change, and one who touched
        the panel out of view shows that change. A learned change that the robot cannot see now (an entity of it out
        of view or unbound) was not observed: the transition is not taken on it, and the previous state stands."""
        prev_obs = self._prev_obs
        assert prev_obs is not None
        binding = res.binding
        sources = self._sources[sid]
        failures, unseen = [], []
        before_seen, now_seen = prev_obs.graph.entities, obs.graph.entities
        images = {o for o in binding.values() if o in now_seen}
        changed: set[Relation] | None = None
        fits: Callable[[str, Mapping[str, str] | None], bool] | None = None
        previous = sorted(self._prev_static, key=lambda pid: pid not in first) if first else self._prev_static
        for pid in previous:
            if pid not in sources:
                continue
            if fits is None:
                fits = self.matcher.consistency(prev_obs, binding)
            if not fits(pid, self._prev_static[pid].binding):
                failures.append(pid)
                continue
            learned = self._change(pid, sid)
            if any(binding.get(a) not in images or binding.get(b) not in images for _r, a, b in learned):
                unseen.append(pid)
                continue
            # The observed change on the bound entities in view now (the same for every pid): the previous
            # observation's relations among them, and what has just come into view as the previous state says it
            # was, against the observation's. As sets: (seen before | predicted) ^ now is
            # (seen before ^ now) ^ (predicted - seen before), and the first is the change of the whole observation
            # among those entities.
            if changed is None:
                changed = {r for r in self._changed if r[1] in images and r[2] in images}
            observed = changed
            if not images <= before_seen:
                seen_before = {r for r in prev_obs.graph.relations if r[1] in images and r[2] in images}
                predicted = {(r, binding[a], binding[b]) for r, a, b in self._perceptible_relations(pid)
                             if a in binding and b in binding
                             and (binding[a] not in before_seen or binding[b] not in before_seen)
                             and binding[a] in images and binding[b] in images}
                observed = changed ^ (predicted - seen_before)
            if observed == {(r, binding[a], binding[b]) for r, a, b in learned}:
                return None, pid
            failures.append(pid)
        if first:  # in the order of the previous static matches, as they are reported
            failures = [pid for pid in self._prev_static if pid in set(failures)]
            unseen = [pid for pid in self._prev_static if pid in set(unseen)]
        if failures:
            return f"observed change differs from the change from {', '.join(failures)} (under the current binding)", ""
        if unseen:
            return f"the change from {', '.join(unseen)} is not in view (an entity of it unseen): not observed", ""
        return f"no transition from a previous candidate ({', '.join(self._prev_static)})", ""

    def _change(self, pid: str, sid: str) -> tuple[Relation, ...]:
        """The perceptible relations of the learned change from ``pid`` to ``sid`` (a property of the model: computed
        once per pair)."""
        change = self._changes.get((pid, sid))
        if change is None:
            types, perceptible = self._learned_types, self.observability.perceptible
            change = self._changes[(pid, sid)] = tuple(
                r for r in self.model.difference(pid, sid) if perceptible(r[0], types[r[1]], types[r[2]]))
        return change

    def _perceptible_relations(self, sid: str) -> tuple[Relation, ...]:
        """The perceptible relations of state ``sid`` (computed once per state)."""
        rels = self._seen_relations.get(sid)
        if rels is None:
            types, perceptible = self._learned_types, self.observability.perceptible
            rels = self._seen_relations[sid] = tuple(
                r for r in self.model.states[sid].graph.relations if perceptible(r[0], types[r[1]], types[r[2]]))
        return rels

    def _main_effects(self, transitions: list[Transition]) -> set[frozenset[tuple[str, str, str, str]]]:
        """The main effect of each (source, behaviour) among ``transitions``: the non-empty effect its transitions
        were seen with most often (ties: every tied one)."""
        seen: dict[tuple[str, str], dict[frozenset[tuple[str, str, str, str]], int]] = {}
        for t in transitions:
            effect = self._effect(t)
            if effect:
                counts = seen.setdefault((t.source, t.behaviour or WAIT), {})
                counts[effect] = counts.get(effect, 0) + max(1, len(t.seen))
        mains: set[frozenset[tuple[str, str, str, str]]] = set()
        for counts in seen.values():
            top = max(counts.values())
            mains.update(e for e, n in counts.items() if n == top)
        return mains

    def _effect(self, t: Transition) -> frozenset[tuple[str, str, str, str]]:
        """What a robot transition changes in the robot's sphere: (+/-, relation, type, type) of the learned
        difference's relations that involve the robot or what it holds or is attached to (before or after), so that
        what the worker happened to do at the same moment (picking up the gun) is not part of the robot's effect.
        (A property of the model: computed once per transition.)"""
        effect = self._effects.get(t.id)
        if effect is None:
            effect = self._effects[t.id] = self._compute_effect(t)
        return effect

    def _compute_effect(self, t: Transition) -> frozenset[tuple[str, str, str, str]]:
        before = self.model.states[t.source].graph.relations
        after = self.model.states[t.target].graph.relations
        robot = self.model.robot
        sphere = {robot} | {b for r, a, b in before | after if a == robot and self._kinds.get(r) is RelationKind.KINEMATIC}
        types = self._learned_types
        return frozenset(("+" if r in after else "-", r[0], types[r[1]], types[r[2]]) for r in before ^ after
                         if r[1] in sphere or r[2] in sphere)

    def _intents(self, candidates: Iterable[str]) -> set[frozenset[tuple[str, str, str, str]]]:
        """The distinct robot effects the candidates' robot transitions have (alternatives count once; a call after
        which only someone else changed something has no effect of its own and is not counted)."""
        return {e for sid in candidates for t in self._robot_from.get(sid, ()) if (e := self._effect(t))}

    def _behaviour_of(self, candidates: list[str]) -> tuple[str, list[str]]:
        """One behaviour for all candidates, or wait. Robot behaviours of different names with the same effect (the
        same learned change: ``position`` and ``arm_to_configuration+chassis_to_location`` both put the panel at the
        wall) are alternatives, not a disagreement: the one the demonstrations used most often is chosen. A behaviour
        learned with several outcomes from a state (``position`` put the panel at the wall, and once lost it on the
        way: a recovery demonstration) is compared by its main outcome, the one seen most often."""
        behaviours: set[str] = set()
        transitions: list[Transition] = []
        for sid in candidates:
            robot = self._robot_from.get(sid, [])
            if not robot:
                behaviours.add(WAIT)
            for t in robot:
                behaviours.add(t.behaviour or WAIT)
                transitions.append(t)
        if len(behaviours) == 1 and WAIT not in behaviours:
            return behaviours.pop(), [t.id for t in transitions]
        if transitions and WAIT not in behaviours and len(self._main_effects(transitions)) <= 1:
            count: dict[str, int] = {}
            for t in transitions:
                count[t.behaviour or WAIT] = count.get(t.behaviour or WAIT, 0) + max(1, len(t.seen))
            chosen = min(count, key=lambda b: (-count[b], b))
            return chosen, [t.id for t in transitions if t.behaviour == chosen]
        return WAIT, [t.id for t in transitions] if len(behaviours) > 1 else []
