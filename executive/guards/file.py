"""Guard files: read the YAML, report every problem as ``FILE:LINE:COL``, and hold the guards of one file.

::

    guards = load_guards("guards.yaml", schema)      # a GuardSet, or GuardError listing every problem at once

The reader is total: whatever bytes it is given, it returns a :class:`GuardSet` or raises :class:`GuardError`.
The file is read by the project's YAML reader (:func:`executive.yamlfile.compose_yaml`) within its limits
(:data:`executive.yamlfile.LIMITS`: size, nesting, aliases), as every YAML file is, and the reader stops after
:data:`MAX_PROBLEMS` problems. The YAML is only composed into nodes (never constructed into Python objects), so
tags run nothing, and positions (line and column of every scalar) come from the nodes.
"""

from __future__ import annotations

import bisect
import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import yaml

from executive.guards.check import (
    ANY_TYPE,
    BOOL,
    DEFAULT_PREDICATES,
    ERROR,
    Checked,
    Checker,
    GuardSchema,
    constant,
    suggest,
    type_name,
)
from executive.guards.evaluate import (
    Compiled,
    Explanation,
    GuardContext,
    Unknown,
    compile_expression,
    explain_terms,
)
from executive.guards.syntax import BUILTINS, KEYWORDS, ExpressionError, Node, parse_expression
from executive.problems import (FileProblems, Problem, Problems, TooManyProblems, in_file_order, quoted,
                                unknown_key)
from executive.units import UNITS, Dim, UnitError, parse_unit
from executive.yamlfile import YamlFileError, compose_yaml, read_yaml_text

FORMAT_VERSION = 1
TOP_KEYS = ("version", "parameters", "predicates", "guards", "attach")
GUARD_KEYS = ("expr", "description", "check")
GUARD_CHECKS = ("always", "start")
ATTACH_KEYS = ("behaviours", "transitions", "motion")
MOTION_PARTS = ("chassis", "arm", "tool")
"""What a skill can move (``executive.catalogue.PARTS``); ``attach.motion`` as a plain list guards the chassis and the arm."""
MAX_PROBLEMS = 100
"""Problems reported for one file; past that the reader stops."""
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NULL = "tag:yaml.org,2002:null"


class GuardError(FileProblems):
    """A guard file that cannot be used; ``problems`` lists every problem found, one ``FILE:LINE:COL: ...`` each, in
    the file's order."""

    what = "guards"

    def __init__(self, path: str | os.PathLike[str], problems: Iterable[Problem]) -> None:
        super().__init__(path, in_file_order(problems))


def one_of(names: Iterable[str], limit: int = 20) -> str:
    """``a, b, c`` for messages; past ``limit`` names, ``a, b, ... and 7 more``."""
    shown = list(names)
    if len(shown) <= limit:
        return ", ".join(shown)
    return f"{', '.join(shown[:limit])}, ... and {len(shown) - limit} more"


# ------------------------------------------------------------------------------------------------ problems


class _Problems(Problems):
    """The problems of a guard file, placed by YAML node; stops (:class:`TooManyProblems`) at :data:`MAX_PROBLEMS`."""

    def __init__(self, path: str) -> None:
        super().__init__(path, limit=MAX_PROBLEMS)

    def at(self, node: yaml.Node, message: str) -> None:
        self.problem(node.start_mark.line + 1, node.start_mark.column + 1, "", message)


# ------------------------------------------------------------------------------------------------ the guards


@dataclass(eq=False)
class _Expr:
    """One expression from the file with the YAML scalar it came from, to place errors in the file."""

    text: str
    node: Node | None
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


