"""A model's states and an observation, prepared for static matching (:mod:`executive.matching`).

Matching compares *labelled ordered pairs*: a relation (type, a, b) puts a label on (a, b) and one on (b, a) — for a
kinematic relation (type, 0) "a holds b" and (type, 1) "b holds a", for a spatial one (type, 2) on both. A
:class:`Preparer` compiles each learned state once (:class:`CompiledState`: its entities in the rule's search
order, its labelled pairs, what must be perceived of them) and prepares each observation (:class:`Scene`: its
entities of the model's types, their labelled pairs and neighbours, how many of each type must be the model's).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

from executive.esec import ESECModel
from executive.matching_index import LabelClass
from executive.matching_search import PairKeys, StateProblem
from executive.observability import Observability
from executive.observation import Observation
from executive.world import Category, Relation, RelationKind

Label = tuple[str, int]
"""A relation seen from an ordered pair (u, v): (type, 0 = u holds v | 1 = v holds u | 2 = spatial)."""

NO_LABELS: frozenset[Label] = frozenset()


def _pair_labels(relations: Iterable[Relation], kinds: Mapping[str, RelationKind],
                 shared: dict[frozenset[Label], frozenset[Label]] | None = None) -> dict[tuple[str, str], frozenset[Label]]:
    """Ordered pair -> its labels. ``shared``: equal label sets are one object (a model has few distinct ones and
    many pairs: the garbage collector then has few objects to walk)."""
    out: dict[tuple[str, str], set[Label]] = {}
    for rtype, a, b in relations:
        if kinds.get(rtype) is RelationKind.KINEMATIC:
            out.setdefault((a, b), set()).add((rtype, 0))
            out.setdefault((b, a), set()).add((rtype, 1))
        else:
            out.setdefault((a, b), set()).add((rtype, 2))
            out.setdefault((b, a), set()).add((rtype, 2))
    if shared is None:
        return {k: frozenset(v) for k, v in out.items()}
    return {k: shared.setdefault(fs, fs) for k, v in out.items() if (fs := frozenset(v)) is not None}


@dataclass
class CompiledState:
    """One state, compiled. The matcher needs only the first fields; the explaining search and dynamic matching
    read the others, which are derived when first read (a model has many states and pairs, and what is built for
    every one of them lives as long as the matcher: the garbage collector walks it all at every full collection)."""

    id: str
    entities: tuple[str, ...]  # search order
    types: dict[str, str]
    pairs: dict[tuple[str, str], int]  # ordered learned pair with labels -> its PairKeys id
    count_by_type: dict[str, int]
    problem: StateProblem  # the same, for the exact search
    keys: PairKeys = field(repr=False)
    categories: Mapping[str, Category] = field(repr=False)

    @cached_property
    def labels(self) -> dict[tuple[str, str], frozenset[Label]]:
        """Allowed relations per ordered learned pair."""
        keys = self.keys.keys
        return {pair: keys[kid][1] for pair, kid in self.pairs.items()}

    @cached_property
    def required(self) -> dict[tuple[str, str], frozenset[Label]]:
        """The perceptible ones: they must be observed."""
        keys = self.keys.keys
        return {pair: keys[kid][0] for pair, kid in self.pairs.items()}

    @cached_property
    def relations(self) -> frozenset[Relation]:
        """The state's relations, a spatial one with its entities in sorted order (as labels tell them apart)."""
        return _relations_of(self.labels)

    @cached_property
    def perceptible_relations(self) -> frozenset[Relation]:
        """The perceptible ones (they must be observed), in the same form."""
        return _relations_of(self.required)

    @cached_property
    def degree(self) -> dict[str, int]:
        return dict(Counter(u for (u, _v) in self.pairs))

    @cached_property
    def required_neighbours(self) -> dict[str, tuple[str, ...]]:
        """Learned entity -> those it must be seen related to."""
        out: dict[str, list[str]] = {}
        keys = self.keys.keys
        for (u, v), kid in self.pairs.items():
            if keys[kid][0]:
                out.setdefault(u, []).append(v)
        return {u: tuple(vs) for u, vs in out.items()}

    @cached_property
    def done_at(self) -> dict[str, int]:
        """Type -> search position of its last learned entity."""
        return {self.types[e]: k for k, e in enumerate(self.entities)}

    @cached_property
    def twin_before(self) -> dict[str, str]:
        """Learned entity -> the interchangeable one before it in the search order."""
        keys = _twin_keys(self.entities, self.types, self.pairs, self.categories)
        last_of_class: dict[object, str] = {}
        out: dict[str, str] = {}
        for u in self.entities:
            if keys[u] in last_of_class:
                out[u] = last_of_class[keys[u]]
            last_of_class[keys[u]] = u
        return out


