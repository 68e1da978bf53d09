"""Guard conditions in YAML: a small expression language over monitored variables and relation predicates.

People write guards; learned transitions run only while the guards attached to them hold. See ``docs/guards.md``.
A guard file has ``parameters`` (named quantities with units), ``guards`` (name → ``expr`` and ``description``),
optional ``predicates`` (function name → relation type) and ``attach`` (behaviour or transition → guard names)::

    guards = load_guards("guards.yaml", schema)      # every problem in the file, as FILE:LINE:COL, at once
    guards.evaluate("separation", GuardContext(variables, graph, entity_types))
    guards.explain("separation", context)            # separation: false: worker_robot_distance = 0.8 m < 1.065 m

Expressions are read by the hand-written tokenizer and recursive-descent parser below and run as a tree of
closures; nothing is ever passed to ``eval``, ``exec`` or ``compile``. Units are checked before anything runs and
every number is converted to SI. Nothing here knows of panels: variables, entity types and relation types come
from the :class:`GuardSchema` the policy provides.

At run time a guard is evaluated in three-valued (Kleene) logic: a missing or NaN variable, an entity without a
type or a division by zero makes its sub-expression *unknown*; ``true or unknown`` is true, ``false and unknown``
is false, and a guard whose value is unknown is **false** (fail safe), with the reason in :meth:`GuardSet.explain`.
"""

from __future__ import annotations

import argparse
import difflib
import operator
import os
import re
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Union

import yaml

from executive.units import DIMENSIONLESS, UNITS, Dim, UnitError, describe_dim, format_quantity, parse_unit
from executive.world import RelationKind, SemanticGraph

FORMAT_VERSION = 1
KEYWORDS = frozenset({"and", "or", "not", "true", "false"})
ANY_TYPE = "any"
"""In an entity-type position, matches an entity of any type: ``holds(robot, any)``."""
DEFAULT_PREDICATES: Mapping[str, str] = {"holds": "holding"}
"""Predicate names that are not themselves relation types. Any relation type is also a predicate of its own name
(``contact(worker, panel)``, ``fixed(nail, panel)``); a file's ``predicates:`` section adds more."""
BUILTINS = frozenset({"relation", "count", "abs", "min", "max"})
TOP_KEYS = ("version", "parameters", "predicates", "guards", "attach")
GUARD_KEYS = ("expr", "description", "check")
GUARD_CHECKS = ("always", "start")
ATTACH_KEYS = ("behaviours", "transitions")
MAX_DEPTH = 50
"""Nesting of parentheses, calls, 'not' and unary minus; deeper expressions are refused, not recursed into."""
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


# ------------------------------------------------------------------------------------------------ public types


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a guard file. ``line`` and ``col`` count from 1."""

    path: str
    line: int
    col: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}: {self.message}"


class GuardError(ValueError):
    """A guard file that cannot be used; ``problems`` lists every problem found, one ``FILE:LINE:COL: ...`` each."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = sorted(problems, key=lambda p: (p.path, p.line, p.col))
        shown = "\n".join(str(p) for p in self.problems[:50])
        more = f"\n... and {len(self.problems) - 50} more" if len(self.problems) > 50 else ""
        super().__init__(f"{len(self.problems)} problem(s) in guards:\n{shown}{more}")


@dataclass(frozen=True)
class GuardSchema:
    """What a policy can be asked about: monitored variables (name → unit such as ``m``, ``m/s``, ``count``), entity
    types, relation types, behaviour names and transition ids."""

    variables: Mapping[str, str]
    entity_types: AbstractSet[str]
    relation_types: Mapping[str, RelationKind]
    behaviours: AbstractSet[str]
    transitions: AbstractSet[str]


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


# ----------------------------------------------------------------------------------------------- tokenizer

_TOKEN = re.compile(
    r"""(?P<ws>\s+)
      | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
      | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<string>"[^"\n]*"|'[^'\n]*')
      | (?P<op><=|>=|==|!=|<|>|\+|-|\*|/|\(|\)|,|\^)""",
    re.VERBOSE,
)
_BAD_CHARS = {
    ".": "'.' (attribute access) is not part of the guard language; expected an operator such as + - * / < and",
    "[": "subscripts '[...]' are not part of the guard language; expected an operator or ')'",
    "]": "subscripts '[...]' are not part of the guard language; expected an operator or ')'",
    "=": "'=' is not a comparison; expected '==' (or <=, >=, !=)",
    "!": "'!' is not an operator; expected 'not' or '!='",
    "&": "'&' is not an operator; expected 'and'",
    "|": "'|' is not an operator; expected 'or'",
    "%": "'%' is not an operator; expected + - * /",
    "{": "'{' is not part of the guard language; expected '('",
    ":": "':' is not part of the guard language (quote the whole expr in YAML if it holds ': ')",
}


@dataclass(frozen=True)
class _Token:
    kind: str  # number, name, string, op, end
    text: str
    start: int
    end: int


class _SyntaxProblem(Exception):
    def __init__(self, col: int, message: str) -> None:
        super().__init__(message)
        self.col = col
        self.message = message


