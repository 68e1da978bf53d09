"""The guard language's tokens, syntax tree and parser.

::

    node = parse_expression("worker_robot_distance >= 2 m and not holds(worker, panel)")

:func:`parse_expression` reads one expression with a hand-written tokenizer and a recursive-descent parser and
returns a tree of the node types below (:class:`Logic`, :class:`Compare`, :class:`Num`, ...). Every node knows
where it is in the text (``start``/``end``, indices from 0). Numbers with units are converted to SI as they are
read (``200 mm`` becomes ``Num(value=0.2, dim=LENGTH)``). Anything that is not the language raises
:class:`ExpressionError` with the column; nothing is ever passed to ``eval``, ``exec`` or ``compile``.

The tree is bounded: at most :data:`MAX_DEPTH` levels of parentheses, calls, ``not`` and unary minus, and at
most :data:`MAX_HEIGHT` nodes from the root to any leaf (a sum of 300 terms is refused, not recursed into), so
that everything that walks a tree (the checker, the evaluator, the BT.CPP export) stays far from Python's
recursion limit.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from executive.units import DIMENSIONLESS, UNITS, Dim, UnitError, parse_unit

KEYWORDS = frozenset({"and", "or", "not", "true", "false"})
BUILTINS = frozenset({"relation", "count", "abs", "min", "max"})
"""Function names the language defines; every other call is a relation predicate."""
MAX_DEPTH = 50
"""Nesting of parentheses, calls, 'not' and unary minus; deeper expressions are refused, not recursed into."""
MAX_HEIGHT = 100
"""Nodes on the longest path from the root of an expression to a leaf (``a + b + c`` has height 3: each ``+``
adds one); higher expressions are refused."""
COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")


class ExpressionError(ValueError):
    """An expression that is not in the guard language: ``col`` (from 0) is where in the text, ``message`` what is
    wrong and what was expected."""

    def __init__(self, col: int, message: str) -> None:
        super().__init__(message)
        self.col = col
        self.message = message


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


def _tokenize(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            char = text[pos]
            if char in "\"'":
                raise ExpressionError(pos, f"unterminated string; expected a closing {char} on the same line")
            message = _BAD_CHARS.get(char, f"unexpected character {char!r}; expected a name, number or operator")
            raise ExpressionError(pos, message)
        kind = match.lastgroup
        assert kind is not None
        if kind != "ws":
            if kind == "name" and match.group().startswith("__"):
                raise ExpressionError(pos, f"names starting with '__' are not allowed ({match.group()!r})")
            if kind == "op" and match.group() == "*" and text.startswith("**", pos):
                raise ExpressionError(pos, "'**' is not an operator; expected '*' (powers only in units: m/s^2)")
            tokens.append(_Token(kind, match.group(), pos, match.end()))
        pos = match.end()
    tokens.append(_Token("end", "", len(text), len(text)))
    return tokens


# ------------------------------------------------------------------------------------------------ syntax tree


@dataclass(eq=False)
class Node:
    """A node of the syntax tree; ``start`` and ``end`` index the expression text (from 0, end exclusive).
    Nodes compare by identity, so they can key the tables the checker and the evaluator keep about them."""

    start: int
    end: int
    height: int = field(default=1, init=False, repr=False)
    """Nodes on the longest path from this one down to a leaf, itself included."""

    def __post_init__(self) -> None:
        self.height = 1 + max((child.height for child in self.children()), default=0)

    def children(self) -> tuple[Node, ...]:
        """The sub-expressions, left to right."""
        return ()


@dataclass(eq=False)
class Num(Node):
    """A number, in SI, and its dimension: ``200 mm`` is ``Num(value=0.2, dim=LENGTH)``."""

    value: float = 0.0
    dim: Dim = DIMENSIONLESS


@dataclass(eq=False)
class Str(Node):
    """A quoted string (only the relation type of ``relation()`` and ``count()``), without its quotes."""

    value: str = ""


@dataclass(eq=False)
class Bool(Node):
    """``true`` or ``false``."""

    value: bool = False


@dataclass(eq=False)
class Name(Node):
    """A variable, parameter or entity type."""

    name: str = ""


@dataclass(eq=False)
class Call(Node):
    """``func(args...)``: a built-in function or a relation predicate."""

    func: str = ""
    args: list[Node] = field(default_factory=list)

    def children(self) -> tuple[Node, ...]:
        return tuple(self.args)


@dataclass(eq=False)
class Neg(Node):
    """Unary minus."""

    operand: Node = None  # type: ignore[assignment]

    def children(self) -> tuple[Node, ...]:
        return (self.operand,)


@dataclass(eq=False)
class Arith(Node):
    """``left op right`` with ``op`` one of ``+ - * /`` at column ``op_col``; chains nest to the left."""

    op: str = "+"
    op_col: int = 0
    left: Node = None  # type: ignore[assignment]
    right: Node = None  # type: ignore[assignment]

    def children(self) -> tuple[Node, ...]:
        return (self.left, self.right)


@dataclass(eq=False)
class Compare(Node):
    """A comparison, possibly chained: ``a < b <= c`` has two ``ops`` (operator, column) and three operands."""

    ops: list[tuple[str, int]] = field(default_factory=list)
    operands: list[Node] = field(default_factory=list)

    def children(self) -> tuple[Node, ...]:
        return tuple(self.operands)


@dataclass(eq=False)
class Logic(Node):
    """``and`` or ``or`` over two or more operands; ``op_cols`` are the columns of the keywords."""

    op: str = "and"
    op_cols: list[int] = field(default_factory=list)
    operands: list[Node] = field(default_factory=list)

    def children(self) -> tuple[Node, ...]:
        return tuple(self.operands)


@dataclass(eq=False)
class Not(Node):
    """``not operand``."""

    operand: Node = None  # type: ignore[assignment]

    def children(self) -> tuple[Node, ...]:
        return (self.operand,)


# --------------------------------------------------------------------------------------------------- parser


def parse_expression(text: str) -> Node:
    """The syntax tree of one guard expression; raises :class:`ExpressionError` with the column of the problem."""
    return _Parser(text).parse()


def _describe(token: _Token) -> str:
    if token.kind == "end":
        return "end of expression"
    return f"{token.text!r}"


def _unexpected(token: _Token, expected: str) -> ExpressionError:
    if token.kind == "op" and token.text == "^":
        return ExpressionError(token.start, "'^' is only for unit exponents (m/s^2); expected " + expected)
    return ExpressionError(token.start, f"unexpected {_describe(token)}; expected {expected}")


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
            raise ExpressionError(token.start, f"expression nested too deeply; expected at most {MAX_DEPTH} levels")

    def bounded(self, node: Node, col: int) -> Node:
        """``node``, or an error at ``col`` (the operator that made it) when the tree grew too high."""
        if node.height > MAX_HEIGHT:
            raise ExpressionError(
                col, f"expression too long: more than {MAX_HEIGHT} operations inside one another (a sum of "
                f"{MAX_HEIGHT} terms, say); expected a shorter expression, or several guards",
            )
        return node

    def parse(self) -> Node:
        if self.peek().kind == "end":
            raise ExpressionError(0, "empty expression; expected a condition such as x < 2 m")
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

    def _logic(self, word: str, sub: Callable[[], Node]) -> Node:
        first = sub()
        operands, cols = [first], []
        while self.at("name", word):
            cols.append(self.take().start)
            operands.append(sub())
        if len(operands) == 1:
            return first
        return self.bounded(Logic(first.start, operands[-1].end, op=word, op_cols=cols, operands=operands), cols[0])

    def or_expr(self) -> Node:
        return self._logic("or", self.and_expr)

    def and_expr(self) -> Node:
        return self._logic("and", self.not_expr)

    def not_expr(self) -> Node:
        if self.at("name", "not"):
            self.enter(self.peek())
            start = self.take().start
            operand = self.not_expr()
            self.depth -= 1
            return self.bounded(Not(start, operand.end, operand=operand), start)
        return self.comparison()

    def comparison(self) -> Node:
        first = self.sum()
        operands, ops = [first], []
        while self.at("op", *COMPARISONS):
            token = self.take()
            ops.append((token.text, token.start))
            operands.append(self.sum())
        if not ops:
            return first
        return self.bounded(Compare(first.start, operands[-1].end, ops=ops, operands=operands), ops[0][1])

    def sum(self) -> Node:
        left = self.term()
        while self.at("op", "+", "-"):
            token = self.take()
            right = self.term()
            left = self.bounded(
                Arith(left.start, right.end, op=token.text, op_col=token.start, left=left, right=right), token.start
            )
        return left

    def term(self) -> Node:
        left = self.unary()
        while self.at("op", "*", "/"):
            token = self.take()
            right = self.unary()
            left = self.bounded(
                Arith(left.start, right.end, op=token.text, op_col=token.start, left=left, right=right), token.start
            )
        return left

    def unary(self) -> Node:
        if self.at("op", "-", "+"):
            self.enter(self.peek())
            token = self.take()
            operand = self.unary()
            self.depth -= 1
            if token.text == "+":
                operand.start = token.start
                return operand
            return self.bounded(Neg(token.start, operand.end, operand=operand), token.start)
        return self.atom()

    def atom(self) -> Node:
        token = self.peek()
        if token.kind == "number":
            self.take()
            return self.quantity(token)
        if token.kind == "string":
            self.take()
            return Str(token.start, token.end, value=token.text[1:-1])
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
                return Bool(token.start, token.end, value=token.text == "true")
            if token.text in KEYWORDS:
                raise ExpressionError(token.start, f"unexpected {token.text!r}; expected a value before it")
            self.take()
            if self.at("op", "("):
                return self.call(token)
            return Name(token.start, token.end, name=token.text)
        if token.kind == "op" and token.text == "^":
            raise ExpressionError(token.start, "'^' is only for unit exponents (m/s^2); expected a value")
        raise ExpressionError(token.start, f"unexpected {_describe(token)}; expected a number, name or '('")

    def call(self, name: _Token) -> Node:
        self.enter(self.take())  # (
        args: list[Node] = []
        if not self.at("op", ")"):
            args.append(self.or_expr())
            while self.at("op", ","):
                self.take()
                args.append(self.or_expr())
        close = self.expect_op(")", f"',' or ')' in the call to {name.text}()")
        self.depth -= 1
        return self.bounded(Call(name.start, close.end, func=name.text, args=args), name.start)

    def quantity(self, number: _Token) -> Node:
        """A number and an optional unit: ``2``, ``1.5 m``, ``200 mm``, ``1.6 m/s``, ``9.81 m/s^2``."""
        value = float(number.text)
        first = self.peek()
        if first.kind != "name" or first.text in KEYWORDS:
            return Num(number.start, number.end, value=value, dim=DIMENSIONLESS)
        if first.text not in UNITS:
            close = difflib.get_close_matches(first.text, list(UNITS), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise ExpressionError(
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
            raise ExpressionError(first.start, str(err)) from None
        return Num(number.start, end, value=value * unit.scale, dim=unit.dim)

    def unit_factor(self) -> int:
        end = self.take().end
        if self.at("op", "^"):
            self.take()
            if self.at("op", "-"):
                self.take()
            token = self.peek()
            if token.kind != "number" or not token.text.isdigit():
                raise ExpressionError(token.start, f"unexpected {_describe(token)}; expected an integer exponent")
            end = self.take().end
        return end
