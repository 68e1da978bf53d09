"""The matching rule of :mod:`executive.matching`, written plainly: a reference to check the matcher against.

Every state is tried (no index); the binding search is exhaustive backtracking over the rule's order (the search
order of :func:`executive.matching_prepare.search_order`, candidates in sorted id order, "unbound" last), checking
Algorithm 2 against the entities bound so far, the unbound count of rule 1, and rule 3 once nothing can bind a
loose neighbour any more. No symmetry breaking, no propagation, no step budget: slow, and obviously the rule.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping

from executive.esec import ESECModel
from executive.matching_prepare import search_order
from executive.observability import Observability
from executive.observation import Observation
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


def required_labels(labels: Labels, types: Mapping[str, str], observability: Observability) -> Labels:
    """Of each learned pair's labels, those the robot can perceive: Algorithm 2 requires them to be seen."""
    return {
        pair: {(r, d) for r, d in labs
               if observability.perceptible(r, *((types[pair[0]], types[pair[1]]) if d in (0, 2)
                                                 else (types[pair[1]], types[pair[0]])))}
        for pair, labs in labels.items()}


def labels_agree(u: str, v: str, o: str, p: str, labels: Labels, required: Labels, seen_labels: Labels) -> bool:
    """Algorithm 2 for learned u, v bound to observed o, p, both ways: what is seen between o and p was learned
    between u and v, and what must be seen between u and v is."""
    for a, b, x, y in ((u, v, o, p), (v, u, p, o)):
        seen = seen_labels.get((x, y), set())
        if not seen <= labels.get((a, b), set()) or not required.get((a, b), set()) <= seen:
            return False
    return True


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
        required = required_labels(labels, types, observability)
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
        return all(labels_agree(u, v, o, p, labels, required, seen_labels) for v, p in binding.items())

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


def plain_scan(model: ESECModel, observability: Observability, obs: Observation) -> dict[str, dict[str, str] | None]:
    """The baseline of the bench: Algorithm 2 over every state, with an exhaustive typed binding searched from the
    observation's side (each observed entity, in sorted order, bound to a learned entity of its type, or left
    unbound where rule 1 allows), checking Algorithm 2 on every observed pair as soon as both are decided and rule 3
    as soon as an unbound entity meets a bound agent or movable. State -> some binding that satisfies the rule (not
    necessarily the first in the rule's order), or None. The same candidates as :func:`reference_match`, sooner on
    large views."""
    scene = _PlainScene(model, obs)
    out: dict[str, dict[str, str] | None] = {}
    for sid in model.states:
        state = _PlainState(model, observability, sid, scene)
        choices = {o: state.learned.get(obs.types[o], []) for o in scene.view}
        out[sid] = _plain_binding(scene, obs, state, choices, set())
    return out


def satisfies_rule(model: ESECModel, observability: Observability, obs: Observation, state_id: str,
                   binding: Mapping[str, str]) -> bool:
    """Whether ``binding`` (learned -> observed) satisfies the rule for the state on ``obs``: the plain scan with
    each observed entity's choice fixed by the binding."""
    scene = _PlainScene(model, obs)
    state = _PlainState(model, observability, state_id, scene)
    inverse = {o: u for u, o in binding.items()}
    if (len(inverse) != len(binding) or not set(inverse) <= set(scene.view)
            or any(state.types.get(u) != obs.types[o] for u, o in binding.items())):
        return False
    choices = {o: [inverse[o]] if o in inverse else [] for o in scene.view}
    return _plain_binding(scene, obs, state, choices, set(inverse)) is not None


class _PlainScene:
    def __init__(self, model: ESECModel, obs: Observation) -> None:
        vocab = model.vocabulary
        model_types = model.entity_types()
        self.view = sorted(e for e in obs.graph.entities if obs.types[e] in model_types)
        self.seen_labels = pair_labels([r for r in obs.graph.relations if r[1] in self.view and r[2] in self.view],
                                       vocab.relation_kinds)
        self.neighbours: dict[str, set[str]] = {e: set() for e in self.view}
        for a, b in self.seen_labels:
            self.neighbours[a].add(b)
        front = {e for e in self.view if obs.categories[e] is Category.AGENT}
        grown = True
        while grown:
            more = {p for e in front for p in self.neighbours[e] if obs.categories[p] is not Category.STATIC} - front
            grown = bool(more)
            front |= more
        model_counts = Counter(e.type for e in vocab.entities.values())
        self.in_view = Counter(obs.types[e] for e in self.view)
        self.seen_count: Counter[str] = Counter()
        for t in self.in_view:
            extra = max(0, obs.population.get(t, 0) - model_counts[t])
            background = sum(1 for e in self.view if obs.types[e] == t and e not in front)
            self.seen_count[t] = self.in_view[t] - min(extra, background)


class _PlainState:
    def __init__(self, model: ESECModel, observability: Observability, state_id: str, scene: _PlainScene) -> None:
        vocab = model.vocabulary
        graph = model.states[state_id].graph
        agents = {e.id for e in vocab.entities.values() if e.category is Category.AGENT}
        self.types = {e: vocab.type_of(e) for e in sorted(graph.entities | agents)}
        types = self.types
        self.labels = pair_labels(graph.relations, vocab.relation_kinds)
        self.required = required_labels(self.labels, types, observability)
        n_of = Counter(types.values())
        # Rule 1 from the observation's side: of type T, at least min(n_T, seen_T) observed entities are bound.
        self.may_skip = {t: scene.in_view[t] - min(n_of[t], scene.seen_count[t]) for t in scene.in_view}
        self.learned = {t: sorted(e for e in types if types[e] == t) for t in n_of}