def _tokenize(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            char = text[pos]
            if char in "\"'":
                raise _SyntaxProblem(pos, f"unterminated string; expected a closing {char} on the same line")
            message = _BAD_CHARS.get(char, f"unexpected character {char!r}; expected a name, number or operator")
            raise _SyntaxProblem(pos, message)
        kind = match.lastgroup
        assert kind is not None
        if kind != "ws":
            if kind == "name" and match.group().startswith("__"):
                raise _SyntaxProblem(pos, f"names starting with '__' are not allowed ({match.group()!r})")
            if kind == "op" and match.group() == "*" and text.startswith("**", pos):
                raise _SyntaxProblem(pos, "'**' is not an operator; expected '*' (powers only in units: m/s^2)")
            tokens.append(_Token(kind, match.group(), pos, match.end()))
        pos = match.end()
    tokens.append(_Token("end", "", len(text), len(text)))
    return tokens


# ------------------------------------------------------------------------------------------------ syntax tree

_BOOL = "bool"
_NUMBER = "number"  # a number whose unit cannot be known (no schema)
_ERROR = "error"  # a sub-expression already reported; compatible with everything
_Type = Union[Dim, str]


@dataclass(eq=False)
class _Node:
    start: int
    end: int
    ty: _Type = field(default=_ERROR, init=False)
    fn: Callable[[GuardContext], Any] = field(default=None, init=False, repr=False)  # type: ignore[assignment]


@dataclass(eq=False)
class _Num(_Node):
    value: float = 0.0
    dim: Dim = DIMENSIONLESS


@dataclass(eq=False)
class _Str(_Node):
    value: str = ""


@dataclass(eq=False)
class _Bool(_Node):
    value: bool = False


@dataclass(eq=False)
class _Name(_Node):
    name: str = ""


@dataclass(eq=False)
class _Call(_Node):
    func: str = ""
    args: list[_Node] = field(default_factory=list)
    # filled by the checker for relation predicates: (relation type, type a, type b), None = any type
    pred: tuple[str, str | None, str | None] | None = None
    # filled by the compiler for relation predicates: the relations that match, for count() and explain
    find: Callable[[GuardContext, bool], list[tuple[str, str]]] | None = field(default=None, repr=False)


@dataclass(eq=False)
class _Neg(_Node):
    operand: _Node = None  # type: ignore[assignment]


@dataclass(eq=False)
class _Arith(_Node):
    op: str = "+"
    op_col: int = 0
    left: _Node = None  # type: ignore[assignment]
    right: _Node = None  # type: ignore[assignment]


@dataclass(eq=False)
class _Compare(_Node):
    ops: list[tuple[str, int]] = field(default_factory=list)  # (operator, column)
    operands: list[_Node] = field(default_factory=list)


@dataclass(eq=False)
class _Logic(_Node):
    op: str = "and"
    op_cols: list[int] = field(default_factory=list)
    operands: list[_Node] = field(default_factory=list)


@dataclass(eq=False)
class _Not(_Node):
    operand: _Node = None  # type: ignore[assignment]


# --------------------------------------------------------------------------------------------------- parser

_COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")


def _describe(token: _Token) -> str:
    if token.kind == "end":
        return "end of expression"
    return f"{token.text!r}"


def _unexpected(token: _Token, expected: str) -> _SyntaxProblem:
    if token.kind == "op" and token.text == "^":
        return _SyntaxProblem(token.start, "'^' is only for unit exponents (m/s^2); expected " + expected)
    return _SyntaxProblem(token.start, f"unexpected {_describe(token)}; expected {expected}")


class _Parser:
    """Recursive descent, lowest precedence first: or, and, not, comparison (chained), + -, * /, unary -, atoms."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    def enter(self, token: _Token) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _SyntaxProblem(token.start, f"expression nested too deeply; expected at most {MAX_DEPTH} levels")

    def parse(self) -> _Node:
        if self.peek().kind == "end":
            raise _SyntaxProblem(0, "empty expression; expected a condition such as x < 2 m")
        node = self.or_expr()
        token = self.peek()
        if token.kind != "end":
            raise _unexpected(token, "an operator or the end of the expression")
        return node

    def peek(self, ahead: int = 0) -> _Token:
        return self.tokens[min(self.i + ahead, len(self.tokens) - 1)]

    def take(self) -> _Token:
        token = self.tokens[self.i]
        self.i = min(self.i + 1, len(self.tokens) - 1)
        return token

    def at(self, kind: str, *texts: str) -> bool:
        token = self.peek()
        return token.kind == kind and (not texts or token.text in texts)

    def expect_op(self, text: str, what: str) -> _Token:
        token = self.peek()
        if token.kind != "op" or token.text != text:
            raise _unexpected(token, what)
        return self.take()

    def _logic(self, word: str, sub: Callable[[], _Node]) -> _Node:
        first = sub()
        operands, cols = [first], []
        while self.at("name", word):
            cols.append(self.take().start)
            operands.append(sub())
        if len(operands) == 1:
            return first
        return _Logic(first.start, operands[-1].end, op=word, op_cols=cols, operands=operands)

    def or_expr(self) -> _Node:
        return self._logic("or", self.and_expr)

    def and_expr(self) -> _Node:
        return self._logic("and", self.not_expr)

    def not_expr(self) -> _Node:
        if self.at("name", "not"):
            self.enter(self.peek())
            start = self.take().start
            operand = self.not_expr()
            self.depth -= 1
            return _Not(start, operand.end, operand=operand)
        return self.comparison()

    def comparison(self) -> _Node:
        first = self.sum()
        operands, ops = [first], []
        while self.at("op", *_COMPARISONS):
            token = self.take()
            ops.append((token.text, token.start))
            operands.append(self.sum())
        if not ops:
            return first
        return _Compare(first.start, operands[-1].end, ops=ops, operands=operands)

    def sum(self) -> _Node:
        left = self.term()
        while self.at("op", "+", "-"):
            token = self.take()
            right = self.term()
            left = _Arith(left.start, right.end, op=token.text, op_col=token.start, left=left, right=right)
        return left

    def term(self) -> _Node:
        left = self.unary()
        while self.at("op", "*", "/"):
            token = self.take()
            right = self.unary()
            left = _Arith(left.start, right.end, op=token.text, op_col=token.start, left=left, right=right)
        return left

    def unary(self) -> _Node:
        if self.at("op", "-", "+"):
            self.enter(self.peek())
            token = self.take()
            operand = self.unary()
            self.depth -= 1
            if token.text == "+":
                operand.start = token.start
                return operand
            return _Neg(token.start, operand.end, operand=operand)
        return self.atom()

    def atom(self) -> _Node:
        token = self.peek()
        if token.kind == "number":
            self.take()
            return self.quantity(token)
        if token.kind == "string":
            self.take()
            return _Str(token.start, token.end, value=token.text[1:-1])
        if token.kind == "op" and token.text == "(":
            self.enter(token)
            self.take()
            inner = self.or_expr()
            close = self.expect_op(")", "')' to close the '(' at column " + str(token.start + 1))
            self.depth -= 1
            inner.start, inner.end = token.start, close.end
            return inner
        if token.kind == "name":
            if token.text in ("true", "false"):
                self.take()
                return _Bool(token.start, token.end, value=token.text == "true")
            if token.text in KEYWORDS:
                raise _SyntaxProblem(token.start, f"unexpected {token.text!r}; expected a value before it")
            self.take()
            if self.at("op", "("):
                return self.call(token)
            return _Name(token.start, token.end, name=token.text)
        if token.kind == "op" and token.text == "^":
            raise _SyntaxProblem(token.start, "'^' is only for unit exponents (m/s^2); expected a value")
        raise _SyntaxProblem(token.start, f"unexpected {_describe(token)}; expected a number, name or '('")

    def call(self, name: _Token) -> _Node:
        self.enter(self.take())  # (
        args: list[_Node] = []
        if not self.at("op", ")"):
            args.append(self.or_expr())
            while self.at("op", ","):
                self.take()
                args.append(self.or_expr())
        close = self.expect_op(")", f"',' or ')' in the call to {name.text}()")
        self.depth -= 1
        return _Call(name.start, close.end, func=name.text, args=args)

    def quantity(self, number: _Token) -> _Node:
        """A number and an optional unit: ``2``, ``1.5 m``, ``200 mm``, ``1.6 m/s``, ``9.81 m/s^2``."""
        value = float(number.text)
        first = self.peek()
        if first.kind != "name" or first.text in KEYWORDS:
            return _Num(number.start, number.end, value=value, dim=DIMENSIONLESS)
        if first.text not in UNITS:
            close = difflib.get_close_matches(first.text, list(UNITS), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise _SyntaxProblem(
                first.start,
                f"unknown unit {first.text!r} after the number {number.text}; {hint}expected one of "
                f"{', '.join(UNITS)} (or an operator between the number and the name)",
            )
        end = self.unit_factor()
        while (
            self.at("op", "*", "/")
            and self.peek(1).kind == "name"
            and self.peek(1).text in UNITS
            and not (self.peek(2).kind == "op" and self.peek(2).text == "(")
        ):
            self.take()
            end = self.unit_factor()
        unit_text = self.text[first.start : end]
        try:
            unit = parse_unit(unit_text)
        except UnitError as err:
            raise _SyntaxProblem(first.start, str(err)) from None
        return _Num(number.start, end, value=value * unit.scale, dim=unit.dim)

    def unit_factor(self) -> int:
        end = self.take().end
        if self.at("op", "^"):
            self.take()
            if self.at("op", "-"):
                self.take()
            token = self.peek()
            if token.kind != "number" or not token.text.isdigit():
                raise _SyntaxProblem(token.start, f"unexpected {_describe(token)}; expected an integer exponent")
            end = self.take().end
        return end


# -------------------------------------------------------------------------------------------------- checker


def _suggest(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, sorted(set(known)), n=3, cutoff=0.6)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


def _type_name(ty: _Type) -> str:
    if ty == _BOOL:
        return "a condition"
    if isinstance(ty, Dim):
        return f"a number in {describe_dim(ty)}" if ty != DIMENSIONLESS else "a plain number"
    return "a number"


class _Checker:
    """Names, arities, types and units of one expression; annotates every node with ``ty``."""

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
        self.schema = schema
        self.parameters = parameters
        self.variable_dims = variable_dims
        self.predicates = predicates
        self.report = report

    def check(self, node: _Node) -> _Type:
        ty = self._check(node)
        node.ty = ty
        return ty

    def _check(self, node: _Node) -> _Type:
        if isinstance(node, _Num):
            return node.dim
        if isinstance(node, _Bool):
            return _BOOL
        if isinstance(node, _Str):
            self.report(node.start, "a string is only allowed as the relation type of relation() or count()")
            return _ERROR
        if isinstance(node, _Name):
            return self.name(node)
        if isinstance(node, _Neg):
            ty = self.check(node.operand)
            if ty == _BOOL:
                self.report(node.start, "'-' applied to a condition; expected a number")
                return _ERROR
            return ty
        if isinstance(node, _Arith):
            return self.arith(node)
        if isinstance(node, _Compare):
            return self.compare(node)
        if isinstance(node, _Logic):
            for operand in node.operands:
                ty = self.check(operand)
                if ty not in (_BOOL, _ERROR):
                    self.report(
                        operand.start,
                        f"'{node.op}' needs conditions; found {_type_name(ty)}; expected a comparison or predicate",
                    )
            return _BOOL
        if isinstance(node, _Not):
            ty = self.check(node.operand)
            if ty not in (_BOOL, _ERROR):
                self.report(node.start, f"'not' needs a condition; found {_type_name(ty)}")
            return _BOOL
        if isinstance(node, _Call):
            return self.call(node)
        raise AssertionError(f"unhandled node {node!r}")

    def name(self, node: _Name) -> _Type:
        if node.name in self.parameters:
            return self.parameters[node.name][1]
        if node.name in self.variable_dims:
            return self.variable_dims[node.name]
        if self.schema is None or node.name in self.broken:
            return _ERROR if node.name in self.broken else _NUMBER
            return _NUMBER
        if node.name in self.schema.entity_types or node.name == ANY_TYPE:
            self.report(
                node.start,
                f"{node.name!r} is an entity type, not a variable; expected it only as an argument of a relation "
                "predicate such as holds(worker, panel)",
            )
            return _ERROR
        known = [*self.variable_dims, *self.parameters]
        self.report(
            node.start,
            f"unknown variable {node.name!r}{_suggest(node.name, known)}; expected a monitored variable "
            f"({', '.join(sorted(self.variable_dims)) or 'none declared'}) or a parameter",
        )
        return _ERROR

    def numeric(self, node: _Node, what: str) -> _Type:
        ty = self.check(node)
        if ty == _BOOL:
            self.report(node.start, f"{what} needs a number; found a condition")
            return _ERROR
        return ty

    def arith(self, node: _Arith) -> _Type:
        left = self.numeric(node.left, f"'{node.op}'")
        right = self.numeric(node.right, f"'{node.op}'")
        if not isinstance(left, Dim) or not isinstance(right, Dim):
            return _ERROR if _ERROR in (left, right) else _NUMBER
        if node.op == "*":
            return left * right
        if node.op == "/":
            return left / right
        if left != right:
            self.report(node.op_col, _unit_mismatch("add or subtract", left, right, node.left, node.right))
            return _ERROR
        return left

    def compare(self, node: _Compare) -> _Type:
        types = [self.check(operand) for operand in node.operands]
        for (op, col), (lnode, rnode), (left, right) in zip(
            node.ops, zip(node.operands, node.operands[1:]), zip(types, types[1:])
        ):
            if _ERROR in (left, right):
                continue
            if left == _BOOL or right == _BOOL:
                if op in ("==", "!=") and left == right:
                    continue
                self.report(col, f"'{op}' compares {_type_name(left)} with {_type_name(right)}; expected two numbers")
                continue
            if isinstance(left, Dim) and isinstance(right, Dim) and left != right:
                self.report(col, _unit_mismatch("compare", left, right, lnode, rnode))
        return _BOOL

    def call(self, node: _Call) -> _Type:
        func, args = node.func, node.args
        if func in self.broken:
            return _BOOL
        if func in ("abs", "min", "max"):
            if func == "abs" and len(args) != 1:
                self.report(node.start, f"abs() takes 1 argument, got {len(args)}; expected abs(x)")
                return _ERROR
            if func != "abs" and len(args) < 2:
                self.report(node.start, f"{func}() takes 2 or more arguments, got {len(args)}")
                return _ERROR
            types = [self.numeric(arg, f"{func}()") for arg in args]
            if _ERROR in types:
                return _ERROR
            dims = [t for t in types if isinstance(t, Dim)]
            if any(d != dims[0] for d in dims):
                self.report(
                    node.start,
                    f"{func}() mixes units {', '.join(describe_dim(d) for d in dims)}; expected one unit",
                )
                return _ERROR
            return dims[0] if len(dims) == len(types) else _NUMBER
        if func in ("relation", "count"):
            if len(args) != 3:
                self.report(
                    node.start,
                    f"{func}() takes 3 arguments, got {len(args)}; expected {func}(\"relation_type\", type_a, type_b)",
                )
                return _ERROR
            rtype = self.relation_type(args[0], func)
            ends = [self.entity_type(arg, func) for arg in args[1:]]
            if rtype is not None and None not in ends:
                node.pred = (rtype, _wild(ends[0]), _wild(ends[1]))
            return _BOOL if func == "relation" else DIMENSIONLESS
        rtype = self.predicates.get(func)
        if rtype is None and (self.schema is None or func in self.schema.relation_types):
            rtype = func
        if rtype is None:
            assert self.schema is not None
            known = [*BUILTINS, *self.predicates, *self.schema.relation_types]
            self.report(
                node.start,
                f"unknown function {func!r}{_suggest(func, known)}; expected one of {', '.join(sorted(set(known)))}",
            )
            return _ERROR
        if len(args) != 2:
            self.report(
                node.start, f"{func}() takes 2 arguments, got {len(args)}; expected {func}(type_a, type_b)"
            )
            return _ERROR
        ends = [self.entity_type(arg, func) for arg in args]
        if None not in ends:
            node.pred = (rtype, _wild(ends[0]), _wild(ends[1]))
        return _BOOL

    def relation_type(self, arg: _Node, func: str) -> str | None:
        if not isinstance(arg, (_Str, _Name)):
            self.report(arg.start, f"expected a relation type such as \"holding\" as the first argument of {func}()")
            return None
        name = arg.value if isinstance(arg, _Str) else arg.name
        if self.schema is not None and name not in self.schema.relation_types:
            known = self.schema.relation_types
            self.report(
                arg.start,
                f"unknown relation type {name!r}{_suggest(name, known)}; expected one of {', '.join(sorted(known))}",
            )
            return None
        return name

    def entity_type(self, arg: _Node, func: str) -> str | None:
        if not isinstance(arg, (_Str, _Name)):
            self.report(arg.start, f"expected an entity type such as worker (or any) as an argument of {func}()")
            return None
        name = arg.value if isinstance(arg, _Str) else arg.name
        if self.schema is not None and name != ANY_TYPE and name not in self.schema.entity_types:
            known = self.schema.entity_types
            self.report(
                arg.start,
                f"unknown entity type {name!r}{_suggest(name, known)}; expected one of "
                f"{', '.join(sorted(known))} or any",
            )
            return None
        return name


def _wild(name: str | None) -> str | None:
    return None if name == ANY_TYPE else name


def _unit_mismatch(verb: str, left: Dim, right: Dim, lnode: _Node, rnode: _Node) -> str:
    message = f"cannot {verb} {describe_dim(left)} and {describe_dim(right)}; expected both sides in the same unit"
    for node, other in ((rnode, left), (lnode, right)):
        if isinstance(node, _Num) and node.dim == DIMENSIONLESS and other != DIMENSIONLESS:
            message += f" (write the unit: {format_quantity(node.value, other)})"
            break
    return message


def _constant(node: _Node) -> tuple[float, Dim]:
    """The value of a parameter: numbers with units and arithmetic only."""
    if isinstance(node, _Num):
        return node.value, node.dim
    if isinstance(node, _Neg):
        value, dim = _constant(node.operand)
        return -value, dim
    if isinstance(node, _Arith):
        (lv, ld), (rv, rd) = _constant(node.left), _constant(node.right)
        if node.op == "*":
            return lv * rv, ld * rd
        if node.op == "/":
            if rv == 0:
                raise _SyntaxProblem(node.op_col, "division by zero")
            return lv / rv, ld / rd
        if ld != rd:
            raise _SyntaxProblem(node.op_col, _unit_mismatch("add or subtract", ld, rd, node.left, node.right))
        return (lv + rv if node.op == "+" else lv - rv), ld
    raise _SyntaxProblem(
        node.start, "a parameter must be a number with a unit (1.6 m/s); expected no names, calls or conditions"
    )


# ------------------------------------------------------------------------------------------------- compiler


class _Unknown(Exception):
    """A sub-expression whose value cannot be known at this tick (missing variable, ...)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


_CMP_OPS: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}
_NEGATED = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}


