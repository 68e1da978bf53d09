"""Small ESEC models of a worker, a robot, a box and a shelf, for the matching, decision and oracle tests: the
paper's Figure 4 (the robot places the box on the shelf and picks it up again; the worker hands it over) and
models written state by state on its vocabulary."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from executive.esec import ESECModel, Provenance, SkillCall, State, Transition
from executive.observability import Observability, PerceptibleRule
from executive.world import Category, Entity, SemanticGraph, Vocabulary

VOCAB = Vocabulary.build(
    [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
     Entity("box", Category.MOVABLE, "box"), Entity("shelf", Category.STATIC, "shelf")],
    {"contact": "spatial", "holding": "kinematic"},
)
CONTACT_ONLY = Observability((PerceptibleRule("contact"),))
"""A camera that sees contacts only: holding is never perceived."""

GRAPHS: Mapping[str, list[tuple[str, str, str]]] = {
    "s1": [("contact", "box", "robot"), ("holding", "robot", "box")],
    "s2": [("contact", "box", "shelf"), ("holding", "robot", "box")],
    "s3": [("contact", "box", "worker"), ("holding", "worker", "box")],
    "s4": [("contact", "box", "worker")],
    "s5": [("contact", "box", "shelf")],
}
"""The states' relations: s1 -place-> s2; the worker s3 -> s4 -> s5; s5 -pick-> s1."""


def box_model(name: str, graphs: Mapping[str, list[tuple[str, str, str]]], transitions: Sequence[Transition],
              initial: str, final: str, source: str = "demo", variables: Mapping[str, str] | None = None) -> ESECModel:
    """A model on :data:`VOCAB` whose states have ``graphs`` (in that order), each first seen at ``source``:0."""
    prov = Provenance(source, 0.0)
    states = {k: State(k, SemanticGraph.of(v), None, prov) for k, v in graphs.items()}
    return ESECModel(name, "t", "robot", VOCAB, dict(variables or {}), states, list(transitions), initial, final,
                     source)


def figure4_model(name: str, source: str, graphs: Mapping[str, list[tuple[str, str, str]]] | None = None,
                  transitions: Sequence[Transition] = (), variables: Mapping[str, str] | None = None) -> ESECModel:
    """Figure 4's model named ``name``, every state and transition first seen at ``source``:0, with ``graphs`` and
    ``transitions`` added after Figure 4's own (s1..s5, t0..t3)."""
    prov = Provenance(source, 0.0)
    own = [
        Transition("t0", "s1", "s2", (SkillCall("place"),), None, prov),
        Transition("t1", "s3", "s4", (), None, prov),
        Transition("t2", "s4", "s5", (), None, prov),
        Transition("t3", "s5", "s1", (SkillCall("pick"),), None, prov),
    ]
    return box_model(name, {**GRAPHS, **(graphs or {})}, own + list(transitions), "s1", "s5", source, variables)