def _relations_of(labels: Mapping[tuple[str, str], frozenset[Label]]) -> frozenset[Relation]:
    """The relations that give these pair labels: a kinematic one holder first, a spatial one in sorted order."""
    out: set[Relation] = set()
    for (u, v), labs in labels.items():
        for rtype, d in labs:
            if d == 0:
                out.add((rtype, u, v))
            elif d == 2:
                out.add((rtype, u, v) if u <= v else (rtype, v, u))
    return frozenset(out)


def _twin_keys(order: Iterable[str], types: Mapping[str, str], pairs: Mapping[tuple[str, str], int],
               categories: Mapping[str, Category]) -> dict[str, object]:
    """Interchangeable learned entities have one key: same type, category and labelled neighbours in the state."""
    neighbourhood: dict[str, set[tuple[str, int]]] = {}
    for (u, v), kid in pairs.items():
        neighbourhood.setdefault(u, set()).add((v, kid))
    return {u: (types[u], categories[u], frozenset(neighbourhood.get(u, ()))) for u in order}


def _foreground(view: Iterable[str], neighbours: Mapping[str, set[str]],
                categories: Mapping[str, Category]) -> set[str]:
    """The observed entities an agent is involved with: agents, and the movables connected to one through
    perceptible relations among non-static entities. The rest is the background (other instances of the task at
    rest on static supports: panels on the stack, installed panels and their nails)."""
    moving = {e for e in view if categories[e] is not Category.STATIC}
    front = {e for e in moving if categories[e] is Category.AGENT}
    frontier = list(front)
    while frontier:
        e = frontier.pop()
        for other in neighbours.get(e, ()):
            if other in moving and other not in front:
                front.add(other)
                frontier.append(other)
    return front


@dataclass(frozen=True)
class Scene:
    """One observation, prepared for matching every state against it (entities of the model's types only)."""

    by_type: dict[str, list[str]]  # type -> observed entities, sorted
    labels: dict[tuple[str, str], frozenset[Label]]
    neighbours: dict[str, set[str]]
    categories: Mapping[str, Category]
    types: Mapping[str, str]
    """Observed entity -> its type, in id order."""
    seen_counts: dict[str, int]
    perceptible: dict[tuple[str, str], frozenset[Label]]
    """Ordered pair -> the perceptible labels among its labels (pairs with none are absent)."""
    classes: list[tuple[tuple[str, str], LabelClass]]
    """Each label of each ordered pair, as its class (relation, direction, types)."""
    bit: dict[str, int]
    """Observed entity -> its bit (entities in id order)."""
    near: dict[str, int]
    """Observed entity -> the bits of its neighbours."""

    @cached_property
    def twin_class(self) -> dict[str, int]:
        """Observed entity -> its class of interchangeable entities: same type, category and labelled neighbours
        (an entity alone of its type in view is in a class of its own)."""
        classes: dict[object, int] = {}
        out = {}
        for e, t in self.types.items():
            key: object = e if len(self.by_type[t]) == 1 else (
                t, self.categories[e], frozenset((p, self.labels[(e, p)]) for p in self.neighbours.get(e, ())))
            out[e] = classes.setdefault(key, len(classes))
        return out