def _compile(node: _Node, parameters: Mapping[str, tuple[float, Dim]], scales: Mapping[str, float],
             kinds: Mapping[str, RelationKind], text: str) -> Callable[[GuardContext], Any]:
    """Turn a checked node (and all below it) into closures; each node keeps its own in ``fn`` for explain."""

    def sub(child: _Node) -> Callable[[GuardContext], Any]:
        return _compile(child, parameters, scales, kinds, text)

    fn: Callable[[GuardContext], Any]
    if isinstance(node, (_Num, _Bool)):
        const = node.value

        def fn(ctx: GuardContext) -> Any:
            return const

    elif isinstance(node, _Name):
        fn = _compile_name(node.name, parameters, scales)
    elif isinstance(node, _Neg):
        operand = sub(node.operand)

        def fn(ctx: GuardContext) -> Any:
            return -operand(ctx)

    elif isinstance(node, _Arith):
        fn = _compile_arith(node.op, sub(node.left), sub(node.right), text[node.start : node.end])
    elif isinstance(node, _Compare):
        fn = _compile_compare(node.ops, [sub(o) for o in node.operands], text[node.start : node.end])
    elif isinstance(node, _Logic):
        fn = _compile_logic(node.op, [sub(o) for o in node.operands])
    elif isinstance(node, _Not):
        operand = sub(node.operand)

        def fn(ctx: GuardContext) -> Any:
            return not operand(ctx)

    elif isinstance(node, _Call):
        fn = _compile_call(node, [sub(a) for a in node.args] if node.pred is None else [], kinds)
    else:
        raise AssertionError(f"cannot compile {node!r}")
    node.fn = fn
    return fn


