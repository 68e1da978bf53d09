"""What a picture or an export needs of a tree node: its kind, and for a skill leaf its skill and goal, for a guard
its condition (:class:`NodeDescription`).

A node class of the executive says it with a ``describe()`` method (:class:`Describable`); any other py_trees node
is described by its py_trees class (a sequence, a selector, a parallel, another composite, a decorator, else an
action)::

    describe(node).kind is NodeKind.GUARD and describe(node).expression   # the guard's condition
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import py_trees

__all__ = ["Describable", "NodeDescription", "NodeKind", "describe"]


class NodeKind(str, enum.Enum):
    """What a node is, as the pictures draw it and the export writes it."""

    SEQUENCE = "sequence"
    """A py_trees Sequence."""
    SELECTOR = "selector"
    """A py_trees Selector."""
    PARALLEL = "parallel"
    """A py_trees Parallel."""
    COMPOSITE = "composite"
    """Another py_trees composite."""
    GUARD = "guard"
    """A node that runs its child only while a condition holds (:attr:`NodeDescription.expression`)."""
    DECORATOR = "decorator"
    """Another py_trees decorator."""
    SKILL = "skill"
    """A leaf running skill calls on the robot (:attr:`NodeDescription.skill`, ``goal``, ``calls``)."""
    CONDITION = "condition"
    """A leaf that only checks (SUCCESS or FAILURE)."""
    ACTION = "action"
    """Any other leaf."""


@dataclass(frozen=True)
class NodeDescription:
    """One node as a picture or an export sees it."""

    kind: NodeKind
    skill: str | None = None
    """A skill leaf's behaviour: its skill, or its skills joined by ``+``."""
    goal: Mapping[str, Any] = field(default_factory=dict, hash=False)
    """A skill leaf's goal: the parameters of its calls."""
    calls: tuple[tuple[str, Mapping[str, Any]], ...] = ()
    """A skill leaf's calls in order, each (skill, its parameters)."""
    expression: str | None = None
    """A guard's condition, in the guard language."""
    behaviour: str | None = None
    """The learned behaviour a leaf other than a skill leaf belongs to (a ``decided`` condition's)."""


@runtime_checkable
class Describable(Protocol):
    """A node that describes itself for pictures and exports."""

    def describe(self) -> NodeDescription:
        """What the node is, for pictures and exports."""
        ...


def describe(node: py_trees.behaviour.Behaviour) -> NodeDescription:
    """The node's own description (:class:`Describable`), else the one its py_trees class gives."""
    if isinstance(node, Describable):
        return node.describe()
    if isinstance(node, py_trees.composites.Selector):
        return NodeDescription(NodeKind.SELECTOR)
    if isinstance(node, py_trees.composites.Sequence):
        return NodeDescription(NodeKind.SEQUENCE)
    if isinstance(node, py_trees.composites.Parallel):
        return NodeDescription(NodeKind.PARALLEL)
    if isinstance(node, py_trees.composites.Composite):
        return NodeDescription(NodeKind.COMPOSITE)
    if isinstance(node, py_trees.decorators.Decorator):
        return NodeDescription(NodeKind.DECORATOR)
    return NodeDescription(NodeKind.ACTION)
