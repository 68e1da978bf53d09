"""Running checked guard expressions: compile a syntax tree to closures, evaluate it, explain a false value.

::

    compiled = compile_expression(node, checked, parameters, scales, relation_kinds, text)
    compiled.fn(GuardContext(variables, graph, entity_types))   # True, False, a number, or raises Unknown
    explain_terms(compiled, node, context, False)               # ['worker_robot_distance = 0.8 m < 1.065 m']

A sub-expression whose value cannot be known at a tick (a missing or NaN variable, an entity without a type, a
division by zero) raises :class:`Unknown`; ``and``/``or`` follow Kleene logic, so ``true or unknown`` is true and
``false and unknown`` is false. The guard set turns an unknown guard into false (fail safe).
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from executive.guards.check import Checked, Pred, Type
from executive.guards.syntax import Arith, Bool, Call, Compare, Logic, Name, Neg, Node, Not, Num
from executive.units import DIMENSIONLESS, Dim, format_quantity
from executive.world import RelationKind, SemanticGraph


@dataclass(frozen=True)
class GuardContext:
    """The world at one tick: variable values in the units the schema declares, the semantic graph, and the type
    of every entity id in it."""

    variables: Mapping[str, float]
    graph: SemanticGraph = SemanticGraph.of(())
    entity_types: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Explanation:
    """The value of one guard and, when it is false, why: ``reason`` for an unknown value, ``terms`` for the false
    sub-expressions (``worker_robot_distance = 0.8 m < 1.1 m``)."""

    guard: str
    value: bool
    terms: tuple[str, ...] = ()
    reason: str | None = None

    def __str__(self) -> str:
        if self.value:
            return f"{self.guard}: true"
        why = "; ".join(self.terms)
        if self.reason is not None:
            why = f"{self.reason}; {why}" if why else self.reason
        return f"{self.guard}: false: {why}"


class Unknown(Exception):
    """A sub-expression whose value cannot be known at this tick (missing variable, ...)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


Fn = Callable[[GuardContext], Any]
Find = Callable[[GuardContext, bool], list[tuple[str, str]]]
"""The relations a predicate matches in a context, as (entity a, entity b); only the first when asked."""

CMP_OPS: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}
_NEGATED = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}


@dataclass(frozen=True)
class Compiled:
    """One compiled expression: ``fn`` computes its value; the closures of its sub-expressions, the matchers of
    its predicates and the checker's types are kept to explain a value."""

    fn: Fn
    text: str
    checked: Checked
    fns: Mapping[Node, Fn]
    finds: Mapping[Call, Find]


def compile_expression(node: Node, checked: Checked, parameters: Mapping[str, tuple[float, Dim]],
                       scales: Mapping[str, float], kinds: Mapping[str, RelationKind], text: str) -> Compiled:
    """Closures for the checked expression ``node`` of ``text``: ``parameters`` are inlined (SI), variables are
    scaled to SI by ``scales``, predicates match relations of the kinds in ``kinds``."""
    compiler = _Compiler(text, checked, parameters, scales, kinds)
    fn = compiler.compile(node)
    return Compiled(fn, text, checked, compiler.fns, compiler.finds)