def _plain_binding(scene: _PlainScene, obs: Observation, state: _PlainState, choices: Mapping[str, list[str]],
                   keep: set[str]) -> dict[str, str] | None:
    """Some binding, each observed entity taking one of its ``choices`` or none (not those in ``keep``)."""
    view, neighbours, seen_labels = scene.view, scene.neighbours, scene.seen_labels
    labels, required = state.labels, state.required
    image: dict[str, str] = {}  # observed -> learned
    skipped: Counter[str] = Counter()
    decided: list[str] = []
    unbound: set[str] = set()

    def fits(o: str, u: str) -> bool:
        for p in decided:
            if p in unbound:
                if o in neighbours[p] and obs.categories[o] is not Category.STATIC:
                    return False
                continue
            if not labels_agree(u, image[p], o, p, labels, required, seen_labels):
                return False
        return True

    def may_leave(o: str) -> bool:
        return all(not (o in neighbours[p] and p not in unbound and obs.categories[p] is not Category.STATIC)
                   for p in decided)

    def search(k: int) -> bool:
        if k == len(view):
            return True
        o = view[k]
        t = obs.types[o]
        used = set(image.values())
        for u in choices[o]:
            if u not in used and fits(o, u):
                image[o] = u
                decided.append(o)
                if search(k + 1):
                    return True
                decided.pop()
                del image[o]
        if o not in keep and skipped[t] < state.may_skip.get(t, 0) and may_leave(o):
            skipped[t] += 1
            unbound.add(o)
            decided.append(o)
            if search(k + 1):
                return True
            decided.pop()
            unbound.discard(o)
            skipped[t] -= 1
        return False

    return {u: o for o, u in image.items()} if search(0) else None


def plain_dynamic_reason(model: ESECModel, observability: Observability, prev_obs: Observation,
                         prev_static: Mapping[str, object], state_id: str, binding: Mapping[str, str],
                         obs: Observation, first: frozenset[str] = frozenset()) -> tuple[str | None, str]:
    """Dynamic matching written plainly: why state ``state_id``, statically matched on ``obs`` under ``binding``,
    follows none of the previous observation's static matches ``prev_static`` (None: it follows one), and the one it
    follows (those in ``first`` tried first). Every previous match is tried in turn (the matcher only looks at those
    that lead to the state); Algorithm 2 on the previous observation is checked on pair labels; the learned change
    is the states' difference, its perceptible relations compared with the observed change under the binding."""
    kinds = model.vocabulary.relation_kinds
    types = {e.id: e.type for e in model.vocabulary.entities.values()}
    edges = {(t.source, t.target) for t in model.transitions}
    before_seen, now_seen = prev_obs.graph.entities, obs.graph.entities
    images = {o for o in binding.values() if o in now_seen}
    failures, unseen = [], []
    for pid in sorted(prev_static, key=lambda pid: pid not in first):
        if pid != state_id and (pid, state_id) not in edges:
            continue
        if not _fits(model, observability, pid, prev_obs, binding, kinds, types):
            failures.append(pid)
            continue
        learned = [r for r in model.difference(pid, state_id)
                   if observability.perceptible(r[0], types[r[1]], types[r[2]])]
        if any(binding.get(r[1]) not in images or binding.get(r[2]) not in images for r in learned):
            unseen.append(pid)
            continue
        predicted = {(r[0], binding[r[1]], binding[r[2]]) for r in model.states[pid].graph.relations
                     if r[1] in binding and r[2] in binding
                     and (binding[r[1]] not in before_seen or binding[r[2]] not in before_seen)
                     and observability.perceptible(r[0], types[r[1]], types[r[2]])}
        before = {r for r in prev_obs.graph.relations | predicted if r[1] in images and r[2] in images}
        after = {r for r in obs.graph.relations if r[1] in images and r[2] in images}
        if before ^ after == {(r[0], binding[r[1]], binding[r[2]]) for r in learned}:
            return None, pid
        failures.append(pid)
    failures = [pid for pid in prev_static if pid in failures]  # reported in the previous matches' order
    unseen = [pid for pid in prev_static if pid in unseen]
    if failures:
        return f"observed change differs from the change from {', '.join(failures)} (under the current binding)", ""
    if unseen:
        return f"the change from {', '.join(unseen)} is not in view (an entity of it unseen): not observed", ""
    return f"no transition from a previous candidate ({', '.join(prev_static)})", ""


def _fits(model: ESECModel, observability: Observability, state_id: str, obs: Observation,
          binding: Mapping[str, str], kinds: Mapping[str, RelationKind], types: Mapping[str, str]) -> bool:
    """Algorithm 2 between ``obs`` and the state under ``binding``, on the bound entities of the state that ``obs``
    sees: no observed label the state lacks on a pair, no perceptible label of the state unobserved."""
    vocab = model.vocabulary
    agents = {e.id for e in vocab.entities.values() if e.category is Category.AGENT}
    graph = model.states[state_id].graph
    entities = graph.entities | agents
    seen = {u: o for u, o in binding.items() if o in obs.graph.entities and u in entities}
    inverse = {o: u for u, o in seen.items()}
    observed = pair_labels([r for r in obs.graph.relations if r[1] in inverse and r[2] in inverse], kinds)
    labels = pair_labels(graph.relations, kinds)
    for (a, b), labs in observed.items():
        if not labs <= labels.get((inverse[a], inverse[b]), set()):
            return False
    for (u, v), labs in labels.items():
        if u not in seen or v not in seen:
            continue
        for r, d in labs:
            holder, other = (u, v) if d in (0, 2) else (v, u)
            if observability.perceptible(r, types[holder], types[other]) and (r, d) not in observed.get(
                    (seen[u], seen[v]), set()):
                return False
    return True