def _compile_name(name: str, parameters: Mapping[str, tuple[float, Dim]],
                  scales: Mapping[str, float]) -> Callable[[GuardContext], Any]:
    if name in parameters:
        const = parameters[name][0]
        return lambda ctx: const
    scale = scales.get(name, 1.0)

    def fn(ctx: GuardContext) -> Any:
        try:
            value = ctx.variables[name]
        except KeyError:
            raise _Unknown(f"variable {name!r} is missing") from None
        if value is None or value != value:
            raise _Unknown(f"variable {name!r} is {value!r}")
        return value if scale == 1.0 else value * scale

    return fn


def _compile_arith(op: str, left: Callable[[GuardContext], Any], right: Callable[[GuardContext], Any],
                   src: str) -> Callable[[GuardContext], Any]:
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
            raise _Unknown(f"division by zero in {src}") from None

    return divide


def _compile_compare(ops: list[tuple[str, int]], operands: list[Callable[[GuardContext], Any]],
                     src: str) -> Callable[[GuardContext], Any]:
    def nan(value: Any) -> bool:
        return bool(value != value)

    if len(ops) == 1:
        cmp, left, right = _CMP_OPS[ops[0][0]], operands[0], operands[1]

        def single(ctx: GuardContext) -> Any:
            a, b = left(ctx), right(ctx)
            if a != a or b != b:
                raise _Unknown(f"NaN in {src}")
            return cmp(a, b)

        return single
    cmps = [_CMP_OPS[op] for op, _ in ops]

    def chained(ctx: GuardContext) -> Any:
        a = operands[0](ctx)
        for cmp, right in zip(cmps, operands[1:]):
            b = right(ctx)
            if nan(a) or nan(b):
                raise _Unknown(f"NaN in {src}")
            if not cmp(a, b):
                return False
            a = b
        return True

    return chained


