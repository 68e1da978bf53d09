"""Why a learned state does not match an observation: the plain depth-first search of the matching rule.

:class:`executive.matching.StaticMatcher` decides every state exactly (:mod:`executive.matching_index`,
:mod:`executive.matching_search`); a rejected state's reason is written here, when first read, by the rule's own
search — entities bound in the search order (rule 4), candidates in sorted id order, unbound last — as the text of
its deepest failure. Should that search not finish within :data:`EXPLAIN_BUDGET` steps, the index that rejected the
state says why instead.

The search breaks symmetries without changing what it reports. It skips a subtree when a symmetry of the problem
maps it onto a subtree searched earlier: between two interchangeable observed entities (same type, category and
labelled neighbours), the second is not tried where the first, unused, was; between two interchangeable learned
entities u before v in the search order, v's image must come after u's (unbound counting as last). Such a skipped
subtree holds no binding (its image, earlier, held none, or the search would have stopped there), and every failure
in it has an image of the same depth earlier, so the first deepest failure, whose text is the reason, is that of
the search without symmetry breaking.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from executive.matching_index import EntityIndex, ObservedCounts, ObservedEntities, StateIndex
from executive.matching_prepare import NO_LABELS, CompiledState, Label, Scene
from executive.world import Category

EXPLAIN_BUDGET = 200_000
"""Search steps spent on explaining one state the index rejected, before the index's own reason is given instead."""


class StepsExceeded(Exception):
    """The explaining search ran out of its budget of steps."""


@dataclass(frozen=True)
class Explainer:
    """How to write the reason of a state without a binding on one observation: the plain search's deepest
    failure, or, if that search takes too long, what the index saw."""

    states: Sequence[CompiledState]
    """The model's states, compiled, in the model's order."""
    position: Mapping[str, int]
    """State -> its place in ``states`` (its bit in the indexes)."""
    state_index: StateIndex
    entity_index: EntityIndex
    scene: Scene
    counts: ObservedCounts
    entities: ObservedEntities
    masks: Mapping[str, Mapping[str, int]]
    """Observed entity -> learned entity -> the states where it may be bound to it (empty: the entity index was not
    consulted)."""

    def __call__(self, state_id: str) -> str:
        i = self.position[state_id]
        cs = self.states[i]
        try:
            binding, reason = first_binding(cs, self.scene, EXPLAIN_BUDGET)
        except StepsExceeded:
            return (self.state_index.reason(i, self.counts) or self.entity_index.reason(i, self.entities, self.masks)
                    or f"no binding satisfies the rule (exhaustive search; the explanation stopped after "
                       f"{EXPLAIN_BUDGET} steps)")
        assert binding is None, f"the matcher found no binding of {cs.id}, the explaining search did"
        return reason()


