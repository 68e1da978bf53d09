"""Sound pre-filters for static matching: which learned states an observation can possibly match
(:class:`StateIndex`, on counts of typed relations), and which learned entity each observed entity can be bound to,
in every state at once (:class:`EntityIndex`, on how each entity is related to the others).

:class:`executive.matching.StaticMatcher` asks of every state whether some *binding* (learned entities mapped one
to one, type-preserving, to observed ones) satisfies the matching rule (see :mod:`executive.matching`):

- R1 (as many as can be seen): of each type T, at least min(n_T, seen_T) learned entities are bound, where n_T is
  the state's count of T and seen_T the observed entities of T that must be the model's;
- R2 (Algorithm 2): for bound u -> o and v -> p, the observed labels of (o, p) are among the state's labels of
  (u, v), and the state's perceptible labels of (u, v) are all observed on (o, p);
- R3 (nothing unexplained): every observed neighbour of a bound non-static entity is bound.

The index compares counts of *label classes*: a class is (relation, direction, type of u, type of v) for an ordered
pair (u, v) carrying that label. Two invariants follow from the rule, so a state failing either has no binding:

**I1 (what must be explained is in the state).** Let F be the observed entities every binding binds: all of type
T when seen_T = #observed_T <= n_T (then R1 binds at least #observed_T of them, which is all), closed under R3
(the observed neighbours of a non-static member of F). A binding is injective, so it maps the ordered pairs of F
one to one onto ordered learned pairs of the same types, and R2 puts each observed label of such a pair among the
learned pair's labels: for every class, #F-pairs carrying it <= #state pairs carrying it. Also #F_T <= n_T.

**I2 (what must be seen is observed).** Let M be the learned entities every binding binds: all of type T when
n_T <= seen_T (R1 binds min(n_T, seen_T) = n_T). R2 requires each perceptible label of an M-pair on the pair of
their images, which are distinct observed pairs of the same types: for every class over types of M, #M-pairs
required to carry it <= #observed pairs carrying it.

Both sides are counts, so the test is a few integer comparisons per class, done for all states at once on bit
masks (Python ints, bit i for state i): ``at_least[c][n]`` holds the states with at least n pairs of class c,
``at_most[c][m]`` those requiring at most m. States are grouped by their type counts n_T (F and M depend on them);
each group is screened on the observation's counts for that group.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from executive.world import Category

LabelClass = tuple[str, int, str, str]
"""(relation type, direction as in a pair label, type of the pair's first entity, type of its second)."""

Labels = Mapping[tuple[str, str], Iterable[tuple[str, int]]]
"""Ordered entity pair -> its labels (relation type, direction)."""


def class_counts(labels: Labels, types: Mapping[str, str], among: Iterable[str] | None = None) -> Counter[LabelClass]:
    """How many ordered pairs (both in ``among``, default all) carry each label class."""
    inside = None if among is None else set(among)
    out: Counter[LabelClass] = Counter()
    for (a, b), labs in labels.items():
        if inside is not None and (a not in inside or b not in inside):
            continue
        for rtype, d in labs:
            out[(rtype, d, types[a], types[b])] += 1
    return out


@dataclass(frozen=True)
class IndexedState:
    """What the index keeps of one state."""

    count_by_type: Mapping[str, int]
    labels: Mapping[LabelClass, int]
    """Ordered learned pairs carrying each class (every label, perceptible or not)."""
    required: Mapping[LabelClass, int]
    """Ordered learned pairs required to carry each class (the perceptible labels)."""


@dataclass(frozen=True)
class ObservedCounts:
    """The observation as the index needs it (entities of the model's types only)."""

    types: Mapping[str, str]
    categories: Mapping[str, Category]
    labels: Labels
    neighbours: Mapping[str, Iterable[str]]
    seen_counts: Mapping[str, int]
    classes: Sequence[tuple[tuple[str, str], LabelClass]]
    """Each label of each ordered pair in ``labels``, as its class."""


def _masks_at_least(values: Sequence[int]) -> list[int]:
    """[n] -> bit mask of the i with values[i] >= n, for n = 0 .. max."""
    top = max(values, default=0)
    out = [0] * (top + 1)
    for i, v in enumerate(values):
        for n in range(v + 1):
            out[n] |= 1 << i
    return out


def _masks_at_most(values: Sequence[int]) -> list[int]:
    """[m] -> bit mask of the i with values[i] <= m, for m = 0 .. max (every i beyond)."""
    top = max(values, default=0)
    out = [0] * (top + 1)
    for i, v in enumerate(values):
        for m in range(v, top + 1):
            out[m] |= 1 << i
    return out


class StateIndex:
    """Invariants I1 and I2 for every state of a model, screened on one observation at a time."""

    def __init__(self, states: Sequence[IndexedState]) -> None:
        # Plain dicts: the index lives as long as the matcher, and the collector walks what it keeps.
        self.states = [IndexedState(dict(s.count_by_type), dict(s.labels), dict(s.required))
                       for s in states]
        self._all = (1 << len(self.states)) - 1
        groups: dict[tuple[tuple[str, int], ...], int] = {}
        for i, s in enumerate(self.states):
            key = tuple(sorted((t, n) for t, n in s.count_by_type.items() if n))
            groups[key] = groups.get(key, 0) | (1 << i)
        self._groups = [(dict(key), mask) for key, mask in groups.items()]
        classes = {c for s in self.states for c in s.labels}
        self._at_least = {c: _masks_at_least([s.labels.get(c, 0) for s in self.states]) for c in classes}
        required = {c for s in self.states for c in s.required}
        by_pair: dict[tuple[str, str], list[tuple[LabelClass, list[int]]]] = {}
        for c in sorted(required):
            at_most = _masks_at_most([s.required.get(c, 0) for s in self.states])
            by_pair.setdefault((c[2], c[3]), []).append((c, at_most))
        self._at_most = list(by_pair.items())
        """Per pair of types, its classes some state must see: (class, [m] -> the states requiring at most m pairs of
        it)."""
        types = {t for s in self.states for t in s.count_by_type}
        self._of_type = {t: _masks_at_least([s.count_by_type.get(t, 0) for s in self.states]) for t in types}
        """Per type: [n] -> the states with at least n entities of it."""

    def candidates(self, obs: ObservedCounts) -> int:
        """Bit mask of the states that satisfy I1 and I2 on ``obs`` (the others match no binding)."""
        in_view = Counter(obs.types.values())
        seen = obs.seen_counts
        # I1. F depends on a state's counts only through the types it binds whole: groups alike share it, and the
        # states it allows.
        all_seen = [(t, n) for t, n in in_view.items() if seen.get(t, 0) == n]  # all must be the model's
        by_whole: dict[frozenset[str], int] = {}
        survivors = 0
        for counts, mask in self._groups:
            whole = frozenset(t for t, n in all_seen if n <= counts.get(t, 0))
            allowed = by_whole.get(whole)
            if allowed is None:
                allowed = by_whole[whole] = self._explained(obs, whole)
            survivors |= mask & allowed
        # I2, per pair of types: the states requiring at most what is observed of each class over them, among those
        # where every binding binds all the state's entities of both types (it has some of each, and no more than
        # must be seen).
        observed_all = Counter(c for _pair, c in obs.classes)
        everything = self._all
        loose: dict[str, int] = {}  # type -> the states where I2 does not apply to it
        for both, classes in self._at_most:
            bound = everything
            for c, at_most in classes:
                m = observed_all.get(c, 0)
                if m < len(at_most):
                    bound &= at_most[m]
            if bound == everything:
                continue
            for t in both:
                if t not in loose:
                    levels = self._of_type.get(t, [everything])
                    over = seen.get(t, 0) + 1
                    loose[t] = (everything ^ levels[1] if len(levels) > 1 else everything) | (
                        levels[over] if over < len(levels) else 0)
            survivors &= bound | loose[both[0]] | loose[both[1]]
        return survivors

    def _explained(self, obs: ObservedCounts, whole: Iterable[str]) -> int:
        """The states that F of the ``whole`` types allows by I1: with at least as many entities of each type, and
        at least as many pairs of each class, as F has."""
        forced = self._forced_from(obs, whole)
        forced_types: dict[str, int] = {}
        for o in forced:
            forced_types[obs.types[o]] = forced_types.get(obs.types[o], 0) + 1
        allowed = self._all
        for t, n in forced_types.items():
            levels = self._of_type.get(t)
            allowed &= levels[n] if levels is not None and n < len(levels) else 0
        for c, n in Counter(c for (a, b), c in obs.classes if a in forced and b in forced).items():
            at_least = self._at_least.get(c)
            allowed &= at_least[n] if at_least is not None and n < len(at_least) else 0
            if not allowed:
                break
        return allowed

    @staticmethod
    def forced(obs: ObservedCounts, counts: Mapping[str, int]) -> set[str]:
        """F for a state with these type counts: the observed entities every binding binds (I1)."""
        observed = Counter(obs.types.values())
        whole = {t for t, n in observed.items() if obs.seen_counts.get(t, 0) == n <= counts.get(t, 0)}
        return StateIndex._forced_from(obs, whole)

    @staticmethod
    def _forced_from(obs: ObservedCounts, whole: Iterable[str]) -> set[str]:
        """The observed entities of the ``whole`` types, closed under rule 3."""
        inside = set(whole)
        front = [o for o, t in obs.types.items() if t in inside]
        forced = set(front)
        while front:
            o = front.pop()
            if obs.categories[o] is Category.STATIC:
                continue
            for p in obs.neighbours.get(o, ()):
                if p not in forced:
                    forced.add(p)
                    front.append(p)
        return forced

    def reason(self, i: int, obs: ObservedCounts) -> str:
        """Which invariant state ``i`` fails on ``obs`` (for explanations; '' when it satisfies both)."""
        s = self.states[i]
        forced = self.forced(obs, s.count_by_type)
        for t, n in sorted(Counter(obs.types[o] for o in forced).items()):
            if n > s.count_by_type.get(t, 0):
                return (f"{n} observed {t!r} must be bound (in view, or related to a bound agent or movable), "
                        f"the state has {s.count_by_type.get(t, 0)}")
        for c, n in sorted(class_counts(obs.labels, obs.types, forced).items()):
            if n > s.labels.get(c, 0):
                return f"observed {n} {_class_text(c)}, the state has {s.labels.get(c, 0)}"
        must = {t for t, n in s.count_by_type.items() if n <= obs.seen_counts.get(t, 0)}
        observed_all = class_counts(obs.labels, obs.types)
        for c, m in sorted(s.required.items()):
            if c[2] in must and c[3] in must and m > observed_all.get(c, 0):
                return f"the state has {m} {_class_text(c)} to be seen, observed {observed_all.get(c, 0)}"
        return ""


def _class_text(c: LabelClass) -> str:
    rtype, d, a, b = c
    return f"{rtype}({a}, {b})" if d in (0, 2) else f"{rtype}({b}, {a})"


# ------------------------------------------------------------------------------------------ entity index

_NONE: frozenset[tuple[str, int]] = frozenset()

Feature = tuple[str, frozenset[tuple[str, int]]]
"""(type T', labels P): of a learned entity u, the entities v != u of type T' whose perceptible labels with u are
exactly P (P empty: none)."""


@dataclass(frozen=True)
class ObservedEntities:
    """The observation as the entity index needs it (entities of the model's types only)."""

    types: Mapping[str, str]
    categories: Mapping[str, Category]
    perceptible: Mapping[tuple[str, str], frozenset[tuple[str, int]]]
    """Ordered observed pair -> the perceptible labels seen on it (pairs with none are absent)."""
    neighbours: Mapping[str, Iterable[str]]
    seen_counts: Mapping[str, int]


class EntityIndex:
    """Which learned entity each observed entity can be bound to, in every state at once (bit i: state i).

    If o is bound to u, then (rule 2) every other bound observed p is bound to a distinct v != u of p's type whose
    perceptible labels with u are exactly those seen on (o, p) — required labels must be seen, and a seen label
    that is perceptible, being in the state, is required. So for every feature (T', P), u has at least as many such
    v as o has such p among the observed entities *known to be bound*: o's observed neighbours when o is not
    static (rule 3), and every observed entity of T' in a state where rule 1 binds them all (seen_T' = #observed
    of T' <= the state's count of T'). ``domains`` gives, per observed o and learned u of its type, the states where
    u passes for o; a state in which an observed entity that rule 1 binds passes for no learned entity has no
    binding. Entities of a learned state are named alike across states (they are the model's), which is what
    lets one bit mask per (u, feature, count) speak of every state.
    """

    def __init__(self, states: Sequence[tuple[Mapping[str, str], Mapping[tuple[str, str], frozenset[tuple[str, int]]]]]
                 ) -> None:
        """``states``: per state, its entities' types and the perceptible labels of its ordered pairs."""
        n = len(states)
        self._all = (1 << n) - 1
        exact: dict[str, dict[Feature, dict[int, int]]] = {}  # u -> feature -> count -> states with that count
        present: dict[str, int] = {}
        type_exact: dict[str, dict[int, int]] = {}
        self._types: dict[str, str] = {}
        for i, (types, required) in enumerate(states):
            bit = 1 << i
            n_of: dict[str, int] = {}
            for u, t in types.items():
                n_of[t] = n_of.get(t, 0) + 1
                present[u] = present.get(u, 0) | bit
                self._types[u] = t
            for t, c in n_of.items():
                row = type_exact.setdefault(t, {})
                row[c] = row.get(c, 0) | bit
            labelled: dict[str, dict[Feature, int]] = {u: {} for u in types}
            for (u, v), labs in required.items():
                if labs and u in types and v in types:
                    f = (types[v], labs)
                    labelled[u][f] = labelled[u].get(f, 0) + 1
            for u, feats in labelled.items():
                per_type = dict(n_of)
                per_type[types[u]] -= 1
                for (t, _labs), c in feats.items():
                    per_type[t] -= c
                counts = exact.setdefault(u, {})
                for f, c in list(feats.items()) + [((t, frozenset()), c) for t, c in per_type.items() if c]:
                    row = counts.setdefault(f, {})
                    row[c] = row.get(c, 0) | bit
        self._present = present
        self._at_least = {u: {f: _cumulative(row, present[u]) for f, row in feats.items()} for u, feats in exact.items()}
        self._type_at_least = {t: _cumulative(row, self._all) for t, row in type_exact.items()}
        self._by_type: dict[str, list[str]] = {}
        for u in sorted(present):
            self._by_type.setdefault(self._types[u], []).append(u)

    def _full(self, obs: ObservedEntities, by_type: Mapping[str, list[str]]) -> dict[str, int]:
        """Type -> the states in which rule 1 binds every observed entity of that type."""
        out = {}
        for t, members in by_type.items():
            if obs.seen_counts.get(t, 0) == len(members):
                levels = self._type_at_least.get(t, [self._all])
                out[t] = levels[len(members)] if len(members) < len(levels) else 0
        return out

    @staticmethod
    def _features(obs: ObservedEntities, o: str, related: Iterable[tuple[str, frozenset[tuple[str, int]]]],
                  by_type: Mapping[str, list[str]], full: Mapping[str, int]) -> list[tuple[Feature, int, int, int]]:
        """o's features: (feature, count among all observed of T', count among o's neighbours, states where the
        first count applies). ``related``: o's observed entities with perceptible labels, and those labels."""
        types = obs.types
        every: dict[Feature, int] = {}
        for p, labs in related:
            f = (types[p], labs)
            every[f] = every.get(f, 0) + 1
        near: dict[Feature, int] = {}
        if obs.categories[o] is not Category.STATIC:
            for p in obs.neighbours.get(o, ()):
                f = (types[p], obs.perceptible.get((o, p), _NONE))
                near[f] = near.get(f, 0) + 1
        out = []
        for t, where in full.items():
            unrelated = len(by_type[t]) - (1 if types[o] == t else 0)
            for f, c in every.items():
                if f[0] == t:
                    unrelated -= c
                    out.append((f, c, near.get(f, 0), where))
            if unrelated:
                f = (t, _NONE)
                out.append((f, unrelated, near.get(f, 0), where))
        for f, c in near.items():
            if f[0] not in full:
                out.append((f, c, c, 0))
        return out

    def domains(self, obs: ObservedEntities) -> tuple[int, dict[str, dict[str, int]]]:
        """(the states that may match, {observed o: {learned u: the states where u passes for o}})."""
        everything = self._all
        by_type: dict[str, list[str]] = {}
        for o in sorted(obs.types):
            by_type.setdefault(obs.types[o], []).append(o)
        full = self._full(obs, by_type)
        related: dict[str, list[tuple[str, frozenset[tuple[str, int]]]]] = {}
        for (o, p), labs in obs.perceptible.items():
            related.setdefault(o, []).append((p, labs))
        survivors = everything
        out: dict[str, dict[str, int]] = {}
        for o, t in obs.types.items():
            feats = self._features(obs, o, related.get(o, ()), by_type, full)
            row: dict[str, int] = {}
            passes = 0
            for u in self._by_type.get(t, ()):
                at_least = self._at_least.get(u, {})
                m = self._present[u]
                none = [m]  # a feature u never has: a count of 0 in every state
                for f, c_all, c_near, where in feats:
                    levels = at_least.get(f, none)
                    near = levels[c_near] if c_near < len(levels) else 0
                    if where and c_all != c_near:
                        some = levels[c_all] if c_all < len(levels) else 0
                        m &= (some & where) | (near & (everything ^ where))
                    else:
                        m &= near
                    if not m:
                        break
                row[u] = m
                passes |= m
            out[o] = row
            if t in full:
                survivors &= (everything ^ full[t]) | passes
        return survivors, out

    def reason(self, i: int, obs: ObservedEntities, masks: Mapping[str, Mapping[str, int]]) -> str:
        """Why state ``i`` has no binding by this index ('' if it passes)."""
        by_type: dict[str, list[str]] = {}
        for o in sorted(obs.types):
            by_type.setdefault(obs.types[o], []).append(o)
        full = self._full(obs, by_type)
        for o in sorted(obs.types):
            t = obs.types[o]
            if full.get(t, 0) >> i & 1 and not any(m >> i & 1 for m in masks.get(o, {}).values()):
                return (f"{o} must be bound (every observed {t!r} is), and no {t!r} of the state is related to the "
                        f"others as {o} is (counting relations by type)")
        return ""


def _cumulative(exact: Mapping[int, int], base: int) -> list[int]:
    """{count: states with exactly that count} -> [c]: states with at least c, c = 0 .. max (0: ``base``)."""
    top = max(exact, default=0)
    out = [0] * (top + 1)
    acc = 0
    for c in range(top, 0, -1):
        acc |= exact.get(c, 0)
        out[c] = acc
    out[0] = base
    return out