class _Compiler:
    def __init__(self, text: str, checked: Checked, parameters: Mapping[str, tuple[float, Dim]],
                 scales: Mapping[str, float], kinds: Mapping[str, RelationKind]) -> None:
        self.text = text
        self.checked = checked
        self.parameters = parameters
        self.scales = scales
        self.kinds = kinds
        self.fns: dict[Node, Fn] = {}
        self.finds: dict[Call, Find] = {}

    def compile(self, node: Node) -> Fn:
        """Turn a node (and all below it) into closures; each node's is kept in ``fns`` for explain."""
        fn = self._compile(node)
        self.fns[node] = fn
        return fn

    def _compile(self, node: Node) -> Fn:
        text = self.text
        if isinstance(node, (Num, Bool)):
            const = node.value
            return lambda ctx: const
        if isinstance(node, Name):
            return _compile_name(node.name, self.parameters, self.scales)
        if isinstance(node, Neg):
            operand = self.compile(node.operand)
            return lambda ctx: -operand(ctx)
        if isinstance(node, Arith):
            return _compile_arith(node.op, self.compile(node.left), self.compile(node.right),
                                  text[node.start : node.end])
        if isinstance(node, Compare):
            return _compile_compare(node.ops, [self.compile(o) for o in node.operands], text[node.start : node.end])
        if isinstance(node, Logic):
            return _compile_logic(node.op, [self.compile(o) for o in node.operands])
        if isinstance(node, Not):
            operand = self.compile(node.operand)
            return lambda ctx: not operand(ctx)
        if isinstance(node, Call):
            pred = self.checked.preds.get(node)
            if pred is None:
                return _compile_function(node.func, [self.compile(a) for a in node.args])
            find = _matcher(pred, self.kinds[pred[0]])
            self.finds[node] = find
            if node.func == "count":
                return lambda ctx: float(len(find(ctx, False)))
            return lambda ctx: bool(find(ctx, True))
        raise AssertionError(f"cannot compile {node!r}")


def _compile_name(name: str, parameters: Mapping[str, tuple[float, Dim]], scales: Mapping[str, float]) -> Fn:
    if name in parameters:
        const = parameters[name][0]
        return lambda ctx: const
    scale = scales.get(name, 1.0)

    def fn(ctx: GuardContext) -> Any:
        try:
            value = ctx.variables[name]
        except KeyError:
            raise Unknown(f"variable {name!r} is missing") from None
        if value is None or value != value:
            raise Unknown(f"variable {name!r} is {value!r}")
        return value if scale == 1.0 else value * scale

    return fn


def _compile_arith(op: str, left: Fn, right: Fn, src: str) -> Fn:
    if op == "+":
        return lambda ctx: left(ctx) + right(ctx)
    if op == "-":
        return lambda ctx: left(ctx) - right(ctx)
    if op == "*":
        return lambda ctx: left(ctx) * right(ctx)

    def divide(ctx: GuardContext) -> Any:
        try:
            return left(ctx) / right(ctx)
        except ZeroDivisionError:
            raise Unknown(f"division by zero in {src}") from None

    return divide


def _compile_compare(ops: list[tuple[str, int]], operands: list[Fn], src: str) -> Fn:
    def nan(value: Any) -> bool:
        return bool(value != value)

    if len(ops) == 1:
        cmp, left, right = CMP_OPS[ops[0][0]], operands[0], operands[1]

        def single(ctx: GuardContext) -> Any:
            a, b = left(ctx), right(ctx)
            if a != a or b != b:
                raise Unknown(f"NaN in {src}")
            return cmp(a, b)

        return single
    cmps = [CMP_OPS[op] for op, _ in ops]

    def chained(ctx: GuardContext) -> Any:
        a = operands[0](ctx)
        for cmp, right in zip(cmps, operands[1:]):
            b = right(ctx)
            if nan(a) or nan(b):
                raise Unknown(f"NaN in {src}")
            if not cmp(a, b):
                return False
            a = b
        return True

    return chained


def _compile_logic(op: str, operands: list[Fn]) -> Fn:
    # Kleene logic: an unknown operand is re-raised only if no other operand decides the result.
    decisive = op == "or"  # the operand value that decides the result

    def fn(ctx: GuardContext) -> Any:
        unknown: Unknown | None = None
        for operand in operands:
            try:
                if bool(operand(ctx)) is decisive:
                    return decisive
            except Unknown as err:
                unknown = unknown or err
        if unknown is not None:
            raise unknown
        return not decisive

    return fn


