"""The semantic world model (paper section 3.1): typed entities and the relations between them.

A *state* of a worker-robot collaboration is a multigraph whose nodes are entities and whose edges are semantic
relations. Relations are either *spatial* (contact: unordered) or *kinematic* (holding, attached, fixed, ...:
ordered, holder first). Several relations may hold between one pair of entities.

Here a relation is a plain tuple ``(type, a, b)`` in canonical form (spatial relations have ``a <= b``), and a
:class:`SemanticGraph` is an immutable set of them over a table of entities. Two graphs are the same state when
their relation sets are equal; :meth:`SemanticGraph.key` is that canonical, hashable form.
:meth:`SemanticGraph.to_networkx` gives the networkx ``MultiGraph`` view (edge key = relation type) for drawing
and graph algorithms. Nothing here knows of any particular task.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import networkx as nx


class Category(str, enum.Enum):
    """What an entity can do (paper section 3.1.1)."""

    AGENT = "agent"
    """Acts on other entities and drives the process: workers, robots."""
    MOVABLE = "movable"
    """Can be manipulated and relocated: materials, tools, containers."""
    STATIC = "static"
    """Cannot be moved by agents: walls, floors, fixed furniture."""


class RelationKind(str, enum.Enum):
    """The two families of semantic relation."""

    SPATIAL = "spatial"
    """Contact between two entities; unordered."""
    KINEMATIC = "kinematic"
    """A movement constraint (holding, attached, fixed); ordered, holder first."""


Relation = tuple[str, str, str]
"""``(relation type, entity a, entity b)`` in canonical form: see :meth:`Vocabulary.relation`."""


@dataclass(frozen=True)
class Entity:
    """One thing in the scene. ``type`` is any string (worker, robot, panel, nail, ...)."""

    id: str
    category: Category
    type: str


class WorldModelError(ValueError):
    """A graph or relation that does not fit its vocabulary."""


@dataclass(frozen=True)
class Vocabulary:
    """The entities and relation types a recording or policy speaks of."""

    entities: Mapping[str, Entity]
    relation_kinds: Mapping[str, RelationKind]

    @classmethod
    def build(cls, entities: Iterable[Entity], relation_kinds: Mapping[str, RelationKind | str]) -> Vocabulary:
        table: dict[str, Entity] = {}
        for entity in entities:
            if entity.id in table:
                raise WorldModelError(f"entity id {entity.id!r} declared twice")
            table[entity.id] = entity
        kinds = {name: RelationKind(kind) for name, kind in relation_kinds.items()}
        return cls(table, kinds)

    def relation(self, rtype: str, a: str, b: str) -> Relation:
        """The canonical form of relation ``rtype`` between ``a`` and ``b``; raises on unknown names."""
        kind = self.relation_kinds.get(rtype)
        if kind is None:
            raise WorldModelError(
                f"relation type {rtype!r} is not declared; declared: {', '.join(sorted(self.relation_kinds))}"
            )
        for end in (a, b):
            if end not in self.entities:
                raise WorldModelError(f"entity {end!r} in relation {rtype!r} is not declared")
        if a == b:
            raise WorldModelError(f"relation {rtype!r} joins entity {a!r} to itself")
        return canonical(rtype, a, b, kind)

    def type_of(self, entity_id: str) -> str:
        return self.entities[entity_id].type


def canonical(rtype: str, a: str, b: str, kind: RelationKind) -> Relation:
    """Spatial relations are unordered, so they are stored with the smaller id first."""
    if kind is RelationKind.SPATIAL and b < a:
        a, b = b, a
    return (rtype, a, b)


@dataclass(frozen=True)
class SemanticGraph:
    """A semantic multigraph: an immutable set of canonical relations over named entities.

    ``entities`` are the entities the graph speaks of. For a learned state these are the entities taking part in
    some relation; for an observation they are the entities in view (which may have no relation at all).
    """

    relations: frozenset[Relation]
    entities: frozenset[str] = field(default=frozenset())

    @classmethod
    def of(cls, relations: Iterable[Relation], entities: Iterable[str] = ()) -> SemanticGraph:
        rels = frozenset(relations)
        ents = set(entities)
        for _, a, b in rels:
            ents.add(a)
            ents.add(b)
        return cls(rels, frozenset(ents))

    def key(self) -> frozenset[Relation]:
        """The canonical hashable form: graphs with equal keys are the same state."""
        return self.relations

    def difference(self, other: SemanticGraph) -> frozenset[Relation]:
        """The semantic difference D(G1, G2) = E1 Δ E2 (paper section 3.3.2)."""
        return self.relations ^ other.relations

    def to_networkx(self, vocabulary: Vocabulary | None = None) -> nx.MultiGraph:
        """The networkx view: nodes carry ``category``/``type`` when a vocabulary is given; edge key = relation
        type, with ``kind`` and, for kinematic relations, ``holder``."""
        graph = nx.MultiGraph()
        for entity_id in sorted(self.entities):
            attrs: dict[str, str] = {}
            if vocabulary is not None and entity_id in vocabulary.entities:
                entity = vocabulary.entities[entity_id]
                attrs = {"category": entity.category.value, "type": entity.type}
            graph.add_node(entity_id, **attrs)
        for rtype, a, b in sorted(self.relations):
            attrs = {}
            if vocabulary is not None:
                kind = vocabulary.relation_kinds[rtype]
                attrs["kind"] = kind.value
                if kind is RelationKind.KINEMATIC:
                    attrs["holder"] = a
            graph.add_edge(a, b, key=rtype, **attrs)
        return graph

    def __len__(self) -> int:
        return len(self.relations)