@dataclass
class _FileNodes:
    """Where things are in the file, for the checks that need the schema."""

    parameter_keys: dict[str, yaml.Node] = field(default_factory=dict)
    predicate_keys: dict[str, tuple[yaml.Node, str]] = field(default_factory=dict)
    behaviour_keys: dict[str, yaml.Node] = field(default_factory=dict)
    transition_keys: dict[str, yaml.Node] = field(default_factory=dict)
    broken: set[str] = field(default_factory=set)
    """Parameters and predicates already reported as wrong: their uses are not reported again."""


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
        motion_guards: Mapping[str, tuple[str, ...]] | None = None,
    ) -> None:
        self.path = path
        self.parameters = dict(parameters)
        """Name → (value in SI, dimension)."""
        self.predicates = {**DEFAULT_PREDICATES, **predicates}
        """Predicate function name → relation type."""
        self.guards = dict(guards)
        self.behaviour_guards = dict(behaviour_guards)
        self.transition_guards = dict(transition_guards)
        self.motion_guards = dict(motion_guards or {})
        """Moved part (chassis, arm, tool) → the guards of every behaviour whose skills move it."""
        self._nodes = nodes
        self._compiled: dict[str, Compiled] | None = None
        self.notes: list[str] = []
        """What checking against a schema noticed that is not a problem (e.g. a known skill the policy lacks)."""

    def __len__(self) -> int:
        return len(self.guards)

    def __contains__(self, name: object) -> bool:
        return name in self.guards

    # -------------------------------------------------------------------- checking

    def problems(self, schema: GuardSchema | None) -> list[Problem]:
        """Every name, arity and unit problem against ``schema``; with ``None``, units of literals and parameters
        only (variables and predicates are then taken on trust)."""
        problems = _Problems(self.path)
        try:
            self._check(schema, problems)
        except TooManyProblems:
            pass
        return problems.items

    def _check(self, schema: GuardSchema | None, problems: _Problems) -> dict[str, Checked]:
        """What the checker found for each guard; the problems go to ``problems``."""
        broken = set(self._nodes.broken)
        variable_dims: dict[str, Dim] = {}
        if schema is not None:
            for name, unit in schema.variables.items():
                try:
                    variable_dims[name] = parse_unit(unit).dim
                except UnitError as err:
                    problems.problem(1, 1, "", f"the policy's variable {name!r} has unit {unit!r}: {err}")
            for name, key in self._nodes.parameter_keys.items():
                if name in schema.variables:
                    problems.at(key, f"parameter {name!r} has the name of a monitored variable; expected a new name")
            for name, (key, rtype) in self._nodes.predicate_keys.items():
                if rtype not in schema.relation_types:
                    broken.add(name)
                    problems.at(
                        key,
                        f"predicate {name!r} tests relation type {rtype!r}, which the policy does not declare"
                        f"{suggest(rtype, schema.relation_types)}; expected one of "
                        f"{one_of(sorted(schema.relation_types))}",
                    )
        predicates = {k: v for k, v in self.predicates.items() if schema is None or v in schema.relation_types}
        checked: dict[str, Checked] = {}
        for guard in self.guards.values():
            expr = guard._expr
            if expr.node is None:
                continue

            def report(col: int, message: str, expr: _Expr = expr) -> None:
                line, column = expr.position(col)
                problems.problem(line, column, "", message)

            found = Checker(schema, self.parameters, variable_dims, predicates, report, broken).check(expr.node)
            checked[guard.name] = found
            if found.ty not in (BOOL, ERROR):
                report(expr.node.start,
                       f"guard {guard.name!r} is {type_name(found.ty)}; expected a condition (x < 2 m)")
        if schema is not None:
            for kind, known, keys in (
                ("behaviour", schema.behaviours, self._nodes.behaviour_keys),
                ("transition", schema.transitions, self._nodes.transition_keys),
            ):
                for name, key in keys.items():
                    if kind == "behaviour" and name not in known and name in schema.known_behaviours:
                        self.notes.append(f"{self.path}:{key.start_mark.line + 1}:{key.start_mark.column + 1}: note: "
                                          f"behaviour {name!r} is a known skill this policy does not use")
                        continue
                    if name not in known:
                        problems.at(
                            key,
                            f"unknown {kind} {name!r}{suggest(name, known)}; expected one of "
                            f"{one_of(sorted(known)) or '(none in the policy)'}",
                        )
        return checked

    def check(self, schema: GuardSchema) -> GuardSet:
        """Check every guard against ``schema`` and make the set ready to evaluate; raises :class:`GuardError`
        listing every problem. Returns ``self``."""
        problems = _Problems(self.path)
        self.notes = []
        try:
            checked = self._check(schema, problems)
        except TooManyProblems:
            raise GuardError(self.path, problems.items) from None
        if problems.items:
            raise GuardError(self.path, problems.items)
        scales = {name: parse_unit(unit).scale for name, unit in schema.variables.items()}
        compiled: dict[str, Compiled] = {}
        for name, guard in self.guards.items():
            assert guard._expr.node is not None
            compiled[name] = compile_expression(guard._expr.node, checked[name], self.parameters, scales,
                                                schema.relation_types, guard.expr)
        self._compiled = compiled
        return self

    # -------------------------------------------------------------------- running

    def attached(self, behaviour: str | None = None, transition: str | None = None,
                 moves: Iterable[str] = ()) -> tuple[str, ...]:
        """The guards that must hold for ``behaviour`` and/or ``transition``, without repeats: the behaviour's own,
        those of each part of a combined behaviour (``a+b``, adjacent calls learned as one), the transition's, and
        the motion guards of every part it ``moves`` (chassis, arm, tool)."""
        names = list(self.behaviour_guards.get(behaviour or "", ()))
        if behaviour and "+" in behaviour:
            for part in behaviour.split("+"):
                names.extend(self.behaviour_guards.get(part, ()))
        names.extend(self.transition_guards.get(transition or "", ()))
        for part in sorted(moves):
            names.extend(self.motion_guards.get(part, ()))
        return tuple(dict.fromkeys(names))

    def _get(self, name: str) -> Compiled:
        if self._compiled is None:
            raise RuntimeError(f"{self.path}: guards are not checked against a schema; call check(schema) first")
        try:
            return self._compiled[name]
        except KeyError:
            raise KeyError(f"no guard {name!r} in {self.path}; known: {', '.join(self.guards)}") from None

    def evaluate(self, name: str, context: GuardContext) -> bool:
        """The value of guard ``name``; false when it cannot be known (fail safe). Never raises on bad data."""
        fn = self._get(name).fn
        try:
            return bool(fn(context))
        except (Unknown, TypeError, ValueError, OverflowError):
            return False

    def explain(self, name: str, context: GuardContext) -> Explanation:
        """The value of guard ``name`` and, when false, the sub-expressions that made it so."""
        compiled = self._get(name)
        try:
            value = bool(compiled.fn(context))
        except Unknown as err:
            return Explanation(name, False, (), f"{err.reason}, so the guard is false (fail safe)")
        except (TypeError, ValueError, OverflowError) as err:
            return Explanation(name, False, (), f"cannot evaluate: {err} (fail safe)")
        if value:
            return Explanation(name, True)
        node = self.guards[name]._expr.node
        assert node is not None
        return Explanation(name, False, tuple(explain_terms(compiled, node, context, False)))

    def failing(self, names: Iterable[str], context: GuardContext) -> list[Explanation]:
        """Explanations of the guards among ``names`` that do not hold; empty when all hold."""
        return [self.explain(name, context) for name in names if not self.evaluate(name, context)]


