"""The checker of the guard language: names, arities, types and units of an expression, before anything runs.

::

    checker = Checker(schema, parameters, variable_dims, predicates, report)
    checked = checker.check(node)       # the type of the expression; every problem went to report(col, message)

A :class:`GuardSchema` says what a policy can be asked about. Without one (``None``) only the syntax and the
units of numbers and parameters can be checked; variables and predicates are then taken on trust. The checker
records the type of every node and the relation each predicate tests (:class:`Checked`), which the evaluator
compiles.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Mapping
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from typing import Union

from executive.guards.syntax import (
    BUILTINS,
    Arith,
    Bool,
    Call,
    Compare,
    ExpressionError,
    Logic,
    Name,
    Neg,
    Node,
    Not,
    Num,
    Str,
)
from executive.problems import did_you_mean
from executive.units import DIMENSIONLESS, Dim, describe_dim, format_quantity
from executive.world import RelationKind

ANY_TYPE = "any"
"""In an entity-type position, matches an entity of any type: ``holds(robot, any)``."""
DEFAULT_PREDICATES: Mapping[str, str] = {"holds": "holding"}
"""Predicate names that are not themselves relation types. Any relation type is also a predicate of its own name
(``contact(worker, panel)``, ``fixed(nail, panel)``); a file's ``predicates:`` section adds more."""

BOOL = "bool"
NUMBER = "number"
"""A number whose unit cannot be known (no schema)."""
ERROR = "error"
"""A sub-expression already reported; compatible with everything."""
Type = Union[Dim, str]
"""The type of an expression: a :class:`Dim` for a number with a unit, or one of BOOL, NUMBER, ERROR."""
Pred = tuple[str, Union[str, None], Union[str, None]]
"""What a relation predicate tests: (relation type, entity type a, entity type b), ``None`` for any type."""


@dataclass(frozen=True)
class GuardSchema:
    """What a policy can be asked about: monitored variables (name → unit such as ``m``, ``m/s``, ``count``), entity
    types, relation types, behaviour names and transition ids."""

    variables: Mapping[str, str]
    entity_types: AbstractSet[str]
    relation_types: Mapping[str, RelationKind]
    behaviours: AbstractSet[str]
    transitions: AbstractSet[str]
    known_behaviours: AbstractSet[str] = frozenset()
    """Behaviours a guard file may name although this policy lacks them (the registered skills): such a name is a
    note, not an error, so one guard file serves policies learned from operators who called different skills."""


@dataclass
class Checked:
    """What the checker learned about one expression: its type and the type of every node, and the relation
    each predicate call tests."""

    ty: Type
    types: dict[Node, Type] = field(default_factory=dict)
    preds: dict[Call, Pred] = field(default_factory=dict)


