"""A sound pre-filter for static matching: which learned states an observation can possibly match.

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
    labels: Counter[LabelClass]
    """Ordered learned pairs carrying each class (every label, perceptible or not)."""
    required: Counter[LabelClass]
    """Ordered learned pairs required to carry each class (the perceptible labels)."""


@dataclass(frozen=True)
class ObservedCounts:
    """The observation as the index needs it (entities of the model's types only)."""

    types: Mapping[str, str]
    categories: Mapping[str, Category]
    labels: Labels
    neighbours: Mapping[str, Iterable[str]]
    seen_counts: Mapping[str, int]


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
        self.states = list(states)
        self._all = (1 << len(self.states)) - 1
        groups: dict[tuple[tuple[str, int], ...], int] = {}
        for i, s in enumerate(self.states):
            key = tuple(sorted((t, n) for t, n in s.count_by_type.items() if n))
            groups[key] = groups.get(key, 0) | (1 << i)
        self._groups = [(dict(key), mask) for key, mask in groups.items()]
        classes = {c for s in self.states for c in s.labels}
        self._at_least = {c: _masks_at_least([s.labels.get(c, 0) for s in self.states]) for c in classes}
        required = {c for s in self.states for c in s.required}
        self._at_most = {c: _masks_at_most([s.required.get(c, 0) for s in self.states]) for c in required}

    def candidates(self, obs: ObservedCounts) -> int:
        """Bit mask of the states that satisfy I1 and I2 on ``obs`` (the others match no binding)."""
        observed_all: Counter[LabelClass] | None = None
        survivors = 0
        for counts, mask in self._groups:
            forced = self.forced(obs, counts)
            if any(n > counts.get(t, 0) for t, n in Counter(obs.types[o] for o in forced).items()):
                continue
            for c, n in class_counts(obs.labels, obs.types, forced).items():
                at_least = self._at_least.get(c)
                mask &= at_least[n] if at_least is not None and n < len(at_least) else 0
                if not mask:
                    break
            if not mask:
                continue
            if observed_all is None:
                observed_all = class_counts(obs.labels, obs.types)
            must = {t for t, n in counts.items() if n <= obs.seen_counts.get(t, 0)}
            for c, at_most in self._at_most.items():
                if c[2] in must and c[3] in must:
                    m = observed_all.get(c, 0)
                    if m < len(at_most):
                        mask &= at_most[m]
            survivors |= mask
        return survivors

    @staticmethod
    def forced(obs: ObservedCounts, counts: Mapping[str, int]) -> set[str]:
        """F for a state with these type counts: the observed entities every binding binds (I1)."""
        observed = Counter(obs.types.values())
        front = [o for o, t in obs.types.items() if obs.seen_counts.get(t, 0) == observed[t] <= counts.get(t, 0)]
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
