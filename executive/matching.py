"""Static matching: the robot's incomplete observations against learned states (paper section 3.3.1).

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

A state's entities and an observation are first prepared (:mod:`executive.matching_prepare`); two sound
pre-filters (:mod:`executive.matching_index`) and an exact search (:mod:`executive.matching_search`) decide every
state; why a state does not match is written, when first read, by the rule's own depth-first search
(:mod:`executive.matching_explain`). What follows static matching — dynamic matching, patience and the choice of
who acts — is :mod:`executive.decision`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

from executive.esec import ESECModel
from executive.matching_explain import Explainer
from executive.matching_index import (EntityIndex, IndexedState, ObservedCounts, ObservedEntities, StateIndex,
                                      class_counts)
from executive.matching_prepare import Label, Preparer, Scene
from executive.matching_search import UNBOUND, BindingSearch, SceneBits
from executive.observability import Observability
from executive.observation import Observation
from executive.recent import Recent
from executive.world import Category, Relation, RelationKind

_NO_BINDING: Mapping[str, str] = MappingProxyType({})


@dataclass(frozen=True, slots=True)
class StaticResult:
    """The static match of one state against one observation."""

    state: str
    matched: bool
    binding: Mapping[str, str]
    """learned entity -> observed entity (unbound learned entities are absent)."""
    explanation: str | Callable[[str], str] = field(default="", repr=False, compare=False)
    """Why the state does not match: the text, or how to write it given the state (:meth:`StaticMatches.reason`,
    which writes each state's text once, when first read, for every result of one observation)."""

    @property
    def reason(self) -> str:
        """Why the state does not match ("" when it does)."""
        explanation = self.explanation
        return explanation(self.state) if callable(explanation) else explanation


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


ENTITY_INDEX_FROM = 16
"""The entity index is consulted when the state index leaves at least this many states (a matter of speed only)."""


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
    rejected state's reason is written when first read, by the plain depth-first search (its deepest failure, the
    text the rule's search always gave; :mod:`executive.matching_explain`), or, should that search not finish within
    :data:`~executive.matching_explain.EXPLAIN_BUDGET` steps, by the index that rejected the state. Results are kept for the last ``cache_size``
    distinct observations: an observation seen again (the view went back to what it was) is not matched again.
    """

    def __init__(self, model: ESECModel, observability: Observability, cache_size: int = 16,
                 entity_index_from: int = ENTITY_INDEX_FROM) -> None:
        self.model = model
        self.observability = observability
        self._cache: Recent[object, StaticMatches] = Recent(max(0, cache_size))
        self.entity_index_from = entity_index_from
        self._prepare = Preparer(model, observability)
        self._kinds = model.vocabulary.relation_kinds
        compiled = [self._prepare.compile(sid) for sid in model.states]
        self._states = [cs for cs, _labels, _required in compiled]
        self._by_id = {cs.id: cs for cs in self._states}
        self._state_ids = tuple(cs.id for cs in self._states)
        self._position = {cs.id: i for i, cs in enumerate(self._states)}
        self._index = StateIndex([
            IndexedState(cs.count_by_type, class_counts(labels, cs.types),
                         class_counts({k: v for k, v in required.items() if v}, cs.types))
            for cs, labels, required in compiled])
        self._entities = EntityIndex([(cs.types, required) for cs, _labels, required in compiled])

    @property
    def cache_size(self) -> int:
        """How many distinct observations' results are kept (0: none from now on)."""
        return self._cache.size

    @cache_size.setter
    def cache_size(self, size: int) -> None:
        self._cache.size = max(0, size)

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
                out = set()  # spatial relations with their entities in sorted order, as in CompiledState.relations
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

    def match(self, obs: Observation) -> list[StaticResult]:
        """The static match of every state against ``obs`` (matched or not, with a binding or a reason)."""
        return list(self.matches(obs).results())

    def matches(self, obs: Observation) -> StaticMatches:
        """The static match of every state against ``obs``: the states with a binding, and why not the others."""
        if self.cache_size <= 0 and not self._cache:
            return self._match(obs)
        key = (obs.graph.entities, obs.graph.relations, frozenset(obs.types.items()),
               frozenset(obs.categories.items()), frozenset(obs.population.items()))
        return self._cache.get(key, lambda: self._match(obs))

    def clear_cache(self) -> None:
        """Forget the results kept for the last observations."""
        self._cache.clear()

    def _match(self, obs: Observation) -> StaticMatches:
        scene = self._prepare.scene(obs)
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
        return StaticMatches(self._state_ids, matched,
                             Explainer(self._states, self._position, self._index, self._entities, scene, counts,
                                       entities, masks))

    def _bits(self, scene: Scene, perceptible: Mapping[tuple[str, str], frozenset[Label]]) -> SceneBits:
        type_bits = {t: sum(scene.bit[o] for o in members) for t, members in scene.by_type.items()}
        categories = tuple(scene.categories[o] for o in scene.types)
        return SceneBits(tuple(scene.types), tuple(scene.types.values()), categories, type_bits,
                         tuple(c is not Category.STATIC for c in categories), tuple(scene.near.values()),
                         scene.labels, perceptible, scene.seen_counts, self._prepare.keys)