# ------------------------------------------------------------------------------------------------ reading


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
        text = read_yaml_text(path)
    except YamlFileError as err:
        raise GuardError(path_str, err.problems) from None
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # as a file opened in text mode reads it
    return parse_guards(text, path_str, schema)


def parse_guards(text: str, path: str = "<string>", schema: GuardSchema | None = None) -> GuardSet:
    """:func:`load_guards` on text already read; ``path`` names it in messages."""
    root = _compose(text, path)
    problems = _Problems(path)
    try:
        guard_set = _read(root, text.splitlines(), path, problems)
        guard_set._check(schema, problems)
    except TooManyProblems:
        raise GuardError(path, problems.items) from None
    if problems.items:
        raise GuardError(path, problems.items)
    if schema is not None:
        guard_set.check(schema)
    return guard_set


def _compose(text: str, path: str) -> yaml.MappingNode:
    """The YAML nodes of ``text``; :class:`GuardError` for YAML that cannot be read or is not a mapping."""
    try:
        root = compose_yaml(text, path)
    except YamlFileError as err:
        raise GuardError(path, err.problems) from None
    if root is None:
        raise GuardError(path, [Problem(path, 1, 1, "", "empty file; expected 'version: 1' and a 'guards:' section")])
    if not isinstance(root, yaml.MappingNode):
        mark = root.start_mark
        raise GuardError(path, [Problem(path, mark.line + 1, mark.column + 1, "",
                                        "the file is not a mapping; expected 'version: 1' and a 'guards:' section")])
    return root


