"""Matching the robot's incomplete observations to learned states, and deciding (paper section 3.3).

**Static matching** (Algorithm 2) with entities bound by *type*, not by name. A learned state speaks of its own
entities (``panel_0``); the scene has others (``panel_3``, a dozen nails). For each state the matcher looks for a
*binding*: learned entities mapped one-to-one to observed entities of the same type. The rule:

1. *As many as can be seen.* For each type T, min(#learned of T in the state, #observed of T) learned entities
   are bound; a learned entity stays unbound (taken as out of view) only when too few of its type are observed.
   Observed entities of types the model does not know are dropped first.
2. *Algorithm 2 on every bound pair.* Between two bound entities, a relation in both the state and the
   observation, or in neither, is fine; one in the state but not observed is fine only when it is undetectable
   (R_u, see :mod:`executive.observability`); anything else refutes the binding.
3. *Nothing unexplained on agents and movables.* Observed entities bound to nothing are ignored, except that a
   perceptible relation between one of them and a bound agent or movable refutes the binding: the state would
   leave what that agent or object is doing unexplained. (Static entities such as the floor touch everything and
   are exempt.)
4. A state matches when some binding satisfies 1-3. The search is depth-first, most constrained entity first,
   candidates in sorted id order, so the binding reported is deterministic: the first in that order.

**Dynamic matching** keeps a current static match s only when some static match p of the previous key
observation leads to it: either p = s and the observation's semantic difference is empty, or a transition p → s
exists and the difference between the observations equals the states' difference. Differences are compared as
multisets of typed relations (relation type, entity types), over entities seen in both observations and
relations the robot can perceive. When dynamic matching filters out every static match, the decision at that
key observation is ``wait`` and the next key observation is matched statically only.

**Deciding.** Each candidate state maps to its robot behaviour; a state with no robot transition maps to
``wait`` (another agent acts there). One behaviour for every candidate is the decision; several, or no
candidate, is ``wait``.
"""

from __future__ import annotations

from collections import ChainMap, Counter, OrderedDict
from collections.abc import Callable, Iterable, Iterator, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

from executive.esec import ESECModel, Transition
from executive.matching_index import (EntityIndex, IndexedState, LabelClass, ObservedCounts, ObservedEntities,
                                      StateIndex, class_counts)
from executive.matching_search import UNBOUND, BindingSearch, PairKeys, SceneBits, StateProblem
from executive.observability import Observability
from executive.world import Category, Relation, RelationKind, SemanticGraph, Vocabulary

WAIT = "wait"

Label = tuple[str, int]
"""A relation seen from an ordered pair (u, v): (type, 0 = u holds v | 1 = v holds u | 2 = spatial)."""

_EMPTY: frozenset[Label] = frozenset()
_NO_BINDING: Mapping[str, str] = MappingProxyType({})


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


@dataclass(frozen=True)
class Observation:
    """What the robot perceives at one instant: the entities in view and the perceptible relations among them.

    ``types`` and ``categories`` describe every entity in view (from the scene's vocabulary).
    """

    t: float
    graph: SemanticGraph
    types: Mapping[str, str]
    categories: Mapping[str, Category]
    population: Mapping[str, int] = field(default_factory=dict)
    """How many entities of each type the scene has (in view or not); empty: as many as the model has."""

    @classmethod
    def build(
        cls,
        t: float,
        relations: Iterable[Relation],
        vocabulary: Vocabulary,
        observability: Observability,
        observed: Iterable[str] | None = None,
    ) -> Observation:
        """An observation from raw relations: relations the robot cannot perceive, or that touch an entity not
        in view, are dropped. ``observed`` defaults to every entity taking part in a relation."""
        rels = list(relations)
        if observed is None:
            view = {e for _, a, b in rels for e in (a, b)}
        else:
            view = set(observed)
        ents = vocabulary.entities
        kept = [
            (r, a, b)
            for r, a, b in rels
            if a in view and b in view and observability.perceptible(r, ents[a].type, ents[b].type)
        ]
        return cls(
            t,
            SemanticGraph.of(kept, view),
            {e: ents[e].type for e in view},
            {e: ents[e].category for e in view},
            dict(Counter(e.type for e in ents.values())),
        )

    def key(self) -> tuple[frozenset[str], frozenset[Relation]]:
        return (self.graph.entities, self.graph.relations)