def _compile_logic(op: str, operands: list[Callable[[GuardContext], Any]]) -> Callable[[GuardContext], Any]:
    # Kleene logic: an unknown operand is re-raised only if no other operand decides the result.
    decisive = op == "or"  # the operand value that decides the result

    def fn(ctx: GuardContext) -> Any:
        unknown: _Unknown | None = None
        for operand in operands:
            try:
                if bool(operand(ctx)) is decisive:
                    return decisive
            except _Unknown as err:
                unknown = unknown or err
        if unknown is not None:
            raise unknown
        return not decisive

    return fn


def _compile_call(node: _Call, args: list[Callable[[GuardContext], Any]],
                  kinds: Mapping[str, RelationKind]) -> Callable[[GuardContext], Any]:
    if node.func == "abs":
        arg = args[0]
        return lambda ctx: abs(arg(ctx))
    if node.func in ("min", "max"):
        pick = min if node.func == "min" else max
        return lambda ctx: pick(a(ctx) for a in args)
    assert node.pred is not None
    find = _matcher(*node.pred, kinds[node.pred[0]])
    node.find = find
    if node.func == "count":
        return lambda ctx: float(len(find(ctx, False)))
    return lambda ctx: bool(find(ctx, True))


def _matcher(rtype: str, type_a: str | None, type_b: str | None,
             kind: RelationKind) -> Callable[[GuardContext, bool], list[tuple[str, str]]]:
    """Relations ``(rtype, a, b)`` with ``a`` of ``type_a`` and ``b`` of ``type_b`` (either order if spatial)."""
    spatial = kind is RelationKind.SPATIAL

    def find(ctx: GuardContext, first_only: bool) -> list[tuple[str, str]]:
        types = ctx.entity_types
        found: list[tuple[str, str]] = []
        for r, a, b in ctx.graph.relations:
            if r != rtype:
                continue
            ta, tb = types.get(a), types.get(b)
            if ta is None or tb is None:
                raise _Unknown(f"entity {a if ta is None else b!r} in relation {rtype!r} has no type")
            if ((type_a is None or ta == type_a) and (type_b is None or tb == type_b)) or (
                spatial and (type_a is None or tb == type_a) and (type_b is None or ta == type_b)
            ):
                found.append((a, b))
                if first_only:
                    break
        return found

    return find


# ------------------------------------------------------------------------------------------------- explain


def _value(node: _Node, ctx: GuardContext) -> tuple[bool, Any]:
    try:
        return True, node.fn(ctx)
    except _Unknown as err:
        return False, err.reason


def _show(node: _Node, value: Any, text: str) -> str:
    shown = _format(value, node.ty)
    src = text[node.start : node.end].strip()
    if isinstance(node, (_Num, _Bool)) or len(src) > 30:
        return shown
    return f"{src} = {shown}"


def _format(value: Any, ty: _Type) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return format_quantity(float(value), ty if isinstance(ty, Dim) else DIMENSIONLESS)
    return repr(value)


def _why(node: _Node, ctx: GuardContext, text: str, value: bool) -> list[str]:
    """Why ``node`` (a condition) has ``value``: the sub-expressions that decided it."""
    if isinstance(node, _Not):
        return _why(node.operand, ctx, text, not value)
    if isinstance(node, _Logic):
        # a false 'and' is decided by its false operands, a false 'or' by all of them (and the converse)
        terms: list[str] = []
        for operand in node.operands:
            known, got = _value(operand, ctx)
            if known and bool(got) is value:
                terms.extend(_why(operand, ctx, text, value))
        return terms
    if isinstance(node, _Compare):
        terms = []
        for (op, _), left, right in zip(node.ops, node.operands, node.operands[1:]):
            (_, a), (_, b) = _value(left, ctx), _value(right, ctx)
            holds = _CMP_OPS[op](a, b)
            if holds is value:
                shown_op = op if value else _NEGATED[op]
                terms.append(f"{_show(left, a, text)} {shown_op} {_show(right, b, text)}")
                if not value:
                    break
        return terms
    if isinstance(node, _Call) and node.find is not None:
        src = text[node.start : node.end].strip()
        if not value:
            return [f"{src} is false"]
        a, b = node.find(ctx, True)[0]
        return [f"{src} is true: {a} {node.pred[0] if node.pred else ''} {b}"]
    if isinstance(node, _Bool):
        return [f"the constant {'true' if value else 'false'}"]
    return [f"{text[node.start:node.end].strip()} is {'true' if value else 'false'}"]


# ------------------------------------------------------------------------------------------------ YAML file


@dataclass(eq=False)
class _Expr:
    """One expression from the file with the YAML scalar it came from, to place errors in the file."""

    text: str
    node: _Node | None
    position: Callable[[int], tuple[int, int]]


@dataclass(eq=False)
class Guard:
    name: str
    expr: str
    description: str
    line: int
    """The line of the guard's ``expr`` in the file."""
    _expr: _Expr = field(repr=False)
    check: str = "always"
    """``always``: must hold while the behaviour runs (it is halted when it turns false); ``start``: must hold
    for the behaviour to start (a precondition; e.g. nails before a release, which may not be undone)."""


def _scalar_position(node: yaml.ScalarNode, lines: Sequence[str]) -> Callable[[int], tuple[int, int]]:
    """Map an index into a scalar's value to a (line, column) of the file, both from 1.

    Exact for one-line plain and quoted scalars (without escapes) and for block scalars (``|`` and ``>``) and
    multi-line plain scalars whose lines are joined by one character; otherwise the scalar's start."""
    start, end = node.start_mark, node.end_mark
    fallback = (start.line + 1, start.column + 1)
    quoted = 1 if node.style in ("'", '"') else 0
    if start.line == end.line and node.style in (None, "'", '"'):
        return lambda i: (start.line + 1, start.column + quoted + i + 1)
    segments: list[tuple[int, int, str]] = []  # (line from 0, column from 0, text)
    block = node.style in ("|", ">")
    indent: int | None = None
    for number in range(start.line + 1 if block else start.line, min(end.line + 1, len(lines))):
        raw = lines[number]
        if not raw.strip():
            continue
        col = len(raw) - len(raw.lstrip())
        if block:  # a block keeps the indentation beyond its first line's
            if indent is None:
                indent = col
            if col < indent:
                break
            col = indent
        elif number == start.line:
            col = start.column + quoted
        content = raw[col:].rstrip()
        if number == end.line and not block:
            content = raw[col : max(col, end.column - quoted)].rstrip()
        if content:
            segments.append((number, col, content))

    def position(index: int) -> tuple[int, int]:
        consumed = 0
        for number, col, content in segments:
            if index <= consumed + len(content):
                if node.value[consumed : consumed + len(content)] != content:
                    return fallback
                return number + 1, col + (index - consumed) + 1
            consumed += len(content) + 1
        return fallback

    return position