def _read(root: yaml.MappingNode, lines: Sequence[str], path: str, problems: _Problems) -> GuardSet:
    """The guard set of a file's nodes; what is wrong goes to ``problems``."""
    sections: dict[str, tuple[yaml.ScalarNode, yaml.Node]] = {}
    for key, value in _mapping(root, "the file", problems):
        if key.value in TOP_KEYS:
            sections[key.value] = (key, value)
        else:
            _unknown_key(key, TOP_KEYS, "the file", problems)

    if "version" not in sections:
        problems.problem(1, 1, "", f"missing 'version: {FORMAT_VERSION}'; expected it at the top of the file")
    else:
        version = sections["version"][1]
        if not isinstance(version, yaml.ScalarNode) or version.value != str(FORMAT_VERSION):
            found = version.value if isinstance(version, yaml.ScalarNode) else "a collection"
            problems.at(version, f"unsupported version {quoted(found, 40)}; expected {FORMAT_VERSION}")

    nodes = _FileNodes()
    parameters = _read_parameters(sections.get("parameters"), lines, problems, nodes)
    predicates = _read_predicates(sections.get("predicates"), problems, nodes)
    guards: dict[str, Guard] = {}
    if "guards" not in sections:
        problems.problem(1, 1, "", "missing 'guards:' section; expected 'guards:' with 'name: {expr: ...}' entries")
    else:
        guards = _read_guards(sections["guards"][1], lines, problems)
    behaviour_guards: dict[str, tuple[str, ...]] = {}
    transition_guards: dict[str, tuple[str, ...]] = {}
    motion_guards: dict[str, tuple[str, ...]] = {}
    if "attach" in sections:
        for key, value in _mapping(sections["attach"][1], "attach", problems):
            if key.value == "behaviours":
                behaviour_guards = _read_attach(value, "attach.behaviours", guards, problems, nodes.behaviour_keys)
            elif key.value == "transitions":
                transition_guards = _read_attach(value, "attach.transitions", guards, problems, nodes.transition_keys)
            elif key.value == "motion":
                motion_guards = _read_motion(value, guards, problems)
            else:
                _unknown_key(key, ATTACH_KEYS, "attach", problems)
    return GuardSet(path, parameters, predicates, guards, behaviour_guards, transition_guards, nodes, motion_guards)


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
        if not isinstance(value, yaml.ScalarNode) or value.tag == _NULL:
            nodes.broken.add(name)
            problems.at(value, f"parameter {name!r} has no value; expected a number with a unit such as 0.1 s")
            continue
        nodes.broken.add(name)
        expr = _parse_expr(value, lines, problems)
        if expr.node is None:
            continue
        try:
            parameters[name] = constant(expr.node)
        except ExpressionError as err:
            line, col = expr.position(err.col)
            problems.problem(line, col, "", f"parameter {name!r}: {err.message}")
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


def _read_motion(section: yaml.Node, guards: Mapping[str, Guard], problems: _Problems) -> dict[str, tuple[str, ...]]:
    """``attach.motion``: a list of guards for every chassis or arm motion, or a mapping part → list."""
    if isinstance(section, yaml.SequenceNode):
        names = _read_names(section, "attach.motion", guards, problems)
        return {"chassis": names, "arm": names}
    parts: dict[str, tuple[str, ...]] = {}
    for key, value in _mapping(section, "attach.motion", problems):
        if key.value not in MOTION_PARTS:
            _unknown_key(key, MOTION_PARTS, "attach.motion", problems)
        elif not isinstance(value, yaml.SequenceNode):
            problems.at(value, f"attach.motion.{key.value} is not a list; expected a list of guard names: [a, b]")
        else:
            parts[key.value] = _read_names(value, f"attach.motion.{key.value}", guards, problems)
    return parts


