"""The matching rule of :mod:`executive.matching`, written plainly: a reference to check the matcher against.

Every state is tried (no index); the binding search is exhaustive backtracking over the rule's order (the search
order of :func:`executive.matching.search_order`, candidates in sorted id order, "unbound" last), checking
Algorithm 2 against the entities bound so far, the unbound count of rule 1, and rule 3 once nothing can bind a
loose neighbour any more. No symmetry breaking, no propagation, no step budget: slow, and obviously the rule.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping

from executive.esec import ESECModel
from executive.matching import Observation, search_order
from executive.observability import Observability
from executive.world import Category, RelationKind

Label = tuple[str, int]
Labels = dict[tuple[str, str], set[Label]]


def pair_labels(relations: object, kinds: Mapping[str, RelationKind]) -> Labels:
    """Ordered pair -> labels: (type, 0) u holds v, (type, 1) v holds u, (type, 2) spatial (both ways)."""
    out: Labels = {}
    for rtype, a, b in relations:  # type: ignore[attr-defined]
        if kinds.get(rtype) is RelationKind.KINEMATIC:
            out.setdefault((a, b), set()).add((rtype, 0))
            out.setdefault((b, a), set()).add((rtype, 1))
        else:
            out.setdefault((a, b), set()).add((rtype, 2))
            out.setdefault((b, a), set()).add((rtype, 2))
    return out


def reference_match(model: ESECModel, observability: Observability, obs: Observation) -> dict[str, dict[str, str] | None]:
    """State -> the first binding that satisfies the rule, or None."""
    vocab = model.vocabulary
    kinds = vocab.relation_kinds
    model_types = model.entity_types()
    categories = {e.id: e.category for e in vocab.entities.values()}
    view = sorted(e for e in obs.graph.entities if obs.types[e] in model_types)
    seen_labels = pair_labels([r for r in obs.graph.relations if r[1] in view and r[2] in view], kinds)
    neighbours: dict[str, set[str]] = {e: set() for e in view}
    for a, b in seen_labels:
        neighbours[a].add(b)
    # Rule 1's observed count: the foreground (agents and the non-static entities connected to them) is the
    # model's; of the background, as many as the scene has beyond the model may be other instances.
    front = {e for e in view if obs.categories[e] is Category.AGENT}
    grown = True
    while grown:
        more = {p for e in front for p in neighbours[e] if obs.categories[p] is not Category.STATIC} - front
        grown = bool(more)
        front |= more
    model_counts = Counter(e.type for e in vocab.entities.values())
    seen_count: Counter[str] = Counter()
    for t in {obs.types[e] for e in view}:
        members = [e for e in view if obs.types[e] == t]
        extra = max(0, obs.population.get(t, 0) - model_counts[t])
        seen_count[t] = len(members) - min(extra, sum(1 for e in members if e not in front))
    agents = {e for e, c in categories.items() if c is Category.AGENT}
    out: dict[str, dict[str, str] | None] = {}
    for sid, state in model.states.items():
        types = {e: vocab.type_of(e) for e in sorted(state.graph.entities | agents)}
        labels = pair_labels(state.graph.relations, kinds)
        required = {
            pair: {(r, d) for r, d in labs
                   if observability.perceptible(r, *((types[pair[0]], types[pair[1]]) if d in (0, 2)
                                                     else (types[pair[1]], types[pair[0]])))}
            for pair, labs in labels.items()}
        order = search_order(types, labels, categories)
        slack = {t: max(0, n - seen_count[t]) for t, n in Counter(types.values()).items()}
        out[sid] = _first_binding(order, types, labels, required, slack, view, obs, seen_labels, neighbours)
    return out


def _first_binding(order: list[str], types: Mapping[str, str], labels: Labels, required: Labels,
                   slack: Mapping[str, int], view: list[str], obs: Observation, seen_labels: Labels,
                   neighbours: Mapping[str, set[str]]) -> dict[str, str] | None:
    binding: dict[str, str] = {}

    def fits(u: str, o: str) -> bool:
        """Algorithm 2 between u -> o and every entity bound so far."""
        for v, p in binding.items():
            for a, b, x, y in ((u, v, o, p), (v, u, p, o)):
                seen = seen_labels.get((x, y), set())
                if not seen <= labels.get((a, b), set()) or not required.get((a, b), set()) <= seen:
                    return False
        return True

    def nothing_unexplained(k: int) -> bool:
        """Rule 3 for what can no longer change: a bound non-static entity's neighbour that is unbound, and of a
        type no later position can bind, stays unexplained."""
        later = {types[u] for u in order[k:]}
        used = set(binding.values())
        return all(p in used or obs.types[p] in later
                   for o in used if obs.categories[o] is not Category.STATIC for p in neighbours[o])

    def search(k: int) -> bool:
        if k == len(order):
            return nothing_unexplained(k)
        u = order[k]
        t = types[u]
        for o in view:
            if obs.types[o] == t and o not in binding.values() and fits(u, o):
                binding[u] = o
                if nothing_unexplained(k + 1) and search(k + 1):
                    return True
                del binding[u]
        unbound = sum(1 for v in order[:k] if types[v] == t and v not in binding)
        return unbound < slack[t] and nothing_unexplained(k + 1) and search(k + 1)

    return dict(binding) if search(0) else None