class _Problems:
    def __init__(self, path: str) -> None:
        self.path = path
        self.items: list[Problem] = []

    def at(self, node: yaml.Node, message: str) -> None:
        self.items.append(Problem(self.path, node.start_mark.line + 1, node.start_mark.column + 1, message))

    def add(self, line: int, col: int, message: str) -> None:
        self.items.append(Problem(self.path, line, col, message))


def _mapping(node: yaml.Node, what: str, problems: _Problems) -> list[tuple[yaml.ScalarNode, yaml.Node]]:
    """The (key, value) pairs of a mapping node; reports non-mappings, non-scalar and duplicate keys."""
    if isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null":
        return []
    if not isinstance(node, yaml.MappingNode):
        problems.at(node, f"{what} is not a mapping; expected 'name: value' lines")
        return []
    pairs: list[tuple[yaml.ScalarNode, yaml.Node]] = []
    seen: set[str] = set()
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            problems.at(key, f"a key in {what} is not a plain name")
            continue
        if key.value in seen:
            problems.at(key, f"{key.value!r} appears twice in {what}; expected each name once")
            continue
        seen.add(key.value)
        pairs.append((key, value))
    return pairs


def _unknown_key(key: yaml.ScalarNode, known: Sequence[str], where: str, problems: _Problems) -> None:
    problems.at(
        key, f"unknown key {key.value!r} in {where}{_suggest(key.value, known)}; expected one of {', '.join(known)}"
    )


def _text(node: yaml.Node, what: str, problems: _Problems) -> str | None:
    if not isinstance(node, yaml.ScalarNode) or node.tag == "tag:yaml.org,2002:null":
        problems.at(node, f"{what} is missing or not a single value; expected text")
        return None
    return str(node.value)


def _parse_expr(node: yaml.ScalarNode, lines: Sequence[str], problems: _Problems) -> _Expr:
    text = str(node.value)
    position = _scalar_position(node, lines)
    try:
        parsed: _Node | None = _Parser(text).parse()
    except _SyntaxProblem as err:
        line, col = position(err.col)
        problems.add(line, col, err.message)
        parsed = None
    return _Expr(text, parsed, position)


# ------------------------------------------------------------------------------------------------- guard set


class GuardSet:
    """The guards of one file. Build with :func:`load_guards`; :meth:`check` against a policy's schema before
    :meth:`evaluate`."""

    def __init__(
        self,
        path: str,
        parameters: Mapping[str, tuple[float, Dim]],
        predicates: Mapping[str, str],
        guards: Mapping[str, Guard],
        behaviour_guards: Mapping[str, tuple[str, ...]],
        transition_guards: Mapping[str, tuple[str, ...]],
        nodes: _FileNodes,
    ) -> None:
        self.path = path
        self.parameters = dict(parameters)
        """Name → (value in SI, dimension)."""
        self.predicates = {**DEFAULT_PREDICATES, **predicates}
        """Predicate function name → relation type."""
        self.guards = dict(guards)
        self.behaviour_guards = dict(behaviour_guards)
        self.transition_guards = dict(transition_guards)
        self._nodes = nodes
        self._compiled: dict[str, Callable[[GuardContext], Any]] | None = None

    def __len__(self) -> int:
        return len(self.guards)

    def __contains__(self, name: object) -> bool:
        return name in self.guards

    # -------------------------------------------------------------------- checking

    def problems(self, schema: GuardSchema | None) -> list[Problem]:
        """Every name, arity and unit problem against ``schema``; with ``None``, units of literals and parameters
        only (variables and predicates are then taken on trust)."""
        problems = _Problems(self.path)
        broken = set(self._nodes.broken)
        variable_dims: dict[str, Dim] = {}
        if schema is not None:
            for name, unit in schema.variables.items():
                try:
                    variable_dims[name] = parse_unit(unit).dim
                except UnitError as err:
                    problems.add(1, 1, f"the policy's variable {name!r} has unit {unit!r}: {err}")
            for name, key in self._nodes.parameter_keys.items():
                if name in schema.variables:
                    problems.at(key, f"parameter {name!r} has the name of a monitored variable; expected a new name")
            for name, (key, rtype) in self._nodes.predicate_keys.items():
                if rtype not in schema.relation_types:
                    broken.add(name)
                    problems.at(
                        key,
                        f"predicate {name!r} tests relation type {rtype!r}, which the policy does not declare"
                        f"{_suggest(rtype, schema.relation_types)}; expected one of "
                        f"{', '.join(sorted(schema.relation_types))}",
                    )
        predicates = {k: v for k, v in self.predicates.items() if schema is None or v in schema.relation_types}
        for guard in self.guards.values():
            expr = guard._expr
            if expr.node is None:
                continue

            def report(col: int, message: str, expr: _Expr = expr) -> None:
                line, column = expr.position(col)
                problems.add(line, column, message)

            checker = _Checker(schema, self.parameters, variable_dims, predicates, report, broken)
            ty = checker.check(expr.node)
            if ty not in (_BOOL, _ERROR):
                report(expr.node.start, f"guard {guard.name!r} is {_type_name(ty)}; expected a condition (x < 2 m)")
        if schema is not None:
            for kind, known, keys in (
                ("behaviour", schema.behaviours, self._nodes.behaviour_keys),
                ("transition", schema.transitions, self._nodes.transition_keys),
            ):
                for name, key in keys.items():
                    if name not in known:
                        problems.at(
                            key,
                            f"unknown {kind} {name!r}{_suggest(name, known)}; expected one of "
                            f"{', '.join(sorted(known)) or '(none in the policy)'}",
                        )
        return problems.items

    def check(self, schema: GuardSchema) -> GuardSet:
        """Check every guard against ``schema`` and make the set ready to evaluate; raises :class:`GuardError`
        listing every problem. Returns ``self``."""
        found = self.problems(schema)
        if found:
            raise GuardError(found)
        scales = {name: parse_unit(unit).scale for name, unit in schema.variables.items()}
        compiled: dict[str, Callable[[GuardContext], Any]] = {}
        for name, guard in self.guards.items():
            assert guard._expr.node is not None
            compiled[name] = _compile(guard._expr.node, self.parameters, scales, schema.relation_types, guard.expr)
        self._compiled = compiled
        return self

    # -------------------------------------------------------------------- running

    def attached(self, behaviour: str | None = None, transition: str | None = None) -> tuple[str, ...]:
        """The guards that must hold for ``behaviour`` and/or ``transition``, without repeats, in file order."""
        names = [*self.behaviour_guards.get(behaviour or "", ()), *self.transition_guards.get(transition or "", ())]
        return tuple(dict.fromkeys(names))

    def _fn(self, name: str) -> Callable[[GuardContext], Any]:
        if self._compiled is None:
            raise RuntimeError(f"{self.path}: guards are not checked against a schema; call check(schema) first")
        try:
            return self._compiled[name]
        except KeyError:
            raise KeyError(f"no guard {name!r} in {self.path}; known: {', '.join(self.guards)}") from None

    def evaluate(self, name: str, context: GuardContext) -> bool:
        """The value of guard ``name``; false when it cannot be known (fail safe). Never raises on bad data."""
        fn = self._fn(name)
        try:
            return bool(fn(context))
        except (_Unknown, TypeError, ValueError, OverflowError):
            return False

    def explain(self, name: str, context: GuardContext) -> Explanation:
        """The value of guard ``name`` and, when false, the sub-expressions that made it so."""
        fn = self._fn(name)
        guard = self.guards[name]
        try:
            value = bool(fn(context))
        except _Unknown as err:
            return Explanation(name, False, (), f"{err.reason}, so the guard is false (fail safe)")
        except (TypeError, ValueError, OverflowError) as err:
            return Explanation(name, False, (), f"cannot evaluate: {err} (fail safe)")
        if value:
            return Explanation(name, True)
        assert guard._expr.node is not None
        return Explanation(name, False, tuple(_why(guard._expr.node, context, guard.expr, False)))

    def failing(self, names: Iterable[str], context: GuardContext) -> list[Explanation]:
        """Explanations of the guards among ``names`` that do not hold; empty when all hold."""
        return [self.explain(name, context) for name in names if not self.evaluate(name, context)]


