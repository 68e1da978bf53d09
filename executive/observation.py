"""What the robot perceives at one instant (paper section 3.3.1): the input of matching and deciding.

An :class:`Observation` is the world model (:mod:`executive.world`) as the robot sees it: the entities in view and
the relations among them that it can perceive (:mod:`executive.observability`), with the types and categories of
the entities in view and how many entities of each type the scene has.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from executive.observability import Observability
from executive.world import Category, Relation, SemanticGraph, Vocabulary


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
        """What makes two observations the same for deciding: the entities in view and their relations."""
        return (self.graph.entities, self.graph.relations)