def _read_attach(section: yaml.Node, where: str, guards: Mapping[str, Guard], problems: _Problems,
                 keys: dict[str, yaml.Node]) -> dict[str, tuple[str, ...]]:
    attached: dict[str, tuple[str, ...]] = {}
    for key, value in _mapping(section, where, problems):
        keys[key.value] = key
        if not isinstance(value, yaml.SequenceNode):
            problems.at(value, f"{where}.{key.value} is not a list; expected a list of guard names: [a, b]")
            continue
        attached[key.value] = _read_names(value, f"{where}.{key.value}", guards, problems)
    return attached


def _read_names(value: yaml.SequenceNode, where: str, guards: Mapping[str, Guard],
                problems: _Problems) -> tuple[str, ...]:
    names: list[str] = []
    for item in value.value:
        if not isinstance(item, yaml.ScalarNode):
            problems.at(item, f"an entry of {where} is not a name; expected a guard name")
            continue
        if item.value not in guards:
            problems.at(
                item,
                f"unknown guard {item.value!r}{suggest(item.value, guards)}; expected one of "
                f"{one_of(guards) or '(no guards defined)'}",
            )
            continue
        names.append(item.value)
    return tuple(names)


def _mapping(node: yaml.Node, what: str, problems: _Problems) -> list[tuple[yaml.ScalarNode, yaml.Node]]:
    """The (key, value) pairs of a mapping node; reports non-mappings, non-scalar and duplicate keys."""
    if isinstance(node, yaml.ScalarNode) and node.tag == _NULL:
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
    problems.at(key, unknown_key(key.value, known, f"in {where}"))


def _text(node: yaml.Node, what: str, problems: _Problems) -> str | None:
    if not isinstance(node, yaml.ScalarNode) or node.tag == _NULL:
        problems.at(node, f"{what} is missing or not a single value; expected text")
        return None
    return str(node.value)


def _parse_expr(node: yaml.ScalarNode, lines: Sequence[str], problems: _Problems) -> _Expr:
    text = str(node.value)
    position = _scalar_position(node, lines)
    try:
        parsed: Node | None = parse_expression(text)
    except ExpressionError as err:
        line, col = position(err.col)
        problems.problem(line, col, "", err.message)
        parsed = None
    return _Expr(text, parsed, position)


def _scalar_position(node: yaml.ScalarNode, lines: Sequence[str]) -> Callable[[int], tuple[int, int]]:
    """Map an index into a scalar's value to a (line, column) of the file, both from 1.

    Exact for one-line plain and quoted scalars (without escapes) and for block scalars (``|`` and ``>``) and
    multi-line plain scalars whose lines are joined by one character; otherwise the scalar's start."""
    start, end = node.start_mark, node.end_mark
    fallback = (start.line + 1, start.column + 1)
    quoted = 1 if node.style in ("'", '"') else 0
    if start.line == end.line and node.style in (None, "'", '"'):
        return lambda i: (start.line + 1, start.column + quoted + i + 1)
    segments: list[tuple[int, int, str, int]] = []  # (line from 0, column from 0, text, index in the value)
    block = node.style in ("|", ">")
    indent: int | None = None
    consumed = 0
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
            segments.append((number, col, content, consumed))
            consumed += len(content) + 1
    ends = [first + len(content) for _, _, content, first in segments]

    def position(index: int) -> tuple[int, int]:
        found = bisect.bisect_left(ends, index)  # the first segment that reaches index
        if found == len(segments):
            return fallback
        number, col, content, first = segments[found]
        if node.value[first : first + len(content)] != content:
            return fallback
        return number + 1, col + (index - first) + 1

    return position