@dataclass
class _FileNodes:
    """Where things are in the file, for the checks that need the schema."""

    parameter_keys: dict[str, yaml.Node] = field(default_factory=dict)
    predicate_keys: dict[str, tuple[yaml.Node, str]] = field(default_factory=dict)
    behaviour_keys: dict[str, yaml.Node] = field(default_factory=dict)
    transition_keys: dict[str, yaml.Node] = field(default_factory=dict)
    broken: set[str] = field(default_factory=set)
    """Parameters and predicates already reported as wrong: their uses are not reported again."""


def shipped_guards(policy: str) -> Path:
    """The path of the default ``guards.yaml`` shipped with policy ``policy`` (a folder of the ``policies``
    package); raises ``FileNotFoundError`` naming the shipped policies."""
    root = resources.files("policies")
    path = Path(str(root / policy / "guards.yaml"))
    if not path.is_file():
        known = sorted(p.name for p in Path(str(root)).iterdir() if (p / "guards.yaml").is_file())
        raise FileNotFoundError(f"no shipped guards for policy {policy!r}; shipped: {', '.join(known) or 'none'}")
    return path


def load_guards(path: str | os.PathLike[str], schema: GuardSchema | None = None) -> GuardSet:
    """Read and check a guard file; raises :class:`GuardError` listing every problem. With ``schema`` the set is
    also checked against it (:meth:`GuardSet.check`) and ready to evaluate."""
    path_str = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise GuardError([Problem(path_str, 1, 1, f"cannot read: {err.strerror or err}")]) from err
    except UnicodeDecodeError as err:
        raise GuardError([Problem(path_str, 1, 1, f"not UTF-8 text: {err}")]) from err
    return parse_guards(text, path_str, schema)


def parse_guards(text: str, path: str = "<string>", schema: GuardSchema | None = None) -> GuardSet:
    """:func:`load_guards` on text already read; ``path`` names it in messages."""
    problems = _Problems(path)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        raise GuardError([Problem(path, line, col, f"YAML syntax error: {err.problem or err}")]) from None
    except yaml.YAMLError as err:
        raise GuardError([Problem(path, 1, 1, f"YAML error: {err}")]) from None
    if root is None:
        raise GuardError([Problem(path, 1, 1, "empty file; expected 'version: 1' and a 'guards:' section")])
    if not isinstance(root, yaml.MappingNode):
        problems.at(root, "the file is not a mapping; expected 'version: 1' and a 'guards:' section")
        raise GuardError(problems.items)
    lines = text.splitlines()
    sections: dict[str, tuple[yaml.ScalarNode, yaml.Node]] = {}
    for key, value in _mapping(root, "the file", problems):
        if key.value in TOP_KEYS:
            sections[key.value] = (key, value)
        else:
            _unknown_key(key, TOP_KEYS, "the file", problems)

    if "version" not in sections:
        problems.add(1, 1, f"missing 'version: {FORMAT_VERSION}'; expected it at the top of the file")
    else:
        version = sections["version"][1]
        if not isinstance(version, yaml.ScalarNode) or version.value != str(FORMAT_VERSION):
            found = version.value if isinstance(version, yaml.ScalarNode) else "a collection"
            problems.at(version, f"unsupported version {found!r}; expected {FORMAT_VERSION}")

    nodes = _FileNodes()
    parameters = _read_parameters(sections.get("parameters"), lines, problems, nodes)
    predicates = _read_predicates(sections.get("predicates"), problems, nodes)
    guards: dict[str, Guard] = {}
    if "guards" not in sections:
        problems.add(1, 1, "missing 'guards:' section; expected 'guards:' with 'name: {expr: ...}' entries")
    else:
        guards = _read_guards(sections["guards"][1], lines, problems)
    behaviour_guards: dict[str, tuple[str, ...]] = {}
    transition_guards: dict[str, tuple[str, ...]] = {}
    if "attach" in sections:
        for key, value in _mapping(sections["attach"][1], "attach", problems):
            if key.value == "behaviours":
                behaviour_guards = _read_attach(value, "attach.behaviours", guards, problems, nodes.behaviour_keys)
            elif key.value == "transitions":
                transition_guards = _read_attach(value, "attach.transitions", guards, problems, nodes.transition_keys)
            else:
                _unknown_key(key, ATTACH_KEYS, "attach", problems)

    guard_set = GuardSet(path, parameters, predicates, guards, behaviour_guards, transition_guards, nodes)
    problems.items.extend(guard_set.problems(schema))
    if problems.items:
        raise GuardError(problems.items)
    if schema is not None:
        guard_set.check(schema)
    return guard_set