def suggest(name: str, known: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the names of ``known`` close to ``name``; empty when there are none (or more
    than :data:`executive.problems.SUGGEST_AMONG` names to look through). A guard file's names are short (``slot``,
    ``expr``): a ratio of 0.6 suffices."""
    return did_you_mean(name, known, cutoff=0.6)


def type_name(ty: Type) -> str:
    """For messages: ``a condition``, ``a number in m/s``, ``a plain number``."""
    if ty == BOOL:
        return "a condition"
    if isinstance(ty, Dim):
        return f"a number in {describe_dim(ty)}" if ty != DIMENSIONLESS else "a plain number"
    return "a number"


class Checker:
    """Names, arities, types and units of expressions; every problem goes to ``report(column, message)``."""

    def __init__(
        self,
        schema: GuardSchema | None,
        parameters: Mapping[str, tuple[float, Dim]],
        variable_dims: Mapping[str, Dim],
        predicates: Mapping[str, str],
        report: Callable[[int, str], None],
        broken: AbstractSet[str] = frozenset(),
    ) -> None:
        self.broken = broken
        """Parameters and predicates already reported as wrong: their uses are not reported again."""
        self.schema = schema
        self.parameters = parameters
        self.variable_dims = variable_dims
        self.predicates = predicates
        self.report = report
        self.checked = Checked(ERROR)

    def check(self, node: Node) -> Checked:
        """Check the expression ``node`` (a fresh :class:`Checked` for each call)."""
        self.checked = Checked(ERROR)
        self.checked.ty = self.type_of(node)
        return self.checked

    def type_of(self, node: Node) -> Type:
        ty = self._check(node)
        self.checked.types[node] = ty
        return ty

    def _check(self, node: Node) -> Type:  # noqa: C901 - one case per syntax node
        if isinstance(node, Num):
            return node.dim
        if isinstance(node, Bool):
            return BOOL
        if isinstance(node, Str):
            self.report(node.start, "a string is only allowed as the relation type of relation() or count()")
            return ERROR
        if isinstance(node, Name):
            return self.name(node)
        if isinstance(node, Neg):
            ty = self.type_of(node.operand)
            if ty == BOOL:
                self.report(node.start, "'-' applied to a condition; expected a number")
                return ERROR
            return ty
        if isinstance(node, Arith):
            return self.arith(node)
        if isinstance(node, Compare):
            return self.compare(node)
        if isinstance(node, Logic):
            for operand in node.operands:
                ty = self.type_of(operand)
                if ty not in (BOOL, ERROR):
                    self.report(
                        operand.start,
                        f"'{node.op}' needs conditions; found {type_name(ty)}; expected a comparison or predicate",
                    )
            return BOOL
        if isinstance(node, Not):
            ty = self.type_of(node.operand)
            if ty not in (BOOL, ERROR):
                self.report(node.start, f"'not' needs a condition; found {type_name(ty)}")
            return BOOL
        if isinstance(node, Call):
            return self.call(node)
        raise AssertionError(f"unhandled node {node!r}")

    def name(self, node: Name) -> Type:
        if node.name in self.parameters:
            return self.parameters[node.name][1]
        if node.name in self.variable_dims:
            return self.variable_dims[node.name]
        if self.schema is None or node.name in self.broken:
            return ERROR if node.name in self.broken else NUMBER
        if node.name in self.schema.entity_types or node.name == ANY_TYPE:
            self.report(
                node.start,
                f"{node.name!r} is an entity type, not a variable; expected it only as an argument of a relation "
                "predicate such as holds(worker, panel)",
            )
            return ERROR
        known = [*self.variable_dims, *self.parameters]
        self.report(
            node.start,
            f"unknown variable {node.name!r}{suggest(node.name, known)}; expected a monitored variable "
            f"({', '.join(sorted(self.variable_dims)) or 'none declared'}) or a parameter",
        )
        return ERROR

    def numeric(self, node: Node, what: str) -> Type:
        ty = self.type_of(node)
        if ty == BOOL:
            self.report(node.start, f"{what} needs a number; found a condition")
            return ERROR
        return ty

    def arith(self, node: Arith) -> Type:
        left = self.numeric(node.left, f"'{node.op}'")
        right = self.numeric(node.right, f"'{node.op}'")
        if not isinstance(left, Dim) or not isinstance(right, Dim):
            return ERROR if ERROR in (left, right) else NUMBER
        if node.op == "*":
            return left * right
        if node.op == "/":
            return left / right
        if left != right:
            self.report(node.op_col, unit_mismatch("add or subtract", left, right, node.left, node.right))
            return ERROR
        return left

    def compare(self, node: Compare) -> Type:
        types = [self.type_of(operand) for operand in node.operands]
        for (op, col), (lnode, rnode), (left, right) in zip(
            node.ops, zip(node.operands, node.operands[1:]), zip(types, types[1:])
        ):
            if ERROR in (left, right):
                continue
            if left == BOOL or right == BOOL:
                if op in ("==", "!=") and left == right:
                    continue
                self.report(col, f"'{op}' compares {type_name(left)} with {type_name(right)}; expected two numbers")
                continue
            if isinstance(left, Dim) and isinstance(right, Dim) and left != right:
                self.report(col, unit_mismatch("compare", left, right, lnode, rnode))
        return BOOL

    def call(self, node: Call) -> Type:  # noqa: C901 - the built-ins, then predicates
        func, args = node.func, node.args
        if func in self.broken:
            return BOOL
        if func in ("abs", "min", "max"):
            if func == "abs" and len(args) != 1:
                self.report(node.start, f"abs() takes 1 argument, got {len(args)}; expected abs(x)")
                return ERROR
            if func != "abs" and len(args) < 2:
                self.report(node.start, f"{func}() takes 2 or more arguments, got {len(args)}")
                return ERROR
            types = [self.numeric(arg, f"{func}()") for arg in args]
            if ERROR in types:
                return ERROR
            dims = [t for t in types if isinstance(t, Dim)]
            if any(d != dims[0] for d in dims):
                self.report(
                    node.start,
                    f"{func}() mixes units {', '.join(describe_dim(d) for d in dims)}; expected one unit",
                )
                return ERROR
            return dims[0] if len(dims) == len(types) else NUMBER
        if func in ("relation", "count"):
            if len(args) != 3:
                self.report(
                    node.start,
                    f"{func}() takes 3 arguments, got {len(args)}; expected {func}(\"relation_type\", type_a, type_b)",
                )
                return ERROR
            rtype = self.relation_type(args[0], func)
            ends = [self.entity_type(arg, func) for arg in args[1:]]
            if rtype is not None and None not in ends:
                self.checked.preds[node] = (rtype, _wild(ends[0]), _wild(ends[1]))
            return BOOL if func == "relation" else DIMENSIONLESS
        rtype = self.predicates.get(func)
        if rtype is None and (self.schema is None or func in self.schema.relation_types):
            rtype = func
        if rtype is None:
            assert self.schema is not None
            known = [*BUILTINS, *self.predicates, *self.schema.relation_types]
            self.report(
                node.start,
                f"unknown function {func!r}{suggest(func, known)}; expected one of {', '.join(sorted(set(known)))}",
            )
            return ERROR
        if len(args) != 2:
            self.report(
                node.start, f"{func}() takes 2 arguments, got {len(args)}; expected {func}(type_a, type_b)"
            )
            return ERROR
        ends = [self.entity_type(arg, func) for arg in args]
        if None not in ends:
            self.checked.preds[node] = (rtype, _wild(ends[0]), _wild(ends[1]))
        return BOOL

    def relation_type(self, arg: Node, func: str) -> str | None:
        return self.type_name(
            arg, "relation type", self.schema.relation_types if self.schema is not None else None,
            f"expected a relation type such as \"holding\" as the first argument of {func}()",
        )

    def entity_type(self, arg: Node, func: str) -> str | None:
        return self.type_name(
            arg, "entity type", self.schema.entity_types if self.schema is not None else None,
            f"expected an entity type such as worker (or any) as an argument of {func}()", wildcard=ANY_TYPE,
        )

    def type_name(self, arg: Node, kind: str, known: Collection[str] | None, not_a_name: str,
                  wildcard: str | None = None) -> str | None:
        """The type ``arg`` names (a string or a bare name): one of ``known`` (anything when None) or ``wildcard``;
        None after reporting a non-name (``not_a_name``) or an unknown type."""
        if not isinstance(arg, (Str, Name)):
            self.report(arg.start, not_a_name)
            return None
        name = arg.value if isinstance(arg, Str) else arg.name
        if known is not None and name != wildcard and name not in known:
            self.report(
                arg.start,
                f"unknown {kind} {name!r}{suggest(name, known)}; expected one of {', '.join(sorted(known))}"
                + (f" or {wildcard}" if wildcard is not None else ""),
            )
            return None
        return name


def _wild(name: str | None) -> str | None:
    return None if name == ANY_TYPE else name


def unit_mismatch(verb: str, left: Dim, right: Dim, lnode: Node, rnode: Node) -> str:
    """``cannot compare m and s; expected both sides in the same unit``, with a hint for a number without unit."""
    message = f"cannot {verb} {describe_dim(left)} and {describe_dim(right)}; expected both sides in the same unit"
    for node, other in ((rnode, left), (lnode, right)):
        if isinstance(node, Num) and node.dim == DIMENSIONLESS and other != DIMENSIONLESS:
            message += f" (write the unit: {format_quantity(node.value, other)})"
            break
    return message


def constant(node: Node) -> tuple[float, Dim]:
    """The value (in SI) and dimension of a parameter: numbers with units and arithmetic only; raises
    :class:`ExpressionError` for anything else."""
    if isinstance(node, Num):
        return node.value, node.dim
    if isinstance(node, Neg):
        value, dim = constant(node.operand)
        return -value, dim
    if isinstance(node, Arith):
        (lv, ld), (rv, rd) = constant(node.left), constant(node.right)
        if node.op == "*":
            return lv * rv, ld * rd
        if node.op == "/":
            if rv == 0:
                raise ExpressionError(node.op_col, "division by zero")
            return lv / rv, ld / rd
        if ld != rd:
            raise ExpressionError(node.op_col, unit_mismatch("add or subtract", ld, rd, node.left, node.right))
        return (lv + rv if node.op == "+" else lv - rv), ld
    raise ExpressionError(
        node.start, "a parameter must be a number with a unit (1.6 m/s); expected no names, calls or conditions"
    )