@dataclass(frozen=True, slots=True)
class StaticResult:
    state: str
    matched: bool
    binding: Mapping[str, str]
    """learned entity -> observed entity (unbound learned entities are absent)."""
    explanation: str | Callable[[str], str] = field(default="", repr=False, compare=False)
    """Why the state does not match: the text, or how to write it given the state (written when first read; one
    writer serves every state rejected on one observation)."""
    undetermined: bool = False
    """Never set: the search is exact (kept for callers that test it)."""

    @property
    def reason(self) -> str:
        """Why the state does not match ("" when it does)."""
        if callable(self.explanation):
            object.__setattr__(self, "explanation", self.explanation(self.state))
        assert isinstance(self.explanation, str)
        return self.explanation


class StaticMatches:
    """The static match of every state against one observation: the states with a binding (their results, in the
    model's order), and the others, whose reasons are written when first read (explaining a rejection can cost more
    than deciding it)."""

    def __init__(self, states: Sequence[str], matched: dict[str, StaticResult], explain: Callable[[str], str]) -> None:
        self.matched = matched
        """State -> its result, for the states with a binding (not to be changed: the matcher keeps it)."""
        self._states = states
        self._explain = explain
        self._reasons: dict[str, str] = {}
        self._results: tuple[StaticResult, ...] | None = None

    def rejected(self) -> list[str]:
        """The states without a binding, in the model's order."""
        matched = self.matched
        return [s for s in self._states if s not in matched]

    def reason(self, state: str) -> str:
        """Why ``state`` has no binding (written once)."""
        text = self._reasons.get(state)
        if text is None:
            text = self._reasons[state] = self._explain(state)
        return text

    def results(self) -> tuple[StaticResult, ...]:
        """Every state's result, in the model's order."""
        if self._results is None:
            matched = self.matched
            self._results = tuple(matched.get(s) or StaticResult(s, False, _NO_BINDING, self.reason)
                                  for s in self._states)
        return self._results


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


@dataclass
class _CompiledState:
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


def _describe(labels: Iterable[Label], u: str, v: str) -> str:
    parts = []
    for rtype, d in sorted(labels):
        parts.append(f"{rtype}({u}, {v})" if d in (0, 2) else f"{rtype}({v}, {u})")
    return ", ".join(parts)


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
class _Scene:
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


EXPLAIN_BUDGET = 200_000
"""Search steps spent on explaining one state the index rejected, before the index's own reason is given instead."""


ENTITY_INDEX_FROM = 16
"""The entity index is consulted when the state index leaves at least this many states (a matter of speed only)."""


class _StepsExceeded(Exception):
    pass


