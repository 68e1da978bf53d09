"""Export a compiled py_trees tree as BehaviorTree.CPP v4 XML, the format Groot2 opens.

::

    xml = to_btcpp(compiled.root, tree_id="panel_demo", guards=guards, variables=model.variables)

Mapping (generic over py_trees trees; what is written of a node is its
:class:`~executive.node_description.NodeDescription`, :func:`~executive.node_description.describe`):

* ``Sequence``/``Selector`` with memory → ``Sequence``/``Fallback``; without memory (re-ticked from the first child
  every tick, as the executive's are) → ``ReactiveSequence``/``ReactiveFallback``; ``Parallel`` → ``Parallel``.
* a skill leaf → a custom action named after its skill (``grasp`` → ``<Grasp name="..."/>``), its goal as ports;
  a goal parameter named like a monitored variable becomes a blackboard reference (``slot="{slot}"``). A leaf
  with several skill calls becomes a ``Sequence`` of one action per call.
* other leaves → custom actions or conditions named after their class (``Perceive``, ``Decided``), with a
  ``behaviour`` port when the leaf belongs to one.
* a guard decorator (a decorator described as a guard) → the BT.CPP v4 pre-condition ``_while`` with the guard
  translated to BT.CPP script, on the node whose SKIPPED status means what the guard's FAILURE meant: on the
  guarded node itself under a fallback, or on the enclosing reactive sequence when that sits under a fallback
  (``_while`` is checked while RUNNING too, so a guard turning false halts the skill, and the fallback moves on
  to ``wait``). Elsewhere a guard becomes ``<ReactiveSequence><ScriptCondition code=.../>child</ReactiveSequence>``.
  ``_failureIf``/``_skipIf`` are checked only when a node starts, so they cannot stop a running skill.
* guard text → script: ``and``/``or``/``not`` → ``&&``/``||``/``!``, chained comparisons split, numbers with units
  in SI, parameters of the guard file inlined as SI numbers, variables scaled to SI when their unit is not,
  ``abs``/``min``/``max`` as ``?:`` (which repeats their arguments, so a guard whose script would be longer than
  ``MAX_SCRIPT_LENGTH`` is refused, naming it); relation predicates become boolean blackboard entries
  (``holds(worker, panel)`` → ``holding__worker__panel``) and ``count(...)`` integer ones
  (``count__fixed__nail__panel``), which the executive's perception publishes.
* a ``<TreeNodesModel>`` declares every custom node and its ports.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import py_trees

from executive.guards import DEFAULT_PREDICATES, GuardSet
from executive.guards import syntax
from executive.node_description import NodeDescription, NodeKind, describe
from executive.problems import shorten
from executive.units import parse_unit

BTCPP_FORMAT = "4"


MAX_SCRIPT_LENGTH = 10_000
"""Characters of the BT.CPP script of one guard. BT.CPP's script has no abs, min or max, so they are written
with ``?:``, which repeats their arguments: nested, they would grow a script exponentially (16 deep: 753 MB).
A guard whose script would be longer is refused with an :class:`ExportError` naming it; the shipped guards'
scripts have under 200 characters."""
MAX_SCRIPT_NESTING = 150
"""Syntax nodes inside one another in one script, counting guards named inside guards (each written out in
full); an expression alone has at most ``executive.guards.syntax.MAX_HEIGHT`` (100)."""


class ExportError(ValueError):
    """A tree or guard that cannot be written as BehaviorTree.CPP XML."""


# ------------------------------------------------------------------------------------------- guard scripts

_PREC = {"or": 1, "and": 2, "not": 3, "compare": 4, "sum": 5, "product": 6, "unary": 7, "atom": 8}


def _number(value: float) -> str:
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return f"{value:.12g}"


def _key(*parts: str) -> str:
    return "__".join(re.sub(r"\W", "_", p) for p in parts)


@dataclass
class _Translator:
    guards: GuardSet | None
    variables: Mapping[str, str]
    keys: dict[str, str] = field(default_factory=dict)
    """Blackboard entries the script reads: name → what it holds."""
    subject: str = "guard"
    """The guard being translated, for messages."""
    expanding: list[str] = field(default_factory=list)
    """The guards named in it being inlined, outermost first."""
    level: int = 0
    """Nodes being translated, one inside the other."""

    def translate(self, text: str, subject: str | None = None) -> str:
        """The script of the guard expression ``text``; ``subject`` names the guard in errors (default: its text)."""
        self.subject = subject or f"guard {_shorten(text)!r}"
        return self.script(text)

    def script(self, text: str) -> str:
        try:
            node = syntax.parse_expression(text)
        except syntax.ExpressionError as err:
            raise ExportError(f"cannot translate guard {text!r}: column {err.col + 1}: {err.message}") from None
        return self.emit(node)[0]

    def bounded(self, text: str) -> str:
        """``text``, or an :class:`ExportError` naming the guard when a script that long would be written."""
        if len(text) > MAX_SCRIPT_LENGTH:
            raise ExportError(
                f"{self.subject}: its BT.CPP script would be longer than {MAX_SCRIPT_LENGTH} characters (abs, min "
                "and max repeat their arguments, and a guard named in another is written out in full); expected a "
                "simpler guard"
            )
        return text

    def wrap(self, node: syntax.Node, minimum: int) -> str:
        text, prec = self.emit(node)
        return f"({text})" if prec < minimum else text

    def emit(self, node: syntax.Node) -> tuple[str, int]:
        """The script of ``node`` and its precedence (``_PREC``), at most ``MAX_SCRIPT_LENGTH`` characters."""
        self.level += 1
        try:
            if self.level > MAX_SCRIPT_NESTING:
                raise ExportError(f"{self.subject}: nested too deeply for a BT.CPP script (guards named in guards, "
                                  f"{' -> '.join(self.expanding)}); expected at most {MAX_SCRIPT_NESTING} levels")
            text, prec = self._emit(node)
        finally:
            self.level -= 1
        return self.bounded(text), prec

    def _emit(self, node: syntax.Node) -> tuple[str, int]:  # noqa: C901 - one case per syntax node
        if isinstance(node, syntax.Num):
            return _number(node.value), _PREC["atom"]
        if isinstance(node, syntax.Str):
            return f"'{node.value}'", _PREC["atom"]
        if isinstance(node, syntax.Bool):
            return ("true" if node.value else "false"), _PREC["atom"]
        if isinstance(node, syntax.Name):
            return self.name(node.name)
        if isinstance(node, syntax.Neg):
            return "-" + self.wrap(node.operand, _PREC["unary"]), _PREC["unary"]
        if isinstance(node, syntax.Not):
            return "!" + self.wrap(node.operand, _PREC["unary"]), _PREC["unary"]
        if isinstance(node, syntax.Arith):
            level = _PREC["sum"] if node.op in "+-" else _PREC["product"]
            left = self.wrap(node.left, level)
            right = self.wrap(node.right, level + 1)
            return f"{left} {node.op} {right}", level
        if isinstance(node, syntax.Compare):
            operands = [self.wrap(o, _PREC["sum"]) for o in node.operands]
            parts = [f"{operands[i]} {op} {operands[i + 1]}" for i, (op, _) in enumerate(node.ops)]
            if len(parts) == 1:
                return parts[0], _PREC["compare"]
            return " && ".join(f"({p})" for p in parts), _PREC["and"]
        if isinstance(node, syntax.Logic):
            # and/or operands that are themselves and/or get parentheses: BT.CPP's script does not promise
            # C's precedence of && over ||.
            level = _PREC[node.op]
            joined = (" && " if node.op == "and" else " || ").join(self.wrap(o, _PREC["not"]) for o in node.operands)
            return joined, level
        if isinstance(node, syntax.Call):
            return self.call(node)
        raise ExportError(f"cannot translate guard syntax {type(node).__name__}")

    def name(self, name: str) -> tuple[str, int]:
        guards = self.guards
        if guards is not None and name in guards.parameters:
            return _number(guards.parameters[name][0]), _PREC["atom"]
        if guards is not None and name in guards.guards and name not in self.variables:
            if name in self.expanding:
                raise ExportError(f"guard {name!r} refers to itself")
            self.expanding.append(name)
            try:
                return self.script(guards.guards[name].expr), _PREC["or"]
            finally:
                self.expanding.pop()
        self.keys.setdefault(name, "monitored variable" + (f" ({self.variables[name]})" if name in self.variables
                                                            else ""))
        unit = self.variables.get(name)
        if unit is not None:
            scale = parse_unit(unit).scale
            if scale != 1.0:
                return f"{name} * {_number(scale)}", _PREC["product"]
        return name, _PREC["atom"]

    def call(self, node: syntax.Call) -> tuple[str, int]:
        func = node.func
        if func == "abs":
            x = self.wrap(node.args[0], _PREC["unary"])
            return f"({x} < 0 ? -{x} : {x})", _PREC["atom"]
        if func in ("min", "max"):
            if not node.args:
                raise ExportError(f"{func}() needs arguments")
            text = self.wrap(node.args[0], _PREC["sum"])
            op = "<" if func == "min" else ">"
            for arg in node.args[1:]:
                other = self.wrap(arg, _PREC["sum"])
                text = self.bounded(f"({text} {op} {other} ? {text} : {other})")
            return text, _PREC["atom"]
        args = list(node.args)
        if func in ("relation", "count"):
            if not args:
                raise ExportError(f"{func}() needs a relation type")
            rtype_node = args.pop(0)
            rtype = rtype_node.value if isinstance(rtype_node, syntax.Str) else getattr(rtype_node, "name", None)
            if not isinstance(rtype, str):
                raise ExportError(f"{func}(): the relation type must be a name or a string")
        else:
            predicates = dict(DEFAULT_PREDICATES)
            if self.guards is not None:
                predicates.update(self.guards.predicates)
            rtype = predicates.get(func, func)
        types = []
        for arg in args:
            if not isinstance(arg, syntax.Name):
                raise ExportError(f"{func}(): entity types must be names, as in holds(worker, panel)")
            types.append(arg.name)
        key = _key("count" if func == "count" else rtype, rtype, *types) if func == "count" else _key(rtype, *types)
        what = f"number of {rtype}({', '.join(types)}) relations" if func == "count" else \
            f"true when some {rtype}({', '.join(types)}) relation holds"
        self.keys.setdefault(key, what)
        return key, _PREC["atom"]


def _shorten(text: str, limit: int = 60) -> str:
    return shorten(" ".join(text.split()), limit)


def guard_script(text: str, guards: GuardSet | None = None, variables: Mapping[str, str] | None = None,
                 name: str | None = None) -> str:
    """A guard expression in BT.CPP v4 script syntax (see the module doc); ``ExportError`` when it cannot be,
    naming the guard ``name`` (default: the expression)."""
    return _Translator(guards, dict(variables or {})).translate(text, name)


# ----------------------------------------------------------------------------------------------- the tree


def _camel(name: str) -> str:
    parts = [p for p in re.split(r"[^A-Za-z0-9]+", name) if p]
    text = "".join(p[:1].upper() + p[1:] for p in parts) or "Node"
    return text if text[0].isalpha() else "N" + text


def _port_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return _number(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float, str)) for v in value):
        return ";".join(_port_value(v) for v in value)
    return json.dumps(value, sort_keys=True)


def _comment(text: str) -> ET.Element:
    return ET.Comment(" " + " ".join(text.replace("--", "- -").split()) + " ")


class _Builder:
    def __init__(self, guards: GuardSet | None, variables: Mapping[str, str]) -> None:
        self.translator = _Translator(guards, variables)
        self.variables = variables
        self.models: dict[str, tuple[str, dict[str, str]]] = {}
        """Custom node ID → (Action | Condition | Decorator | Control, {port: description})."""

    def declare(self, node_id: str, kind: str, ports: Mapping[str, str]) -> None:
        known = self.models.setdefault(node_id, (kind, {}))
        known[1].update(ports)

    def skill(self, node: py_trees.behaviour.Behaviour, described: NodeDescription, parent: ET.Element
              ) -> ET.Element:
        if len(described.calls) > 1:
            seq = ET.SubElement(parent, "Sequence", name=node.name)
            for i, (skill, params) in enumerate(described.calls):
                self.action(skill, f"{node.name}[{i}] {skill}", dict(params), seq)
            return seq
        return self.action(str(described.skill), node.name, described.goal, parent)

    def action(self, skill: str, name: str, goal: Mapping[str, Any], parent: ET.Element) -> ET.Element:
        node_id = _camel(skill)
        attrs = {"name": name}
        ports: dict[str, str] = {}
        for key, value in goal.items():
            port = re.sub(r"\W", "_", str(key))
            if port in self.variables:
                attrs[port] = "{" + port + "}"
                ports[port] = f"from the blackboard entry {port} (a monitored variable) when the skill starts"
            else:
                attrs[port] = _port_value(value)
                ports[port] = f"skill parameter (learned: {_port_value(value)})"
        self.declare(node_id, "Action", ports)
        return ET.SubElement(parent, node_id, attrs)

    def leaf(self, node: py_trees.behaviour.Behaviour, described: NodeDescription, parent: ET.Element
             ) -> ET.Element:
        cls = type(node)
        from_py_trees = cls.__module__.startswith("py_trees")
        node_id = _camel(node.name if from_py_trees else cls.__name__)
        attrs = {"name": node.name}
        ports: dict[str, str] = {}
        if described.behaviour is not None:
            attrs["behaviour"] = described.behaviour
            ports["behaviour"] = f"behaviour of this {node_id}"
        kind = "Condition" if described.kind is NodeKind.CONDITION else "Action"
        self.declare(node_id, kind, ports)
        return ET.SubElement(parent, node_id, attrs)

    def guard_text(self, node: py_trees.behaviour.Behaviour, described: NodeDescription) -> tuple[str, str]:
        expression = str(described.expression)
        return expression, self.translator.translate(expression, node.name)

    def element(self, node: py_trees.behaviour.Behaviour, parent: ET.Element,
                parent_node: py_trees.behaviour.Behaviour | None, grandparent: py_trees.behaviour.Behaviour | None
                ) -> ET.Element:
        described = describe(node)
        kind = described.kind
        if kind is NodeKind.GUARD and isinstance(node, py_trees.decorators.Decorator):
            return self.guard(node, described, parent, parent_node, grandparent)
        if kind is NodeKind.GUARD:
            expression, script = self.guard_text(node, described)
            parent.append(_comment(f"{node.name}: {expression}"))
            return ET.SubElement(parent, "ScriptCondition", name=node.name, code=script)
        if isinstance(node, py_trees.composites.Composite):
            return self.composite(node, parent, parent_node)
        if isinstance(node, py_trees.decorators.Decorator):
            return self.decorator(node, parent, parent_node)
        if kind is NodeKind.SKILL:
            return self.skill(node, described, parent)
        return self.leaf(node, described, parent)

    def composite(self, node: py_trees.composites.Composite, parent: ET.Element,
                  parent_node: py_trees.behaviour.Behaviour | None) -> ET.Element:
        memory = isinstance(node, (py_trees.composites.Sequence, py_trees.composites.Selector)) and node.memory
        attrs = {"name": node.name}
        if isinstance(node, py_trees.composites.Selector):
            tag = "Fallback" if memory else "ReactiveFallback"
        elif isinstance(node, py_trees.composites.Parallel):
            tag = "Parallel"
            policy = node.policy
            n = len(node.children)
            if isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnOne):
                attrs.update(success_count="1", failure_count=str(max(n, 1)))
            elif isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnSelected):
                attrs.update(success_count=str(len(policy.children)), failure_count="1")
            else:
                attrs.update(success_count="-1", failure_count="1")
        elif isinstance(node, py_trees.composites.Sequence):
            tag = "Sequence" if memory else "ReactiveSequence"
        else:
            tag = _camel(type(node).__name__)
            self.declare(tag, "Control", {})
        element = ET.SubElement(parent, tag, attrs)
        for child in node.children:
            self.element(child, element, node, parent_node)
        return element

    def decorator(self, node: py_trees.decorators.Decorator, parent: ET.Element,
                  parent_node: py_trees.behaviour.Behaviour | None) -> ET.Element:
        d = py_trees.decorators
        attrs = {"name": node.name}
        if isinstance(node, d.Inverter):
            tag = "Inverter"
        elif isinstance(node, d.Timeout):
            tag = "Timeout"
            attrs["msec"] = str(int(round(node.duration * 1000)))
        elif isinstance(node, d.Retry):
            tag = "RetryUntilSuccessful"
            attrs["num_attempts"] = str(node.num_failures)
        elif isinstance(node, d.Repeat):
            tag = "Repeat"
            attrs["num_cycles"] = str(node.num_success)
        else:
            tag = _camel(type(node).__name__)
            self.declare(tag, "Decorator", {})
        element = ET.SubElement(parent, tag, attrs)
        self.element(node.decorated, element, node, parent_node)
        return element

    def guard(self, node: py_trees.decorators.Decorator, described: NodeDescription, parent: ET.Element,
              parent_node: py_trees.behaviour.Behaviour | None, grandparent: py_trees.behaviour.Behaviour | None
              ) -> ET.Element:
        expression, script = self.guard_text(node, described)
        note = _comment(f"{node.name}: {expression}")
        if isinstance(parent_node, py_trees.composites.Selector):
            parent.append(note)
            child = self.element(node.decorated, parent, node, parent_node)
            _add_while(child, script)
            return child
        if (isinstance(parent_node, py_trees.composites.Sequence) and not parent_node.memory
                and isinstance(grandparent, py_trees.composites.Selector)
                and all(not c.children and describe(c).kind is not NodeKind.SKILL
                        for c in parent_node.children[: parent_node.children.index(node)])):
            parent.insert(0, note)
            _add_while(parent, script)
            return self.element(node.decorated, parent, node, parent_node)
        wrapper = ET.SubElement(parent, "ReactiveSequence", name=node.name)
        wrapper.append(note)
        ET.SubElement(wrapper, "ScriptCondition", name=f"{node.name}?", code=script)
        self.element(node.decorated, wrapper, node, parent_node)
        return wrapper


def _add_while(element: ET.Element, script: str) -> None:
    current = element.get("_while")
    element.set("_while", script if current is None else f"({current}) && ({script})")


def to_btcpp(root: py_trees.behaviour.Behaviour, *, tree_id: str = "MainTree",
             guards: GuardSet | None = None, variables: Mapping[str, str] | None = None) -> str:
    """The tree as a BehaviorTree.CPP v4 XML document (with a ``<TreeNodesModel>`` for Groot2).

    ``guards`` gives the parameters inlined into guard scripts; ``variables`` (name → unit) the monitored variables,
    which become blackboard entries (scaled to SI when their unit is not SI)."""
    tree_id = re.sub(r"\W", "_", tree_id) or "MainTree"
    builder = _Builder(guards, dict(variables or {}))
    doc = ET.Element("root", BTCPP_format=BTCPP_FORMAT, main_tree_to_execute=tree_id)
    tree = ET.SubElement(doc, "BehaviorTree", ID=tree_id)
    builder.element(root, tree, None, None)
    if builder.translator.keys:
        doc.insert(0, _comment("blackboard entries the guard scripts read: " + "; ".join(
            f"{k} = {v}" for k, v in sorted(builder.translator.keys.items()))))
    model = ET.SubElement(doc, "TreeNodesModel")
    for node_id, (kind, ports) in sorted(builder.models.items()):
        entry = ET.SubElement(model, kind, ID=node_id)
        for port, description in sorted(ports.items()):
            ET.SubElement(entry, "input_port", name=port).text = description
    ET.indent(doc, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(doc, encoding="unicode") + "\n"
