"""Guard conditions in YAML: a small expression language over monitored variables and relation predicates.

People write guards; learned transitions run only while the guards attached to them hold. See ``docs/guards.md``.
A guard file has ``parameters`` (named quantities with units), ``guards`` (name → ``expr`` and ``description``),
optional ``predicates`` (function name → relation type) and ``attach`` (behaviour or transition → guard names)::

    guards = load_guards("guards.yaml", schema)      # every problem in the file, as FILE:LINE:COL, at once
    guards.evaluate("separation", GuardContext(variables, graph, entity_types))
    guards.explain("separation", context)            # separation: false: worker_robot_distance = 0.8 m < 1.065 m

One module per step, each using only the ones before it:

* :mod:`~executive.guards.syntax`: tokens, the syntax tree (``Num``, ``Name``, ``Compare``, ...) and the
  parser, :func:`~executive.guards.syntax.parse_expression`;
* :mod:`~executive.guards.check`: names, arities, types and units against a :class:`GuardSchema`;
* :mod:`~executive.guards.evaluate`: compile to closures, evaluate, explain a false value;
* :mod:`~executive.guards.file`: the YAML guard file, :class:`GuardSet`, :func:`load_guards`.

Expressions are read by a hand-written tokenizer and recursive-descent parser and run as a tree of closures;
nothing is ever passed to ``eval``, ``exec`` or ``compile``. Units are checked before anything runs and every
number is converted to SI. Nothing here knows of panels: variables, entity types and relation types come from the
:class:`GuardSchema` the policy provides.

At run time a guard is evaluated in three-valued (Kleene) logic: a missing or NaN variable, an entity without a
type or a division by zero makes its sub-expression *unknown*; ``true or unknown`` is true, ``false and unknown``
is false, and a guard whose value is unknown is **false** (fail safe), with the reason in :meth:`GuardSet.explain`.
"""

from executive.guards.check import ANY_TYPE, DEFAULT_PREDICATES, GuardSchema
from executive.guards.evaluate import Explanation, GuardContext
from executive.guards.file import (
    ATTACH_KEYS,
    FORMAT_VERSION,
    GUARD_CHECKS,
    GUARD_KEYS,
    TOP_KEYS,
    Guard,
    GuardError,
    GuardSet,
    Problem,
    load_guards,
    parse_guards,
    shipped_guards,
)
from executive.guards.syntax import BUILTINS, KEYWORDS, MAX_DEPTH

__all__ = [
    "ANY_TYPE",
    "ATTACH_KEYS",
    "BUILTINS",
    "DEFAULT_PREDICATES",
    "FORMAT_VERSION",
    "GUARD_CHECKS",
    "GUARD_KEYS",
    "KEYWORDS",
    "MAX_DEPTH",
    "TOP_KEYS",
    "Explanation",
    "Guard",
    "GuardContext",
    "GuardError",
    "GuardSchema",
    "GuardSet",
    "Problem",
    "load_guards",
    "parse_guards",
    "shipped_guards",
]