_LabelViews = tuple[frozenset[Label], frozenset[Label], frozenset[Label], frozenset[Label], LabelClass, LabelClass]
"""Of a relation (rtype, a, b) between two types: the labels it puts on (a, b) and (b, a), the perceptible ones among
them (empty if not), and their classes."""


def search_order(types: Mapping[str, str], labels: Mapping[tuple[str, str], object],
                 categories: Mapping[str, Category]) -> list[str]:
    """The order in which a state's entities are bound (rule 4 of :mod:`executive.matching`): breadth-first over
    relations; among the frontier agents first, then rarer types, then more related entities, then by id."""
    counts = Counter(types.values())
    degree = Counter(u for (u, _v) in labels)
    neighbours: dict[str, set[str]] = {}
    for u, v in labels:
        neighbours.setdefault(u, set()).add(v)
    order: list[str] = []
    remaining = set(types)
    frontier: set[str] = set()

    def rank(e: str) -> tuple[int, int, int, str]:
        agent = 0 if categories[e] is Category.AGENT else 1
        return (agent, counts[types[e]], -degree[e], e)

    while remaining:
        pick = min(frontier or remaining, key=rank)
        order.append(pick)
        remaining.discard(pick)
        frontier.discard(pick)
        frontier |= neighbours.get(pick, set()) & remaining
    return order