class StaticMatcher:
    """Algorithm 2 with typed binding, for every state of one ESEC model, exactly.

    Three steps, none of which can turn a state that was not searched into a candidate:

    1. A :class:`~executive.matching_index.StateIndex` discards the states whose counts of typed relations show
       that no binding can match (invariants implied by the rule, proved there).
    2. An :class:`~executive.matching_index.EntityIndex` gives, in every state at once, the learned entities each
       observed entity can be bound to, by how it is related to the others (by type and relation); a state where
       an observed entity that must be bound has none is discarded, and the others start their search with these
       domains.
    3. :class:`~executive.matching_search.BindingSearch` decides each remaining state exhaustively (forward
       checking, most constrained choice first, symmetries between interchangeable entities broken) and reports the
       first binding in the rule's order (rule 4), the one the plain depth-first search reports.

    The answer is exact: a state is a candidate only with a binding, and rejected only when none exists. A
    rejected state's reason is written when first read, by the plain depth-first search (its deepest failure,
    the text the rule's search always gave), or, should that search not finish within ``EXPLAIN_BUDGET`` steps,
    by the index that rejected the state. Results are kept for the last ``cache_size`` distinct observations: an
    observation seen again (the view went back to what it was) is not matched again.

    The explaining search breaks symmetries without changing what it reports. It skips a subtree when a symmetry of
    the problem maps it onto a subtree searched earlier: between two interchangeable observed entities (same type,
    category and labelled neighbours), the second is not tried where the first, unused, was; between two
    interchangeable learned entities u before v in the search order, v's image must come after u's (unbound
    counting as last). Such a skipped subtree holds no binding (its image, earlier, held none, or the search would
    have stopped there), and every failure in it has an image of the same depth earlier, so the first deepest
    failure, whose text is the reason, is that of the search without symmetry breaking.
    """

    def __init__(self, model: ESECModel, observability: Observability, cache_size: int = 16,
                 entity_index_from: int = ENTITY_INDEX_FROM) -> None:
        self.model = model
        self.observability = observability
        self.cache_size = cache_size
        self.entity_index_from = entity_index_from
        vocab = model.vocabulary
        self._kinds = vocab.relation_kinds
        self._model_types = model.entity_types()
        self._model_counts = Counter(e.type for e in vocab.entities.values())
        self._categories = {e.id: e.category for e in vocab.entities.values()}
        self._keys = PairKeys()
        self._perceptible: dict[tuple[str, int, str, str], bool] = {}
        self._views: dict[tuple[str, str, str], _LabelViews] = {}
        self._shared: dict[frozenset[Label], frozenset[Label]] = {}
        compiled = [self._compile(sid) for sid in model.states]
        self._states = [cs for cs, _labels, _required in compiled]
        self._by_id = {cs.id: cs for cs in self._states}
        self._state_ids = tuple(cs.id for cs in self._states)
        self._position = {cs.id: i for i, cs in enumerate(self._states)}
        self._index = StateIndex([
            IndexedState(cs.count_by_type, class_counts(labels, cs.types),
                         class_counts({k: v for k, v in required.items() if v}, cs.types))
            for cs, labels, required in compiled])
        self._entities = EntityIndex([(cs.types, required) for cs, _labels, required in compiled])
        self._cache: OrderedDict[object, StaticMatches] = OrderedDict()

    def _compile(self, state_id: str) -> tuple[_CompiledState, dict[tuple[str, str], frozenset[Label]],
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
        labels = _pair_labels(graph.relations, self._kinds, shared)
        required: dict[tuple[str, str], frozenset[Label]] = {}
        for (u, v), labs in labels.items():
            req = frozenset(lab for lab in labs if self._is_perceptible(lab, types[u], types[v]))
            required[(u, v)] = shared.setdefault(req, req)
        counts = dict(Counter(types.values()))
        order = search_order(types, labels, self._categories)
        pairs = {pair: self._keys.id((required[pair], labs)) for pair, labs in labels.items()}
        problem = StateProblem.build(order, types, pairs, _twin_keys(order, types, pairs, self._categories))
        cs = _CompiledState(state_id, tuple(order), types, pairs, counts, problem, self._keys, self._categories)
        return cs, labels, required

    def consistent(self, state_id: str, obs: Observation, binding: Mapping[str, str]) -> bool:
        """Algorithm 2 between ``obs`` and state ``state_id`` under a given binding (learned -> observed), on the
        bound entities that ``obs`` sees: no observed relation the state lacks, no perceptible state relation
        unobserved."""
        return self.consistency(obs, binding)(state_id, None)

    def consistency(self, obs: Observation, binding: Mapping[str, str]
                    ) -> Callable[[str, Mapping[str, str] | None], bool]:
        """:meth:`consistent` for any state under one binding: what the states share (the observed relations among
        the bound entities in view, named as the learned ones) is computed once, when first needed. The function
        returned takes the state and, optionally, a binding known to satisfy the rule for that state on ``obs``
        (its static match): where the two agree on every entity checked, ``obs`` fits the state, as under that
        one."""
        in_view = obs.graph.entities
        inverse = {o: u for u, o in binding.items() if o in in_view}
        shared: list[set[Relation]] = []

        def named() -> set[Relation]:
            if not shared:
                kinds, kinematic = self._kinds, RelationKind.KINEMATIC
                out = set()  # spatial relations with their entities in sorted order, as in _CompiledState.relations
                for rtype, a, b in obs.graph.relations:
                    u, v = inverse.get(a), inverse.get(b)
                    if u is not None and v is not None:
                        out.add((rtype, u, v) if kinds.get(rtype) is kinematic or u <= v else (rtype, v, u))
                shared.append(out)
            return shared[0]

        everyone = set(inverse.values())

        def consistent(state_id: str, known: Mapping[str, str] | None = None) -> bool:
            cs = self._by_id[state_id]
            if known is not None and all(known.get(u) == o for o, u in inverse.items() if u in cs.types):
                return True
            if everyone <= cs.types.keys():
                bound, seen = everyone, named()
            else:  # only the state's own entities count
                bound = {u for u in everyone if u in cs.types}
                seen = {r for r in named() if r[1] in bound and r[2] in bound}
            if not seen <= cs.relations:
                return False
            if cs.types.keys() <= bound:  # every entity of the state bound and in view
                return cs.perceptible_relations <= seen
            return all(r in seen for r in cs.perceptible_relations if r[1] in bound and r[2] in bound)

        return consistent

    # -------------------------------------------------------------------------------------------- matching

    def scene(self, obs: Observation) -> _Scene:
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
            ab, ba = (a, b), (b, a)
            known = labels.get(ab)
            if known is None:
                labels[ab] = la
                if pa:
                    perceptible[ab] = pa
                neighbours[a].add(b)
                near[a] |= bit[b]
                classes.append((ab, ca))
            elif not la <= known:
                labels[ab] = known | la
                if pa:
                    perceptible[ab] = perceptible.get(ab, _EMPTY) | pa
                classes.append((ab, ca))
            known = labels.get(ba)
            if known is None:
                labels[ba] = lb
                if pb:
                    perceptible[ba] = pb
                neighbours[b].add(a)
                near[b] |= bit[a]
                classes.append((ba, cb))
            elif not lb <= known:
                labels[ba] = known | lb
                if pb:
                    perceptible[ba] = perceptible.get(ba, _EMPTY) | pb
                classes.append((ba, cb))
        foreground = _foreground(types, neighbours, categories)
        seen_counts: dict[str, int] = {}
        for t, members in by_type.items():
            # Background entities may be other instances of the task, as many as the scene has beyond the model.
            extra = max(0, obs.population.get(t, 0) - self._model_counts.get(t, 0))
            background = sum(1 for e in members if e not in foreground) if extra > 0 else 0
            seen_counts[t] = len(members) - min(extra, background)
        return _Scene(by_type, labels, neighbours, categories, types, seen_counts, perceptible, classes, bit, near)

    def _label_views(self, rtype: str, type_a: str, type_b: str) -> _LabelViews:
        """For a relation (rtype, a, b) between entities of these types: the labels it puts on (a, b) and on (b, a),
        the perceptible ones among them, and their classes (kept per relation type and entity types)."""
        key = (rtype, type_a, type_b)
        views = self._views.get(key)
        if views is None:
            if self._kinds.get(rtype) is RelationKind.KINEMATIC:
                la, lb = (rtype, 0), (rtype, 1)
            else:
                la = lb = (rtype, 2)
            pa, pb = self._is_perceptible(la, type_a, type_b), self._is_perceptible(lb, type_b, type_a)
            views = self._views[key] = (frozenset((la,)), frozenset((lb,)),
                                        frozenset((la,)) if pa else _EMPTY, frozenset((lb,)) if pb else _EMPTY,
                                        (rtype, la[1], type_a, type_b), (rtype, lb[1], type_b, type_a))
        return views

    def match(self, obs: Observation) -> list[StaticResult]:
        """The static match of every state against ``obs`` (matched or not, with a binding or a reason)."""
        return list(self.matches(obs).results())

    def matches(self, obs: Observation) -> StaticMatches:
        """The static match of every state against ``obs``: the states with a binding, and why not the others."""
        if self.cache_size <= 0 and not self._cache:
            return self._match(obs)
        key = (obs.graph.entities, obs.graph.relations, frozenset(obs.types.items()),
               frozenset(obs.categories.items()), frozenset(obs.population.items()))
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            return cached
        found = self._match(obs)
        if self.cache_size > 0:
            self._cache[key] = found
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        return found

    def clear_cache(self) -> None:
        """Forget the results kept for the last observations."""
        self._cache.clear()

    def _match(self, obs: Observation) -> StaticMatches:
        scene = self.scene(obs)
        counts = ObservedCounts(scene.types, scene.categories, scene.labels, scene.neighbours, scene.seen_counts,
                                scene.classes)
        candidates = self._index.candidates(counts)
        perceptible = scene.perceptible
        entities = ObservedEntities(scene.types, scene.categories, perceptible, scene.neighbours, scene.seen_counts)
        masks: dict[str, dict[str, int]] = {}
        # The entity index pays when many states are left; on a few, the search alone is quicker.
        screened = candidates.bit_count() >= self.entity_index_from
        if screened:
            survivors, masks = self._entities.domains(entities)
            candidates &= survivors
        bits = self._bits(scene, perceptible)
        index_of = {o: i for i, o in enumerate(bits.view)}
        passes: dict[str, list[tuple[int, int]]] = {}  # learned u -> (observed bit, states where u passes for it)
        for o, row in masks.items():
            for u, m in row.items():
                passes.setdefault(u, []).append((1 << index_of[o], m))
        matched: dict[str, StaticResult] = {}
        states = self._states
        while candidates:
            low = candidates & -candidates
            candidates ^= low
            i = low.bit_length() - 1
            cs = states[i]
            domains = [sum(b for b, m in passes.get(u, ()) if m >> i & 1) for u in cs.entities] if screened else None
            values = BindingSearch(cs.problem, bits, domains).first()
            if values is not None:
                binding = {u: bits.view[v] for u, v in zip(cs.entities, values) if v != UNBOUND}
                matched[cs.id] = StaticResult(cs.id, True, binding, "")
        return StaticMatches(self._state_ids, matched, self._explainer(scene, counts, entities, masks))

    def _is_perceptible(self, label: Label, type_u: str, type_v: str) -> bool:
        """Whether ``label`` on an ordered pair (u, v) of entities of these types is perceptible (kept per label and
        types)."""
        rtype, d = label
        key = (rtype, d, type_u, type_v)
        known = self._perceptible.get(key)
        if known is None:
            holder, other = (type_u, type_v) if d in (0, 2) else (type_v, type_u)
            known = self._perceptible[key] = self.observability.perceptible(rtype, holder, other)
        return known

    def _bits(self, scene: _Scene, perceptible: Mapping[tuple[str, str], frozenset[Label]]) -> SceneBits:
        type_bits = {t: sum(scene.bit[o] for o in members) for t, members in scene.by_type.items()}
        categories = tuple(scene.categories[o] for o in scene.types)
        return SceneBits(tuple(scene.types), tuple(scene.types.values()), categories, type_bits,
                         tuple(c is not Category.STATIC for c in categories), tuple(scene.near.values()),
                         scene.labels, perceptible, scene.seen_counts, self._keys)

    def _explainer(self, scene: _Scene, counts: ObservedCounts, entities: ObservedEntities,
                   masks: Mapping[str, Mapping[str, int]]) -> Callable[[str], str]:
        """How to write the reason of a state without a binding on this observation: the plain search's deepest
        failure, or, if that search takes too long, what the index saw."""

        def explain(state_id: str) -> str:
            i = self._position[state_id]
            cs = self._states[i]
            try:
                binding, reason = self._search(cs, scene, EXPLAIN_BUDGET)
            except _StepsExceeded:
                return (self._index.reason(i, counts) or self._entities.reason(i, entities, masks)
                        or f"no binding satisfies the rule (exhaustive search; the explanation stopped after "
                           f"{EXPLAIN_BUDGET} steps)")
            assert binding is None, f"the matcher found no binding of {cs.id}, the explaining search did"
            return reason()

        return explain

    def _search(self, cs: _CompiledState, scene: _Scene,
                budget: int | None = None) -> tuple[dict[str, str] | None, Callable[[], str]]:
        """The first binding of ``cs`` to ``scene`` in the search order, or None and why (the deepest failure).
        ``budget``: raise :class:`_StepsExceeded` after that many steps (only when explaining)."""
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
            for p in o_neighbours:
                v = inverse.get(p)
                if v is None:
                    continue
                seen = obs_labels[(o, p)]
                allowed = cs.labels.get((u, v), _EMPTY)
                if not seen <= allowed:
                    fail(depth, lambda: f"observed {_describe(seen - allowed, o, p)} is not in the state "
                                f"(binding {u}->{o}, {v}->{p})")
                    return False
            for v in cs.required_neighbours.get(u, ()):
                p = binding.get(v)
                if p is None:
                    continue
                required = cs.required[(u, v)]
                seen = obs_labels.get((o, p), _EMPTY)
                if not required <= seen:
                    fail(depth, lambda: f"{_describe(required - seen, u, v)} expected but not observed "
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
            for x in neighbours.get(o, ()):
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
                for p in neighbours.get(x, ()):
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
                raise _StepsExceeded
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


def search_order(types: Mapping[str, str], labels: Mapping[tuple[str, str], object],
                 categories: Mapping[str, Category]) -> list[str]:
    """The order in which a state's entities are bound (rule 4): breadth-first over relations; among the frontier
    agents first, then rarer types, then more related entities, then by id."""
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


# ------------------------------------------------------------------------------------------------ deciding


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
        wall) are alternatives, not a disagreement: the one the demonstrations used most often is chosen."""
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
        if transitions and WAIT not in behaviours and len({e for t in transitions if (e := self._effect(t))}) <= 1:
            count: dict[str, int] = {}
            for t in transitions:
                count[t.behaviour or WAIT] = count.get(t.behaviour or WAIT, 0) + max(1, len(t.seen))
            chosen = min(count, key=lambda b: (-count[b], b))
            return chosen, [t.id for t in transitions if t.behaviour == chosen]
        return WAIT, [t.id for t in transitions] if len(behaviours) > 1 else []
