"""The Extended Semantic Event Chain (ESEC) model (paper section 3.1.2): the quadruple (S, B, V, T).

* S: states, each a :class:`~executive.world.SemanticGraph`; states with the same graph are one state, within a
  demonstration and across demonstrations (a state graph: see :mod:`executive.learning`);
* B: the agents' behaviours; here the robot's learned behaviours, each a sequence of skill calls;
* V: the monitored variables, with their units;
* T: transitions (s, b, g, s'): from state s, behaviour b (``None`` when another agent caused the change),
  guard name g (set by people, not learned), to state s'.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from executive.world import Relation, SemanticGraph, Vocabulary


@dataclass(frozen=True)
class SkillCall:
    """One call of a robot skill, as recorded."""

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Provenance:
    """Where something was learned: the recording and the time in it."""

    recording: str
    t: float


@dataclass(frozen=True)
class State:
    id: str
    graph: SemanticGraph
    parent: str | None
    """The state it was first entered from (None for an initial state)."""
    provenance: Provenance
    """Where it was first seen."""
    seen: tuple[Provenance, ...] = ()
    """Every time a demonstration entered it (empty: not known)."""
    after: frozenset[str] = frozenset()
    """The robot's last behaviour before each time it was entered (``""``: none yet); empty if unknown."""


@dataclass(frozen=True)
class Transition:
    """(s, b, g, s'). ``calls`` is empty for a transition another agent caused (``behaviour is None``)."""

    id: str
    source: str
    target: str
    calls: tuple[SkillCall, ...]
    guard: str | None
    provenance: Provenance
    """Where it was first seen."""
    seen: tuple[Provenance, ...] = ()
    """Every occurrence in the demonstrations."""
    dwell: tuple[float, ...] = ()
    """Per occurrence, the seconds the demonstration stayed in ``source`` before this transition began: until the
    robot's call for a robot transition, until the change for another agent's."""

    @property
    def behaviour(self) -> str | None:
        """The learned behaviour's name: the skill, or the skills of a combined behaviour joined by ``+``."""
        if not self.calls:
            return None
        return "+".join(call.name for call in self.calls)

    @property
    def is_robot(self) -> bool:
        return bool(self.calls)


@dataclass
class ESECModel:
    """One demonstration's ESEC model."""

    name: str
    task: str
    robot: str
    vocabulary: Vocabulary
    variables: Mapping[str, str]
    states: dict[str, State]
    transitions: list[Transition]
    initial: str
    final: str
    source: str
    sources: tuple[str, ...] = ()
    """Every recording the model was learned from (one for a single demonstration)."""
    finals: tuple[str, ...] = ()
    """The last state of each demonstration (``final`` is the first one's)."""

    @property
    def behaviours(self) -> list[str]:
        """B: the robot's behaviours, in order of first appearance."""
        seen: dict[str, None] = {}
        for t in self.transitions:
            if t.behaviour is not None:
                seen.setdefault(t.behaviour, None)
        return list(seen)

    @property
    def robot_transitions(self) -> list[Transition]:
        """The robot's behavioural policy {t_r}."""
        return [t for t in self.transitions if t.is_robot]

    @property
    def final_states(self) -> tuple[str, ...]:
        return self.finals or (self.final,)

    def transitions_from(self, state_id: str) -> list[Transition]:
        return [t for t in self.transitions if t.source == state_id]

    def robot_transitions_from(self, state_id: str) -> list[Transition]:
        return [t for t in self.transitions if t.source == state_id and t.is_robot]

    def difference(self, source: str, target: str) -> frozenset[Relation]:
        return self.states[source].graph.difference(self.states[target].graph)

    def entity_types(self) -> set[str]:
        return {e.type for e in self.vocabulary.entities.values()}


@dataclass
class Policy:
    """A policy file: one ESEC model (merged from its demonstrations), or several side by side."""

    models: list[ESECModel]
    path: str = "<memory>"

    def model(self, name: str | None = None) -> ESECModel:
        """The named model, or the first one."""
        if name is None:
            return self.models[0]
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(f"no model named {name!r} in {self.path}; models: {', '.join(m.name for m in self.models)}")