def _compile_function(func: str, args: list[Fn]) -> Fn:
    if func == "abs":
        arg = args[0]
        return lambda ctx: abs(arg(ctx))
    if func in ("min", "max"):
        pick = min if func == "min" else max
        return lambda ctx: pick(a(ctx) for a in args)
    raise AssertionError(f"cannot compile the call to {func}(): the checker found no relation for it")


def _matcher(pred: Pred, kind: RelationKind) -> Find:
    """Relations ``(rtype, a, b)`` with ``a`` of ``type_a`` and ``b`` of ``type_b`` (either order if spatial)."""
    rtype, type_a, type_b = pred
    spatial = kind is RelationKind.SPATIAL

    def find(ctx: GuardContext, first_only: bool) -> list[tuple[str, str]]:
        types = ctx.entity_types
        found: list[tuple[str, str]] = []
        for r, a, b in ctx.graph.relations:
            if r != rtype:
                continue
            ta, tb = types.get(a), types.get(b)
            if ta is None or tb is None:
                raise Unknown(f"entity {a if ta is None else b!r} in relation {rtype!r} has no type")
            if ((type_a is None or ta == type_a) and (type_b is None or tb == type_b)) or (
                spatial and (type_a is None or tb == type_a) and (type_b is None or ta == type_b)
            ):
                found.append((a, b))
                if first_only:
                    break
        return found

    return find


# ------------------------------------------------------------------------------------------------- explain


def explain_terms(compiled: Compiled, root: Node, ctx: GuardContext, value: bool) -> list[str]:
    """Why the condition ``root`` of ``compiled`` has ``value`` in ``ctx``: the sub-expressions that decided it,
    as ``worker_robot_distance = 0.5 m < 1.065 m``."""
    return _Explainer(compiled, ctx).why(root, value)


class _Explainer:
    def __init__(self, compiled: Compiled, ctx: GuardContext) -> None:
        self.compiled = compiled
        self.ctx = ctx
        self.text = compiled.text

    def value(self, node: Node) -> tuple[bool, Any]:
        try:
            return True, self.compiled.fns[node](self.ctx)
        except Unknown as err:
            return False, err.reason

    def show(self, node: Node, value: Any) -> str:
        shown = _format(value, self.compiled.checked.types.get(node, DIMENSIONLESS))
        src = self.text[node.start : node.end].strip()
        if isinstance(node, (Num, Bool)) or len(src) > 30:
            return shown
        return f"{src} = {shown}"

    def why(self, node: Node, value: bool) -> list[str]:
        text = self.text
        if isinstance(node, Not):
            return self.why(node.operand, not value)
        if isinstance(node, Logic):
            # a false 'and' is decided by its false operands, a false 'or' by all of them (and the converse)
            terms: list[str] = []
            for operand in node.operands:
                known, got = self.value(operand)
                if known and bool(got) is value:
                    terms.extend(self.why(operand, value))
            return terms
        if isinstance(node, Compare):
            terms = []
            for (op, _), left, right in zip(node.ops, node.operands, node.operands[1:]):
                (_, a), (_, b) = self.value(left), self.value(right)
                holds = CMP_OPS[op](a, b)
                if holds is value:
                    shown_op = op if value else _NEGATED[op]
                    terms.append(f"{self.show(left, a)} {shown_op} {self.show(right, b)}")
                    if not value:
                        break
            return terms
        if isinstance(node, Call) and node in self.compiled.finds:
            src = text[node.start : node.end].strip()
            if not value:
                return [f"{src} is false"]
            a, b = self.compiled.finds[node](self.ctx, True)[0]
            pred = self.compiled.checked.preds.get(node)
            return [f"{src} is true: {a} {pred[0] if pred else ''} {b}"]
        if isinstance(node, Bool):
            return [f"the constant {'true' if value else 'false'}"]
        return [f"{text[node.start:node.end].strip()} is {'true' if value else 'false'}"]


def _format(value: Any, ty: Type) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return format_quantity(float(value), ty if isinstance(ty, Dim) else DIMENSIONLESS)
    return repr(value)