class Preparer:
    """Compiles the states of one ESEC model for matching and prepares observations against it; what every state and
    observation shares (pair keys, equal label sets, which labels are perceptible) is kept here once."""

    def __init__(self, model: ESECModel, observability: Observability) -> None:
        self.model = model
        self.observability = observability
        vocab = model.vocabulary
        self.kinds = vocab.relation_kinds
        self.keys = PairKeys()
        """The model's distinct learned pairs, as small ints (shared by every compiled state)."""
        self._model_types = model.entity_types()
        self._model_counts = Counter(e.type for e in vocab.entities.values())
        self._categories = {e.id: e.category for e in vocab.entities.values()}
        self._perceptible: dict[tuple[str, int, str, str], bool] = {}
        self._views: dict[tuple[str, str, str], _LabelViews] = {}
        self._shared: dict[frozenset[Label], frozenset[Label]] = {}

    def compile(self, state_id: str) -> tuple[CompiledState, dict[tuple[str, str], frozenset[Label]],
                                             dict[tuple[str, str], frozenset[Label]]]:
        """The compiled state, with its labels and required labels per ordered pair (for the indexes)."""
        vocab = self.model.vocabulary
        graph = self.model.states[state_id].graph
        # Every agent is in every state, related or not: an agent touching nothing is still there, and whatever it
        # is observed doing must be explained. A movable or static entity without relations may match nothing
        # (an unfired nail is nowhere to be seen).
        agents = {e.id for e in vocab.entities.values() if e.category is Category.AGENT}
        types = {e: vocab.type_of(e) for e in sorted(graph.entities | agents)}
        shared = self._shared
        labels = _pair_labels(graph.relations, self.kinds, shared)
        required: dict[tuple[str, str], frozenset[Label]] = {}
        for (u, v), labs in labels.items():
            req = frozenset(lab for lab in labs if self.is_perceptible(lab, types[u], types[v]))
            required[(u, v)] = shared.setdefault(req, req)
        counts = dict(Counter(types.values()))
        order = search_order(types, labels, self._categories)
        pairs = {pair: self.keys.id((required[pair], labs)) for pair, labs in labels.items()}
        problem = StateProblem.build(order, types, pairs, _twin_keys(order, types, pairs, self._categories))
        cs = CompiledState(state_id, tuple(order), types, pairs, counts, problem, self.keys, self._categories)
        return cs, labels, required

    def scene(self, obs: Observation) -> Scene:
        """``obs`` prepared for matching: entities of types the model does not know dropped, and how many of each
        type must be the model's (rule 1)."""
        model_types, obs_types, categories = self._model_types, obs.types, obs.categories
        types = {e: t for e in sorted(obs.graph.entities) if (t := obs_types[e]) in model_types}
        by_type: dict[str, list[str]] = {}
        for e, t in types.items():
            by_type.setdefault(t, []).append(e)
        # The labels of each ordered pair (as _pair_labels gives them, in the same order), its perceptible ones,
        # and each entity's neighbours, in one pass.
        labels: dict[tuple[str, str], frozenset[Label]] = {}
        perceptible: dict[tuple[str, str], frozenset[Label]] = {}
        neighbours: dict[str, set[str]] = {e: set() for e in types}
        classes: list[tuple[tuple[str, str], LabelClass]] = []
        bit = {e: 1 << i for i, e in enumerate(types)}
        near = dict.fromkeys(types, 0)
        views, view_of = self._views, self._label_views
        for rtype, a, b in obs.graph.relations:
            ta, tb = types.get(a), types.get(b)
            if ta is None or tb is None:
                continue
            la, lb, pa, pb, ca, cb = views.get((rtype, ta, tb)) or view_of(rtype, ta, tb)
            for u, v, lab, perc, cls in ((a, b, la, pa, ca), (b, a, lb, pb, cb)):
                uv = (u, v)
                known = labels.get(uv)
                if known is None:
                    labels[uv] = lab
                    if perc:
                        perceptible[uv] = perc
                    neighbours[u].add(v)
                    near[u] |= bit[v]
                    classes.append((uv, cls))
                elif not lab <= known:
                    labels[uv] = known | lab
                    if perc:
                        perceptible[uv] = perceptible.get(uv, NO_LABELS) | perc
                    classes.append((uv, cls))
        foreground = _foreground(types, neighbours, categories)
        seen_counts: dict[str, int] = {}
        for t, members in by_type.items():
            # Background entities may be other instances of the task, as many as the scene has beyond the model.
            extra = max(0, obs.population.get(t, 0) - self._model_counts.get(t, 0))
            background = sum(1 for e in members if e not in foreground) if extra > 0 else 0
            seen_counts[t] = len(members) - min(extra, background)
        return Scene(by_type, labels, neighbours, categories, types, seen_counts, perceptible, classes, bit, near)

    def _label_views(self, rtype: str, type_a: str, type_b: str) -> _LabelViews:
        """For a relation (rtype, a, b) between entities of these types: the labels it puts on (a, b) and on (b, a),
        the perceptible ones among them, and their classes (kept per relation type and entity types)."""
        key = (rtype, type_a, type_b)
        views = self._views.get(key)
        if views is None:
            if self.kinds.get(rtype) is RelationKind.KINEMATIC:
                la, lb = (rtype, 0), (rtype, 1)
            else:
                la = lb = (rtype, 2)
            pa, pb = self.is_perceptible(la, type_a, type_b), self.is_perceptible(lb, type_b, type_a)
            views = self._views[key] = (frozenset((la,)), frozenset((lb,)),
                                        frozenset((la,)) if pa else NO_LABELS, frozenset((lb,)) if pb else NO_LABELS,
                                        (rtype, la[1], type_a, type_b), (rtype, lb[1], type_b, type_a))
        return views

    def is_perceptible(self, label: Label, type_u: str, type_v: str) -> bool:
        """Whether ``label`` on an ordered pair (u, v) of entities of these types is perceptible (kept per label and
        types)."""
        rtype, d = label
        key = (rtype, d, type_u, type_v)
        known = self._perceptible.get(key)
        if known is None:
            holder, other = (type_u, type_v) if d in (0, 2) else (type_v, type_u)
            known = self._perceptible[key] = self.observability.perceptible(rtype, holder, other)
        return known