def _read_parameters(section: tuple[yaml.ScalarNode, yaml.Node] | None, lines: Sequence[str],
                     problems: _Problems, nodes: _FileNodes) -> dict[str, tuple[float, Dim]]:
    parameters: dict[str, tuple[float, Dim]] = {}
    if section is None:
        return parameters
    for key, value in _mapping(section[1], "parameters", problems):
        name = key.value
        if not _IDENT.match(name) or name in KEYWORDS or name in BUILTINS or name in UNITS or name == ANY_TYPE:
            nodes.broken.add(name)
            problems.at(key, f"{name!r} cannot name a parameter; expected a name like reaction_time that is not a "
                        "keyword, function or unit")
            continue
        if not isinstance(value, yaml.ScalarNode) or value.tag == "tag:yaml.org,2002:null":
            nodes.broken.add(name)
            problems.at(value, f"parameter {name!r} has no value; expected a number with a unit such as 0.1 s")
            continue
        nodes.broken.add(name)
        expr = _parse_expr(value, lines, problems)
        if expr.node is None:
            continue
        try:
            parameters[name] = _constant(expr.node)
        except _SyntaxProblem as err:
            line, col = expr.position(err.col)
            problems.add(line, col, f"parameter {name!r}: {err.message}")
            continue
        nodes.broken.discard(name)
        nodes.parameter_keys[name] = key
    return parameters


def _read_predicates(section: tuple[yaml.ScalarNode, yaml.Node] | None, problems: _Problems,
                     nodes: _FileNodes) -> dict[str, str]:
    predicates: dict[str, str] = {}
    if section is None:
        return predicates
    for key, value in _mapping(section[1], "predicates", problems):
        name = key.value
        if not _IDENT.match(name) or name in KEYWORDS or name in BUILTINS:
            problems.at(key, f"{name!r} cannot name a predicate; expected a name that is not a keyword or one of "
                        f"{', '.join(sorted(BUILTINS))}")
            continue
        rtype = _text(value, f"predicate {name!r}", problems)
        if rtype is not None:
            predicates[name] = rtype
            nodes.predicate_keys[name] = (value, rtype)
    return predicates


def _read_guards(section: yaml.Node, lines: Sequence[str], problems: _Problems) -> dict[str, Guard]:
    guards: dict[str, Guard] = {}
    for key, value in _mapping(section, "guards", problems):
        name = key.value
        if not _IDENT.match(name):
            problems.at(key, f"{name!r} cannot name a guard; expected letters, digits and '_'")
            continue
        if not isinstance(value, yaml.MappingNode):
            problems.at(value, f"guard {name!r} is not a mapping; expected 'expr:' (and 'description:') under it")
            continue
        fields: dict[str, yaml.Node] = {}
        for fkey, fvalue in _mapping(value, f"guard {name!r}", problems):
            if fkey.value in GUARD_KEYS:
                fields[fkey.value] = fvalue
            else:
                _unknown_key(fkey, GUARD_KEYS, f"guard {name!r}", problems)
        if "expr" not in fields:
            problems.at(key, f"guard {name!r} has no 'expr:'; expected the condition, e.g. expr: x < 2 m")
            continue
        expr_node = fields["expr"]
        if _text(expr_node, f"the expr of guard {name!r}", problems) is None:
            continue
        assert isinstance(expr_node, yaml.ScalarNode)
        description = ""
        if "description" in fields:
            description = _text(fields["description"], f"the description of guard {name!r}", problems) or ""
        check = "always"
        if "check" in fields:
            node = fields["check"]
            value_text = _text(node, f"the check of guard {name!r}", problems)
            if value_text is not None and value_text not in GUARD_CHECKS:
                problems.at(node, f"check {value_text!r} of guard {name!r} is not known; expected one of "
                                  f"{', '.join(GUARD_CHECKS)}")
            elif value_text is not None:
                check = value_text
        expr = _parse_expr(expr_node, lines, problems)
        guards[name] = Guard(name, expr.text, description, expr_node.start_mark.line + 1, expr, check)
    return guards


def _read_attach(section: yaml.Node, where: str, guards: Mapping[str, Guard], problems: _Problems,
                 keys: dict[str, yaml.Node]) -> dict[str, tuple[str, ...]]:
    attached: dict[str, tuple[str, ...]] = {}
    for key, value in _mapping(section, where, problems):
        keys[key.value] = key
        if not isinstance(value, yaml.SequenceNode):
            problems.at(value, f"{where}.{key.value} is not a list; expected a list of guard names: [a, b]")
            continue
        names: list[str] = []
        for item in value.value:
            if not isinstance(item, yaml.ScalarNode):
                problems.at(item, f"an entry of {where}.{key.value} is not a name; expected a guard name")
                continue
            if item.value not in guards:
                problems.at(
                    item,
                    f"unknown guard {item.value!r}{_suggest(item.value, guards)}; expected one of "
                    f"{', '.join(guards) or '(no guards defined)'}",
                )
                continue
            names.append(item.value)
        attached[key.value] = tuple(names)
    return attached


# ---------------------------------------------------------------------------------------------------- CLI


def add_guards_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``guards check GUARDS.yaml [--policy P]`` to an argparse sub-parser collection."""
    parser = subparsers.add_parser("guards", help="work with guard files")
    commands = parser.add_subparsers(dest="guards_command", required=True)
    check = commands.add_parser("check", help="check a guard file before anything runs")
    check.add_argument("guards", help="the guard file (YAML)")
    check.add_argument("--policy", help="a policy to check names against; without it, syntax and units only")
    check.set_defaults(func=guards_check_main)
    return parser


def _schema_from_policy(path: str) -> GuardSchema | None:
    """The schema of the policy at ``path``; ``None`` when this version of :mod:`executive.policy` cannot give one.
    Imported lazily: the policy module is optional for checking a guard file."""
    try:
        import executive.policy as policy  # noqa: PLC0415
    except ImportError:
        return None
    schema_from_policy: Callable[[str], GuardSchema] | None = getattr(policy, "schema_from_policy", None)
    if schema_from_policy is not None:
        return schema_from_policy(path)
    loaded: Any = policy.load_policy(path)
    if not callable(getattr(loaded, "schema", None)):
        return None
    schema: GuardSchema = loaded.schema()
    return schema


def guards_check_main(args: argparse.Namespace | Sequence[str] | None = None) -> int:
    """``wrc guards check``: 0 and ``ok: N guards`` when the file is fine, 1 and every problem when not."""
    if not isinstance(args, argparse.Namespace):
        root = argparse.ArgumentParser(prog="wrc")
        add_guards_parser(root.add_subparsers(dest="command", required=True))
        args = root.parse_args(["guards", "check", *(sys.argv[1:] if args is None else args)])
    schema: GuardSchema | None = None
    note = " (syntax and units only; pass --policy to check names)"
    if args.policy:
        try:
            schema = _schema_from_policy(args.policy)
        except Exception as err:  # noqa: BLE001 - any failure to load the policy is reported, not raised
            print(f"{args.policy}: cannot load the policy: {err}", file=sys.stderr)
            return 1
        if schema is None:
            print("note: executive.policy gives no guard schema; checking syntax and units only", file=sys.stderr)
        else:
            note = ""
    try:
        guards = load_guards(args.guards, schema)
    except GuardError as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        print(f"{len(err.problems)} problem(s)", file=sys.stderr)
        return 1
    print(f"ok: {len(guards)} guards{note}")
    return 0