def first_binding(cs: CompiledState, scene: Scene,
                  budget: int | None = None) -> tuple[dict[str, str] | None, Callable[[], str]]:
    """The first binding of ``cs`` to ``scene`` in the search order (rule 4), or None and why (the deepest failure).
    ``budget``: raise :class:`StepsExceeded` after that many steps (only when explaining)."""
    by_type, obs_labels, neighbours, categories = scene.by_type, scene.labels, scene.neighbours, scene.categories
    obs_types, twin_class = scene.types, scene.twin_class
    # Rule 1: of each type, as many learned entities must be bound as there are observed entities that must be
    # the model's (all, less the background ones that may be the scene's extra instances).
    slack = {t: max(0, n - scene.seen_counts.get(t, 0)) for t, n in cs.count_by_type.items()}
    binding: dict[str, str] = {}
    used: set[str] = set()
    unbound: Counter[str] = Counter()
    order = cs.entities
    best: list[object] = [-1, ""]  # deepest failure: (depth, reason)

    def fail(depth: int, reason: Callable[[], str]) -> None:
        # Reasons are formatted only for the deepest failure: the search rejects many candidates.
        if depth > best[0]:  # type: ignore[operator]
            best[0], best[1] = depth, reason

    inverse: dict[str, str] = {}  # observed -> learned, for the bound ones

    def consistent(u: str, o: str, depth: int) -> bool:
        # Rule 3 (pruning): a non-static observed entity cannot have more observed neighbours than the
        # learned one has neighbours in the state.
        o_neighbours = neighbours.get(o, ())
        if categories[o] is not Category.STATIC and len(o_neighbours) > cs.degree.get(u, 0):
            extra = sorted(o_neighbours)
            fail(depth, lambda: f"{o} (as {u}) is observed with {', '.join(extra)}: more than the state can explain "
                        f"({u} has {cs.degree.get(u, 0)} neighbour(s) there)")
            return False
        # Algorithm 2 against the bound entities. Only related pairs can disagree: the observed neighbours
        # of o must be related so in the state, and the state's perceptible relations of u must be observed.
        for p in sorted(o_neighbours):  # sorted: the reason found does not hang on set order
            v = inverse.get(p)
            if v is None:
                continue
            seen = obs_labels[(o, p)]
            allowed = cs.labels.get((u, v), NO_LABELS)
            if not seen <= allowed:
                fail(depth, lambda: f"observed {describe(seen - allowed, o, p)} is not in the state "
                            f"(binding {u}->{o}, {v}->{p})")
                return False
        for v in sorted(cs.required_neighbours.get(u, ())):
            p = binding.get(v)
            if p is None:
                continue
            required = cs.required[(u, v)]
            seen = obs_labels.get((o, p), NO_LABELS)
            if not required <= seen:
                fail(depth, lambda: f"{describe(required - seen, u, v)} expected but not observed "
                            f"(binding {u}->{o}, {v}->{p})")
                return False
        return True

    def explained(depth: int) -> bool:
        for u, o in binding.items():
            if categories[o] is Category.STATIC:
                continue
            loose = [p for p in neighbours.get(o, ()) if p not in used]
            if loose:
                fail(depth, lambda: f"observed relation between {o} (as {u}) and {', '.join(sorted(loose))} is not "
                            "explained by the state (the state does not explain it)")
                return False
        return True

    def loose_neighbour(o: str, k: int) -> bool:
        """Rule 3, early: o (just bound, not static) touches an unbound entity of a type already done."""
        for x in sorted(neighbours.get(o, ())):
            if x not in used and cs.done_at.get(obs_types[x], -1) < k:
                fail(k, lambda: f"observed relation between {o} and {x} is not explained by the state "
                                f"(the state does not explain it)")
                return True
        return False

    def type_done_loose(t: str, k: int) -> bool:
        """Rule 3, early: once every learned entity of type t is placed, its unbound observed entities must
        not touch a bound agent or movable."""
        for x in by_type.get(t, ()):
            if x in used:
                continue
            for p in sorted(neighbours.get(x, ())):
                if p in used and categories[p] is not Category.STATIC:
                    as_u = inverse[p]
                    fail(k, lambda: f"observed relation between {p} (as {as_u}) and {x} is not "
                                    "explained by the state (the state does not explain it)")
                    return True
        return False

    def after_twin(u: str, o: str | None) -> bool:
        """Learned symmetry: u's image (None: unbound, last) comes after that of its interchangeable
        predecessor in the search order."""
        twin = cs.twin_before.get(u)
        if twin is None:
            return True
        prev = binding.get(twin)
        if prev is None:  # the twin is unbound: so must u be
            return o is None
        return o is None or o > prev

    steps = [0]

    def search(k: int) -> bool:
        steps[0] += 1
        if budget is not None and steps[0] > budget:
            raise StepsExceeded
        if k == len(order):
            return explained(k)
        u = order[k]
        t = cs.types[u]
        last_of_type = cs.done_at[t] == k
        tried: set[int] = set()  # twin classes of the unused candidates tried at this node
        for o in by_type.get(t, ()):
            if o in used:
                continue
            twin = twin_class[o]
            if twin in tried:
                continue
            tried.add(twin)
            if not consistent(u, o, k):
                continue
            binding[u] = o
            inverse[o] = u
            used.add(o)
            ok = not (categories[o] is not Category.STATIC and loose_neighbour(o, k))
            ok = ok and not (last_of_type and type_done_loose(t, k))
            if ok and after_twin(u, o) and search(k + 1):
                return True
            del binding[u]
            del inverse[o]
            used.discard(o)
        if unbound[t] < slack.get(t, 0):
            unbound[t] += 1
            if not (last_of_type and type_done_loose(t, k)) and after_twin(u, None) and search(k + 1):
                return True
            unbound[t] -= 1
        elif not by_type.get(t):
            fail(k, lambda: f"no observed entity of type {t!r} for {u}")
        return False

    if search(0):
        return dict(binding), lambda: ""
    reason = best[1]
    return None, (reason if callable(reason) else lambda: "no binding")  # type: ignore[return-value]


def describe(labels: Iterable[Label], u: str, v: str) -> str:
    """The relations these labels of the ordered pair (u, v) stand for, as text."""
    parts = []
    for rtype, d in sorted(labels):
        parts.append(f"{rtype}({u}, {v})" if d in (0, 2) else f"{rtype}({v}, {u})")
    return ", ".join(parts)
