"""Tests of the guard language and guard files (executive/guards/, executive/units.py) and of ``wrc guards check``
(executive/commands/guards.py)."""

from __future__ import annotations

import argparse
import math
import random
import sys
import textwrap
import types
from collections.abc import Callable
from pathlib import Path

import pytest

from executive.guards import (
    GuardContext,
    GuardError,
    GuardSchema,
    GuardSet,
    load_guards,
    parse_guards,
    shipped_guards,
)
from executive.cli import main as wrc
from executive.commands.guards import add_parser, check_main
from executive.units import DIMENSIONLESS, LENGTH, Dim, UnitError, format_quantity, parse_unit
from executive.world import RelationKind, SemanticGraph
from skills import registry as skill_registry
from tests.demo_builder import VARIABLES

PANEL_SCHEMA = GuardSchema(
    variables={**VARIABLES, "panel_pose_error": "m", "slot": "count"},  # the demo's and 2 more
    entity_types={"worker", "robot", "panel", "nail_gun", "nail", "table", "wall", "floor"},
    relation_types={
        "contact": RelationKind.SPATIAL,
        "holding": RelationKind.KINEMATIC,
        "attached": RelationKind.KINEMATIC,
        "fixed": RelationKind.KINEMATIC,
    },
    behaviours={"pick", "position", "reposition", "nail", "release"},
    transitions={"t1", "t2", "t3"},
    known_behaviours=frozenset(skill_registry.available()),
)

# panel p1 held by the worker w1 and touching the wall; nails n1, n2 fix p1; the robot r1 holds the gun g1
ENTITY_TYPES = {"w1": "worker", "r1": "robot", "p1": "panel", "n1": "nail", "n2": "nail", "g1": "nail_gun",
                "wall": "wall"}
GRAPH = SemanticGraph.of([
    ("holding", "w1", "p1"),
    ("contact", "p1", "wall"),
    ("fixed", "n1", "p1"),
    ("fixed", "n2", "p1"),
    ("holding", "r1", "g1"),
])


def guard_file(exprs: dict[str, str], parameters: str = "") -> str:
    lines = ["version: 1", "parameters:" + ("" if parameters else " {}")]
    lines += [f"  {line}" for line in parameters.splitlines() if line]
    lines.append("guards:")
    for name, expr in exprs.items():
        lines += [f"  {name}:", f"    expr: {expr}"]
    return "\n".join(lines) + "\n"


def one(expr: str, variables: dict[str, float] | None = None, parameters: str = "") -> GuardSet:
    return parse_guards(guard_file({"g": expr}, parameters), "g.yaml", PANEL_SCHEMA)


def value(expr: str, variables: dict[str, float] | None = None, parameters: str = "") -> bool:
    context = GuardContext(variables or {}, GRAPH, ENTITY_TYPES)
    return one(expr, parameters=parameters).evaluate("g", context)


def errors(text: str, schema: GuardSchema | None = PANEL_SCHEMA, path: str = "g.yaml") -> list[str]:
    with pytest.raises(GuardError) as info:
        parse_guards(textwrap.dedent(text), path, schema)
    return [str(p) for p in info.value.problems]


# ------------------------------------------------------------------------------------------------ operators


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("worker_robot_distance < 2 m", True),  # distance 1.5 m
        ("worker_robot_distance <= 1.5 m", True),
        ("worker_robot_distance > 1.5 m", False),
        ("worker_robot_distance >= 1500 mm", True),
        ("worker_robot_distance == 150 cm", True),
        ("worker_robot_distance != 1.5 m", False),
        ("1 m < worker_robot_distance < 2 m", True),  # chained
        ("1 m < worker_robot_distance < 1.2 m", False),
        ("0 < nails_on_held_panel <= 2 < 3", True),
        ("nails_on_held_panel + 1 == 3", True),
        ("nails_on_held_panel - 1 == 1", True),
        ("nails_on_held_panel * 3 == 6", True),
        ("nails_on_held_panel / 4 == 0.5", True),
        ("-nails_on_held_panel == -2", True),
        ("+nails_on_held_panel == 2", True),
        ("2 + 3 * 4 == 14", True),  # precedence
        ("(2 + 3) * 4 == 20", True),
        ("10 - 4 - 3 == 3", True),  # left associative
        ("12 / 3 / 2 == 2", True),
        ("true", True),
        ("false", False),
        ("not false", True),
        ("true and false", False),
        ("true or false", True),
        ("false or false or true", True),
        ("true and true and false", False),
        ("not true or true", True),  # not binds tighter than or
        ("not (true or true)", False),
        ("true or true and false", True),  # and binds tighter than or
        ("not nails_on_held_panel < 1", True),  # not binds looser than comparison
        ("abs(-0.5 m) == 0.5 m", True),
        ("min(worker_robot_distance, 1 m) == 1 m", True),
        ("max(1 m, worker_robot_distance, 20 cm) == 1.5 m", True),
        ("robot_speed * 2 s == 1 m", True),  # robot speed 0.5 m/s
        ("robot_speed == 1.8 km/h", True),
        ("1 m / robot_speed == 2 s", True),
        ("9.81 m/s^2 * 1 s == 9.81 m/s", True),
        ("1e3 mm == 1 m", True),
        (".5 m == 500 mm", True),
        ("abs(180 deg - 3.14159265358979 rad) < 1e-9 rad", True),
        ("(holds(worker, panel)) == true", True),
    ],
)
def test_operators(expr: str, expected: bool) -> None:
    variables = {"worker_robot_distance": 1.5, "nails_on_held_panel": 2, "robot_speed": 0.5}
    assert value(expr, variables) is expected


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("holds(worker, panel)", True),
        ("holds(panel, worker)", False),  # kinematic: holder first
        ("holds(robot, nail_gun)", True),
        ("holds(robot, panel)", False),
        ("holds(robot, any)", True),
        ("holds(any, panel)", True),
        ("holding(worker, panel)", True),  # every relation type is a predicate of its own name
        ("contact(panel, wall)", True),
        ("contact(wall, panel)", True),  # spatial: either order
        ("contact(worker, wall)", False),
        ("relation(\"holding\", worker, panel)", True),
        ("relation(holding, worker, 'panel')", True),
        ("relation('contact', wall, panel)", True),
        ("fixed(nail, panel)", True),
        ("count(\"fixed\", nail, panel) == 2", True),
        ("count('fixed', nail, any) >= 2", True),
        ("count('fixed', panel, nail) == 0", True),
        ("count('contact', wall, panel) == 1", True),
        ("count('holding', any, any) == 2", True),
        ("holds(worker, panel) and not holds(robot, panel)", True),
    ],
)
def test_relation_predicates(expr: str, expected: bool) -> None:
    assert value(expr) is expected


def test_predicate_table_in_the_file() -> None:
    text = guard_file({"g": "nailed(nail, panel) and grips(robot, nail_gun)"}) + "predicates:\n  nailed: fixed\n  grips: holding\n"
    guards = parse_guards(text, "g.yaml", PANEL_SCHEMA)
    assert guards.evaluate("g", GuardContext({}, GRAPH, ENTITY_TYPES))


# ---------------------------------------------------------------------------------------------------- units


@pytest.mark.parametrize(
    ("unit", "scale", "dim"),
    [
        ("m", 1.0, LENGTH),
        ("mm", 1e-3, LENGTH),
        ("m/s", 1.0, Dim(length=1, time=-1)),
        ("km/h", 1 / 3.6, Dim(length=1, time=-1)),
        ("m/s^2", 1.0, Dim(length=1, time=-2)),
        ("deg", math.pi / 180, Dim(angle=1)),
        ("deg/s", math.pi / 180, Dim(angle=1, time=-1)),
        ("N*m", 1.0, Dim(length=2, time=-2, mass=1)),
        ("kg/m*s", 1.0, Dim(mass=1, length=-1, time=-1)),
        ("count", 1.0, DIMENSIONLESS),
        ("1", 1.0, DIMENSIONLESS),
        ("", 1.0, DIMENSIONLESS),
    ],
)
def test_parse_unit(unit: str, scale: float, dim: Dim) -> None:
    parsed = parse_unit(unit)
    assert parsed.scale == pytest.approx(scale)
    assert parsed.dim == dim


@pytest.mark.parametrize("unit", ["meters", "m//s", "m/s/s", "m s", "m^x"])
def test_parse_unit_errors(unit: str) -> None:
    with pytest.raises(UnitError):
        parse_unit(unit)


@pytest.mark.parametrize(
    ("literal", "si"),
    [("1.5 m", 1.5), ("200 mm", 0.2), ("0.5 s", 0.5), ("1.6 m/s", 1.6), ("10 deg", math.radians(10)),
     ("250 ms", 0.25), ("3.6 km/h", 1.0), ("2", 2.0), ("-3 cm", -0.03), ("1.5m", 1.5)],
)
def test_parameters_are_converted_to_si(literal: str, si: float) -> None:
    guards = one("true", parameters=f"p: {literal}")
    assert guards.parameters["p"][0] == pytest.approx(si)


def test_variables_are_converted_from_their_declared_unit() -> None:
    schema = GuardSchema({"gap": "mm"}, set(), {}, set(), set())
    guards = parse_guards(guard_file({"g": "gap < 1 cm"}), "g.yaml", schema)
    assert guards.evaluate("g", GuardContext({"gap": 9.0}))
    assert not guards.evaluate("g", GuardContext({"gap": 11.0}))


def test_format_quantity() -> None:
    assert format_quantity(0.8, LENGTH) == "0.8 m"
    assert format_quantity(2.0, DIMENSIONLESS) == "2"
    assert format_quantity(1.125, Dim(length=1, time=-1)) == "1.125 m/s"


@pytest.mark.parametrize(
    ("expr", "col", "message"),
    [
        ("worker_robot_distance < 2", 23, "cannot compare m and a plain number; expected both sides in the same unit "
                                          "(write the unit: 2 m)"),
        ("worker_robot_distance < robot_speed", 23, "cannot compare m and m/s"),
        ("worker_robot_distance + 1 s > 0 m", 23, "cannot add or subtract m and s"),
        ("robot_speed * 1 s < 10 deg", 19, "cannot compare m and rad"),
        ("1 m < 2 m < 3 s", 11, "cannot compare m and s"),
        ("min(1 m, 2 s) > 0 m", 1, "min() mixes units m, s"),
        ("holds(worker, panel) < 1", 22, "'<' compares a condition with a plain number"),
        ("nails_on_held_panel", 1, "guard 'g' is a plain number; expected a condition"),
        ("robot_speed + 1 m/s", 1, "guard 'g' is a number in m/s; expected a condition"),
        ("nails_on_held_panel and true", 1, "'and' needs conditions; found a plain number"),
        ("not robot_speed", 1, "'not' needs a condition; found a number in m/s"),
        ("-holds(worker, panel)", 1, "'-' applied to a condition"),
        ("1 m + true > 0 m", 7, "'+' needs a number; found a condition"),
    ],
)
def test_unit_and_type_errors(expr: str, col: int, message: str) -> None:
    (problem,) = errors(guard_file({"g": expr}))
    # the expression starts at column 11 of line 5 ("    expr: ...")
    assert problem.startswith(f"g.yaml:5:{10 + col}: ")
    assert message in problem


# ------------------------------------------------------------------------------------------------- no eval


@pytest.mark.parametrize(
    ("expr", "message"),
    [
        ("__import__('os').system('x')", "names starting with '__' are not allowed"),
        ("os.system('x') == 0", "attribute access"),
        ("open('x').read()", "attribute access"),
        ("slot[0] == 1", "subscripts"),
        ("(1).real == 1", "attribute access"),
        ("worker_robot_distance = 1 m", "expected '=='"),
        ("slot == 1 && true", "expected 'and'"),
        ("slot ** 2 == 1", "'**' is not an operator"),
        ("lambda: 1", "':' is not part of the guard language"),
        ("{1: 2}", "'{' is not part of"),
        ("`slot`", "unexpected character '`'"),
        ("slot ^ 2 == 1", "'^' is only for unit exponents"),
        ("2 meters < worker_robot_distance", "unknown unit 'meters'"),
        ("2 robot_speed < 1", "unknown unit 'robot_speed'"),
        ("(slot == 1", "expected ')'"),
        ("slot == 1)", "unexpected ')'"),
        ("slot ==", "unexpected end of expression"),
        ("slot == 'x", "unterminated string"),
        ("holds(worker, panel", "expected ',' or ')' in the call to holds()"),
        ("not", "unexpected end of expression"),
        ("slot == 1 and", "unexpected end of expression"),
        ("1 m/s^x > robot_speed", "expected an integer exponent"),
    ],
)
def test_rejected_syntax(expr: str, message: str) -> None:
    text = f"version: 1\nguards:\n  g:\n    expr: \"{expr}\"\n" if ":" in expr or "{" in expr or "`" in expr else \
        f"version: 1\nguards:\n  g:\n    expr: {expr}\n"
    (problem,) = errors(text)
    assert problem.startswith("g.yaml:4:")
    assert message in problem


def test_rejected_functions() -> None:
    problems = errors(guard_file({"a": "eval('1') == 1", "b": "getattr(slot, 'x')", "c": "system('ls')"}))
    assert len(problems) == 3
    assert all("unknown function" in p for p in problems)


def test_syntax_error_column_is_exact() -> None:
    (problem,) = errors(guard_file({"g": "slot == 1 and os.path"}))
    assert problem.startswith("g.yaml:5:27: ")  # the '.' after os


# ---------------------------------------------------------------------------------------------- file errors

CASES = [
    (  # unknown variable, with a suggestion
        """\
        version: 1
        guards:
          g:
            expr: wroker_robot_distance > 1 m
        """,
        ["g.yaml:4:11: unknown variable 'wroker_robot_distance' (did you mean 'worker_robot_distance'?)"],
    ),
    (  # unknown entity type, unknown relation type, wrong arity, unknown function
        """\
        version: 1
        guards:
          a:
            expr: holds(workr, panel)
          b:
            expr: relation("gripping", robot, panel)
          c:
            expr: holds(worker)
          d:
            expr: grasped(worker, panel)
          e:
            expr: count("fixed", nail) > 1
          f:
            expr: abs(1 m, 2 m) > 0 m
        """,
        [
            "g.yaml:4:17: unknown entity type 'workr' (did you mean 'worker'?)",
            "g.yaml:6:20: unknown relation type 'gripping'",
            "g.yaml:8:11: holds() takes 2 arguments, got 1",
            "g.yaml:10:11: unknown function 'grasped'",
            "g.yaml:12:11: count() takes 3 arguments, got 2",
            "g.yaml:14:11: abs() takes 1 argument, got 2",
        ],
    ),
    (  # an entity type used as a variable; a number as an entity type
        """\
        version: 1
        guards:
          a:
            expr: worker > 1
          b:
            expr: holds(worker, 1 m)
        """,
        ["g.yaml:4:11: 'worker' is an entity type, not a variable",
         "g.yaml:6:25: expected an entity type such as worker (or any) as an argument of holds()"],
    ),
    (  # typos in keys at every level
        """\
        version: 1
        gaurds:
          g:
            expr: true
        """,
        ["g.yaml:2:1: unknown key 'gaurds' in the file (did you mean 'guards'?)",
         "g.yaml:1:1: missing 'guards:' section"],
    ),
    (
        """\
        version: 1
        guards:
          g:
            exprs: slot > 1
            descrption: typo
        """,
        ["g.yaml:3:3: guard 'g' has no 'expr:'",
         "g.yaml:4:5: unknown key 'exprs' in guard 'g' (did you mean 'expr'?)",
         "g.yaml:5:5: unknown key 'descrption' in guard 'g' (did you mean 'description'?)"],
    ),
    (  # missing expr value, guard not a mapping
        """\
        version: 1
        guards:
          a:
            expr:
          b: slot > 1
        """,
        ["g.yaml:4:10: the expr of guard 'a' is missing",
         "g.yaml:5:6: guard 'b' is not a mapping"],
    ),
    (  # attach: unknown guard, unknown behaviour, unknown transition, not a list, unknown key
        """\
        version: 1
        guards:
          separation:
            expr: worker_robot_distance > 1 m
        attach:
          behaviours:
            position: [separaton]
            positon: [separation]
            release: separation
          transitions:
            t9: [separation]
          transition: {}
        """,
        [
            "g.yaml:7:16: unknown guard 'separaton' (did you mean 'separation'?)",
            "g.yaml:8:5: unknown behaviour 'positon' (did you mean 'position' or 'reposition'?)",
            "g.yaml:9:14: attach.behaviours.release is not a list",
            "g.yaml:11:5: unknown transition 't9'",
            "g.yaml:12:3: unknown key 'transition' in attach (did you mean 'transitions'?)",
        ],
    ),
    (  # version
        """\
        version: 2
        guards: {}
        """,
        ["g.yaml:1:10: unsupported version '2'; expected 1"],
    ),
    (
        """\
        guards: {}
        """,
        ["g.yaml:1:1: missing 'version: 1'"],
    ),
    (  # parameters: bad unit, no value, a name, a bad name, a clash with a variable; the uses are not re-reported
        """\
        version: 1
        parameters:
          t_r: 0.1 sec
          t_s:
          v: robot_speed * 2
          and: 1 m
          slot: 2
        guards:
          g:
            expr: worker_robot_distance > v * (t_r + t_s)
        """,
        [
            "g.yaml:3:12: unknown unit 'sec'",
            "g.yaml:4:7: parameter 't_s' has no value",
            "g.yaml:5:6: parameter 'v': a parameter must be a number with a unit",
            "g.yaml:6:3: 'and' cannot name a parameter",
            "g.yaml:7:3: parameter 'slot' has the name of a monitored variable",
        ],
    ),
    (  # predicates table: unknown relation type; its uses are not re-reported
        """\
        version: 1
        predicates:
          nailed: fixing
        guards:
          g:
            expr: nailed(nail, panel)
        """,
        ["g.yaml:3:11: predicate 'nailed' tests relation type 'fixing', which the policy does not declare; "
         "expected one of attached, contact, fixed, holding"],
    ),
    (  # duplicate keys
        """\
        version: 1
        guards:
          g:
            expr: true
          g:
            expr: false
        """,
        ["g.yaml:5:3: 'g' appears twice in guards"],
    ),
    (  # YAML syntax error
        """\
        version: 1
        guards:
          g:
            expr: [true
          h: x
        """,
        ["g.yaml:5:4: YAML syntax: "],
    ),
    (
        """\
        version: 1
        guards:
          g:
            expr: slot > 1: 2
        """,
        ["g.yaml:4:19: YAML syntax: mapping values are not allowed here"],
    ),
    (  # not a mapping at all; empty
        "- a\n- b\n",
        ["g.yaml:1:1: the file is not a mapping"],
    ),
    ("", ["g.yaml:1:1: empty file"]),
    (  # a multi-line folded expression: the error is placed on its own line and column
        """\
        version: 1
        guards:
          g:
            expr: >-
              worker_robot_distance >=
                robot_speed * 2 s
                + robot_stop_distance
        """,
        ["g.yaml:7:11: unknown variable 'robot_stop_distance'"],
    ),
]


@pytest.mark.parametrize(("text", "expected"), CASES)
def test_file_errors(text: str, expected: list[str]) -> None:
    problems = errors(text)
    assert len(problems) == len(expected), problems
    for want in expected:
        assert any(p.startswith(want) for p in problems), (want, problems)


def test_every_error_names_what_was_expected() -> None:
    for text, _ in CASES:
        with pytest.raises(GuardError) as info:
            parse_guards(textwrap.dedent(text), "g.yaml", PANEL_SCHEMA)
        for problem in info.value.problems:
            said = problem.text  # the field ("YAML syntax" for what the YAML reader refused) and the message
            assert "expected" in said or "YAML" in said or "appears twice" in said, problem


def test_all_errors_of_a_file_are_collected() -> None:
    text = """\
    version: 1
    guards:
      a:
        expr: os.system('x')
      b:
        expr: worker_robot_distance > 1 s
      c:
        exprs: true
    attach:
      behaviours:
        position: [a, z]
    """
    problems = errors(text)
    assert [p.split(": ")[0] for p in problems] == ["g.yaml:4:13", "g.yaml:6:33", "g.yaml:7:3", "g.yaml:8:5",
                                                   "g.yaml:11:19"]


def test_load_guards_reads_files(tmp_path: Path) -> None:
    path = tmp_path / "guards.yaml"
    path.write_text(guard_file({"g": "slot >= 1"}))
    guards = load_guards(path, PANEL_SCHEMA)
    assert guards.evaluate("g", GuardContext({"slot": 1}))
    path.write_text(guard_file({"g": "slto >= 1"}))
    with pytest.raises(GuardError, match=rf"{path}:5:11: unknown variable 'slto'"):
        load_guards(path, PANEL_SCHEMA)
    with pytest.raises(GuardError, match="cannot read"):
        load_guards(tmp_path / "missing.yaml")


def test_without_schema_only_syntax_and_units_are_checked() -> None:
    guards = parse_guards(guard_file({"g": "anything > 1 m and whatever(a, b)"}), "g.yaml")
    assert len(guards) == 1
    assert errors(guard_file({"g": "1 m < 2 s"}), schema=None) == [
        "g.yaml:5:15: cannot compare m and s; expected both sides in the same unit"
    ]
    with pytest.raises(RuntimeError, match="call check"):
        guards.evaluate("g", GuardContext({}))


def test_check_returns_the_set_and_raises_on_a_new_schema() -> None:
    guards = parse_guards(guard_file({"g": "slot >= 1"}), "g.yaml")
    assert guards.check(PANEL_SCHEMA) is guards
    other = GuardSchema({"count_of_slots": "count"}, set(), {}, set(), set())
    with pytest.raises(GuardError, match="unknown variable 'slot'"):
        guards.check(other)


# -------------------------------------------------------------------------------------------- shipped file


@pytest.fixture
def shipped() -> GuardSet:
    return load_guards(shipped_guards("panel_installation"), PANEL_SCHEMA)


def test_shipped_guards_check(shipped: GuardSet) -> None:
    assert {"separation", "nailed_before_release"} <= set(shipped.guards)
    assert shipped.attached("position") == ()  # guarded for what it moves, not for its name
    assert shipped.attached("position", moves={"arm", "chassis"}) == ("separation",)
    assert shipped.attached("chassis_to_location", moves={"chassis"}) == ("separation",)
    assert shipped.attached("release", moves={"tool"}) == ("nailed_before_release",)
    assert shipped.attached("grasp", moves={"tool"}) == ()
    assert shipped.attached("pick") == ()
    assert shipped.motion_guards == {"chassis": ("separation",), "arm": ("separation",)}


def test_unknown_shipped_policy() -> None:
    with pytest.raises(FileNotFoundError, match="shipped: panel_installation"):
        shipped_guards("bricklaying")


STOP = {0.0: (0.0, 0.0), 0.5: (0.35, 0.0875), 1.0: (0.6, 0.3)}
"""Stopping time (s) and distance (m) of the chassis from a speed (m/s) with its stop limits 2 m/s², 20 m/s³:
T_s = v / a + a / j, S_s = v T_s / 2 (the jerk-limited stop's closed form when v > a² / j)."""


def stopping(v_r: float) -> dict[str, float]:
    """The robot's monitored stopping variables at speed ``v_r`` (a chassis stop, `STOP`), the look-ahead ones the
    same (a robot that will not speed up meanwhile)."""
    t_s, s_s = STOP[v_r]
    return {"robot_speed": v_r, "stopping_time": t_s, "stopping_distance": s_s, "robot_speed_ahead": v_r,
            "stopping_time_ahead": t_s, "stopping_distance_ahead": s_s, "worker_speed": 0.0}


def protective_distance(v_r: float, v_approach: float = 1.6, v_worker: float = 0.0) -> float:
    """ISO/TS 15066 S_p with the shipped parameters and the robot's stopping time and distance at ``v_r``,
    computed independently of the guard file."""
    v_h, t_r, c, z = max(v_approach, v_worker, 1.6), 0.1, 0.2, 0.1
    t_s, s_s = STOP[v_r]
    return v_h * (t_r + t_s) + v_r * t_r + s_s + c + z


@pytest.mark.parametrize(
    ("distance", "speed", "expected"),
    [(0.5, 0.5, False), (3.0, 0.5, True), (0.5, 0.0, True), (0.45, 0.0, False),
     (protective_distance(0.5), 0.5, True), (protective_distance(0.5) - 1e-6, 0.5, False),
     (1.8, 1.0, False), (1.85, 1.0, True)],
)
def test_separation(shipped: GuardSet, distance: float, speed: float, expected: bool) -> None:
    context = GuardContext({"worker_robot_distance": distance, "approach_speed": 1.6, **stopping(speed)})
    assert shipped.evaluate("separation", context) is expected


@pytest.mark.parametrize(("distance", "approach", "worker", "expected"),
                         [(1.2, 0.0, 0.0, True), (1.15, 0.0, 0.0, False), (1.3, 2.0, 0.0, False),
                          (1.35, 2.0, 0.0, True), (1.3, 0.0, 2.0, False), (1.35, 0.5, 2.0, True)])
def test_separation_takes_the_fastest_of_the_worker_s_speed_their_approach_and_the_floor(
    shipped: GuardSet, distance: float, approach: float, worker: float, expected: bool
) -> None:
    """v_h = max(worker_speed, approach_speed, 1.6 m/s): the worker's own speed counts, not only its component
    towards the robot, which dips as they turn."""
    limit = protective_distance(0.5, approach, worker)
    assert limit < distance if expected else limit > distance
    context = GuardContext({"worker_robot_distance": distance, "approach_speed": approach,
                            **stopping(0.5), "worker_speed": worker})
    assert shipped.evaluate("separation", context) is expected


def test_separation_uses_the_look_ahead_stopping_time_and_distance(shipped: GuardSet) -> None:
    """The same distance and speed: safe with the stop the world bounds a look-ahead later, not with a longer one
    (the chassis' motion limits, 0.5 m/s² and 2 m/s³, need 1.25 s and 0.31 m from 0.5 m/s); and at rest S_p shrinks
    to v_h T_r + C + Z."""
    moving = {"worker_robot_distance": 1.2, "approach_speed": 0.0, "worker_speed": 0.0, "robot_speed": 0.5,
              "robot_speed_ahead": 0.5, "stopping_time": 0.35, "stopping_distance": 0.0875}
    assert shipped.evaluate("separation", GuardContext({**moving, "stopping_time_ahead": 0.35,
                                                        "stopping_distance_ahead": 0.0875}))
    assert not shipped.evaluate("separation", GuardContext({**moving, "stopping_time_ahead": 1.25,
                                                            "stopping_distance_ahead": 0.0875}))
    assert not shipped.evaluate("separation", GuardContext({**moving, "stopping_time_ahead": 0.35,
                                                            "stopping_distance_ahead": 0.31}))
    assert not shipped.evaluate("separation", GuardContext(moving))  # unknown look-ahead stop: fail safe
    at_rest = GuardContext({"worker_robot_distance": 0.47, "approach_speed": 0.0, **stopping(0.0)})
    assert shipped.evaluate("separation", at_rest) and protective_distance(0.0, 0.0) == pytest.approx(0.46)


def test_separation_explains_why_it_is_false(shipped: GuardSet) -> None:
    context = GuardContext({"worker_robot_distance": 0.5, "approach_speed": 1.6, **stopping(0.5)})
    explanation = shipped.explain("separation", context)
    assert not explanation.value
    assert explanation.terms == ("worker_robot_distance = 0.5 m < 1.158 m",)
    assert str(explanation) == "separation: false: worker_robot_distance = 0.5 m < 1.158 m"
    assert shipped.explain("separation", GuardContext({"worker_robot_distance": 3, "approach_speed": 1.6,
                                                        **stopping(0.5)})).value


def test_nailed_before_release(shipped: GuardSet) -> None:
    assert shipped.evaluate("nailed_before_release", GuardContext({"nails_on_held_panel": 2}))
    explanation = shipped.explain("nailed_before_release", GuardContext({"nails_on_held_panel": 1}))
    assert explanation.terms == ("nails_on_held_panel = 1 < min_nails = 2",)


def test_failing(shipped: GuardSet) -> None:
    context = GuardContext({"worker_robot_distance": 3.0, "approach_speed": 1.6, "nails_on_held_panel": 0,
                            **stopping(0.5)})
    assert shipped.failing(shipped.attached("position"), context) == []
    (failed,) = shipped.failing(shipped.attached("release"), context)
    assert failed.guard == "nailed_before_release"


def test_evaluating_runs_what_check_compiled(shipped: GuardSet, monkeypatch: pytest.MonkeyPatch) -> None:
    # What keeps a guard cheap enough to run every tick: evaluate() calls the closures check() compiled and never
    # parses, checks or compiles again. (Its speed is a benchmark's business, not asserted here.)
    import executive.guards.file as guard_file

    def never(*_: object, **__: object) -> None:
        raise AssertionError("evaluating a checked guard parsed, checked or compiled it again")

    for name in ("parse_expression", "Checker", "compile_expression"):
        monkeypatch.setattr(guard_file, name, never)
    n = 2000
    moving = {"approach_speed": 0.0, **stopping(0.5)}
    values = [shipped.evaluate("separation", GuardContext({"worker_robot_distance": 0.001 * i, **moving}))
              for i in range(n)]
    # false closer than S_p = 1.6 m/s * (0.1 s + 0.35 s) + 0.5 m/s * 0.1 s + 0.0875 m + 0.2 m + 0.1 m = 1.1575 m
    first = values.index(True)
    assert values == [False] * first + [True] * (n - first) and abs(0.001 * first - 1.1575) <= 0.001
    explanation = shipped.explain("separation", GuardContext({"worker_robot_distance": 0.8, **moving}))
    assert str(explanation) == "separation: false: worker_robot_distance = 0.8 m < 1.158 m"


# ------------------------------------------------------------------------------------------ fail safe


@pytest.mark.parametrize(
    ("expr", "variables", "reason"),
    [
        ("slot >= 1", {}, "variable 'slot' is missing"),
        ("slot >= 1", {"slot": float("nan")}, "variable 'slot' is nan"),
        ("slot >= 1", {"slot": None}, "variable 'slot' is None"),
        ("not (slot < 1)", {}, "variable 'slot' is missing"),  # not of unknown is unknown
        ("true and slot > 1", {}, "variable 'slot' is missing"),
        ("false or slot > 1", {}, "variable 'slot' is missing"),
        ("1 / slot > 0", {"slot": 0}, "division by zero in 1 / slot"),
        ("slot * worker_robot_distance > 0 m", {"slot": 0, "worker_robot_distance": math.inf}, "NaN"),
        ("slot >= 1", {"slot": "three"}, "cannot evaluate"),
    ],
)
def test_unknown_values_make_a_guard_false(expr: str, variables: dict[str, float], reason: str) -> None:
    guards = one(expr)
    context = GuardContext(variables, GRAPH, ENTITY_TYPES)
    assert guards.evaluate("g", context) is False
    explanation = guards.explain("g", context)
    assert explanation.value is False
    assert explanation.reason is not None and reason in explanation.reason
    assert "fail safe" in str(explanation)


@pytest.mark.parametrize(
    ("expr", "expected"),
    [("slot > 1 or true", True), ("true or slot > 1", True), ("false and slot > 1", False),
     ("slot > 1 and false", False)],
)
def test_unknowns_that_do_not_decide_the_value(expr: str, expected: bool) -> None:
    """Kleene logic: 'true or unknown' is true, 'false and unknown' is false."""
    assert one(expr).evaluate("g", GuardContext({})) is expected


def test_infinity_is_a_value() -> None:
    """No worker in view may be reported as an infinite distance: the robot may move."""
    guards = one("worker_robot_distance > 2 m")
    assert guards.evaluate("g", GuardContext({"worker_robot_distance": math.inf}))


def test_an_entity_without_a_type_makes_a_predicate_unknown() -> None:
    guards = one("not holds(worker, panel)")
    context = GuardContext({}, GRAPH, {k: v for k, v in ENTITY_TYPES.items() if k != "w1"})
    explanation = guards.explain("g", context)
    assert not explanation.value
    assert "entity 'w1' in relation 'holding' has no type" in (explanation.reason or "")


def test_explain_terms() -> None:
    guards = parse_guards(
        guard_file({
            "a": "slot >= 1 and nails_on_held_panel >= 2 and holds(worker, panel)",
            "b": "not holds(worker, panel)",
            "c": "slot >= 1 or contact(worker, wall)",
            "d": "1 m < worker_robot_distance < 2 m",
        }),
        "g.yaml",
        PANEL_SCHEMA,
    )
    context = GuardContext({"slot": 0, "nails_on_held_panel": 3, "worker_robot_distance": 2.5}, GRAPH, ENTITY_TYPES)
    assert guards.explain("a", context).terms == ("slot = 0 < 1",)
    context_2 = GuardContext({"slot": 0, "nails_on_held_panel": 1}, GRAPH, ENTITY_TYPES)
    assert guards.explain("a", context_2).terms == ("slot = 0 < 1", "nails_on_held_panel = 1 < 2")
    assert guards.explain("b", context).terms == ("holds(worker, panel) is true: w1 holding p1",)
    assert guards.explain("c", context).terms == ("slot = 0 < 1", "contact(worker, wall) is false")
    assert guards.explain("d", context).terms == ("worker_robot_distance = 2.5 m >= 2 m",)


def test_unknown_guard_name(shipped: GuardSet) -> None:
    with pytest.raises(KeyError, match="known: separation"):
        shipped.evaluate("seperation", GuardContext({}))


# --------------------------------------------------------------------------------------------------- CLI


def guards_check(argv: list[str]) -> int:
    """``wrc guards check ARGV...`` through the command's own parser."""
    parser = argparse.ArgumentParser(prog="wrc")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["guards", "check", *argv])
    return int(args.func(args))


def test_cli_ok_without_policy(capsys: pytest.CaptureFixture[str]) -> None:
    assert guards_check([str(shipped_guards("panel_installation"))]) == 0
    assert capsys.readouterr().out.startswith("ok: 2 guards")


def test_cli_reports_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(guard_file({"g": "1 m < 2 s", "h": "os.x"}))
    assert guards_check([str(path)]) == 2  # bad input, as every wrc command
    err = capsys.readouterr().err
    assert f"{path}:5:15: cannot compare m and s" in err
    assert f"{path}:7:13: '.' (attribute access)" in err


def test_cli_with_policy(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    fake = types.ModuleType("executive.policy")
    fake.schema_from_policy = lambda path, known_behaviours: PANEL_SCHEMA  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "executive.policy", fake)
    import executive

    monkeypatch.setattr(executive, "policy", fake, raising=False)
    path = tmp_path / "g.yaml"
    path.write_text(guard_file({"g": "slto > 1"}))
    assert guards_check([str(path), "--policy", "p"]) == 2
    assert "unknown variable 'slto' (did you mean 'slot'?)" in capsys.readouterr().err
    assert guards_check([str(shipped_guards("panel_installation")), "--policy", "p"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "ok: 2 guards" and len(out) == 2
    assert out[0].endswith(":53:5: note: behaviour 'detach' is a known skill this policy does not use")


def test_cli_subcommand_wiring() -> None:
    parser = argparse.ArgumentParser(prog="wrc")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["guards", "check", "x.yaml", "--policy", "p"])
    assert args.func is check_main
    assert (args.guards, args.policy) == ("x.yaml", "p")


SHIPPED_POLICY = Path(__file__).resolve().parent.parent / "policies" / "panel_installation" / "policy.yaml"


def test_wrc_guards_check_against_a_real_policy(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``wrc guards check --policy`` reads the policy's own names: what it accepts and refuses is the policy's."""
    shipped = str(shipped_guards("panel_installation"))
    assert wrc(["guards", "check", shipped, "--policy", str(SHIPPED_POLICY)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "ok: 2 guards"  # no "(syntax and units only ...)": names were checked
    # The primitives some operators call are guarded by what they move (attach.motion); detach is named and this
    # policy does not use it: a note, not a problem.
    assert [line.split(": note: ")[1] for line in out[:-1]] == [
        "behaviour 'detach' is a known skill this policy does not use"]

    path = tmp_path / "g.yaml"
    path.write_text(guard_file({"g": "protective_distance < worker_robot_distance and holds(robot, nail_gun)",
                                "h": "slto > 1"}) + "attach:\n  behaviours:\n    positoin: [g]\n"
                    "  transitions:\n    t19: [h]\n    t20: [h]\n")
    assert wrc(["guards", "check", str(path), "--policy", str(SHIPPED_POLICY)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"{path}:7:11: unknown variable 'slto' (did you mean 'slot'?); expected a monitored variable "
        "(approach_speed, nails_on_held_panel, panel_pose_error, protective_distance, robot_speed, "
        "robot_speed_ahead, slot, stopping_distance, stopping_distance_ahead, stopping_time, stopping_time_ahead, "
        "worker_robot_distance, worker_speed) or a parameter",
        f"{path}:10:5: unknown behaviour 'positoin' (did you mean 'position' or 'reposition'?); expected one of "
        "grasp, position, release, reposition",
        f"{path}:13:5: unknown transition 't20' (did you mean 't2' or 't0' or 't12'?); expected one of t0, t1, "
        "t10, t11, t12, t13, t14, t15, t16, t17, t18, t19, t2, t3, t4, t5, t6, t7, t8, t9",
        "3 problem(s)",
    ]
    # without the policy the same file is fine: names are taken on trust
    assert wrc(["guards", "check", str(path)]) == 0
    assert capsys.readouterr().out == "ok: 2 guards (syntax and units only; pass --policy to check names)\n"


def test_wrc_guards_check_with_a_bad_policy(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shipped = str(shipped_guards("panel_installation"))
    assert wrc(["guards", "check", shipped, "--policy", str(tmp_path / "missing.yaml")]) == 2
    assert capsys.readouterr().err.startswith(f"{tmp_path / 'missing.yaml'}: cannot load the policy: ")
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: nonsense\n")
    assert wrc(["guards", "check", shipped, "--policy", str(bad)]) == 2
    assert capsys.readouterr().err.startswith(f"{bad}: cannot load the policy: ")


# -------------------------------------------------------------------------------------------------- fuzz

_ALPHABET = list("abcxyz_019 .,()[]<>=!+-*/^'\"#:{}&|`\\\n\t") + [
    " and ", " or ", " not ", " m", " mm", " m/s", "holds", "count", "slot", "worker", "panel", "relation",
    "__import__", "1e", "1.5", "true", "min(", "max(",
]


def test_fuzz_expressions_only_raise_guard_error() -> None:
    rng = random.Random(15066)
    for _ in range(3000):
        expr = "".join(rng.choice(_ALPHABET) for _ in range(rng.randint(0, 25)))
        text = "version: 1\nguards:\n  g:\n    expr: " + repr(expr).replace("\\'", "''") + "\n"
        try:
            guards = parse_guards(text, "f.yaml", PANEL_SCHEMA)
        except GuardError:
            continue
        explanation = guards.explain("g", GuardContext({"slot": 1.0}, GRAPH, ENTITY_TYPES))
        assert explanation.value is guards.evaluate("g", GuardContext({"slot": 1.0}, GRAPH, ENTITY_TYPES))


def test_fuzz_files_only_raise_guard_error() -> None:
    rng = random.Random(13855)
    base = (shipped_guards("panel_installation")).read_text()
    for _ in range(1500):
        chars = list(base)
        for _ in range(rng.randint(1, 6)):
            pos = rng.randrange(len(chars))
            op = rng.random()
            if op < 0.4:
                del chars[pos]
            elif op < 0.8:
                chars.insert(pos, rng.choice(_ALPHABET))
            else:
                chars[pos] = rng.choice(_ALPHABET)
        try:
            parse_guards("".join(chars), "f.yaml", PANEL_SCHEMA)
        except GuardError:
            pass


def test_deep_nesting_is_an_error_not_a_crash() -> None:
    for expr in ("(" * 2000 + "true" + ")" * 2000, "not " * 2000 + "true", "-" * 2000 + "1 > 0", "abs(" * 2000):
        (problem,) = errors(guard_file({"g": expr}))
        assert problem.startswith("g.yaml:5:")
        assert "expression nested too deeply; expected at most 50 levels" in problem


def _random_condition(rng: random.Random, depth: int = 0) -> str:
    def number(d: int) -> str:
        numbers: tuple[Callable[[], str], ...] = (
            lambda: rng.choice(["worker_robot_distance", "panel_pose_error", "robot_speed * 1 s", "2 m", "150 mm"]),
            lambda: f"{rng.choice(['1', '0', '0.5'])} m",
            lambda: f"count('fixed', nail, {rng.choice(['panel', 'any'])}) * 1 m",
            lambda: f"({number(d + 1)} {rng.choice('+-')} {number(d + 1)})",
            lambda: f"{number(d + 1)} {rng.choice('*/')} {rng.choice(['2', '0', 'slot'])}",
            lambda: (f"abs({number(d + 1)})" if rng.random() < 0.3
                     else f"{rng.choice(['min', 'max'])}({number(d + 1)}, 1 m)"),
        )
        return numbers[rng.randrange(6 if d < 3 else 3)]()

    conditions: tuple[Callable[[], str], ...] = (
        lambda: f"{number(depth)} {rng.choice(['<', '<=', '>', '>=', '==', '!='])} {number(depth)}",
        lambda: rng.choice(["holds(worker, panel)", "contact(any, wall)", "true", "false", "fixed(nail, any)"]),
        lambda: f"not {_random_condition(rng, depth + 1)}",
        lambda: (f"({_random_condition(rng, depth + 1)} {rng.choice(['and', 'or'])} "
                 f"{_random_condition(rng, depth + 1)})"),
        lambda: f"{number(depth)} < {number(depth)} <= {number(depth)}",
        lambda: f"({_random_condition(rng, depth + 1)})",
    )
    return conditions[rng.randrange(6 if depth < 3 else 2)]()


def test_fuzz_valid_expressions_evaluate_and_explain_consistently() -> None:
    rng = random.Random(2016)
    contexts = [
        GuardContext({}, GRAPH, ENTITY_TYPES),
        GuardContext({"worker_robot_distance": 1.0, "slot": 0, "robot_speed": 0.5}, GRAPH, ENTITY_TYPES),
        GuardContext({"worker_robot_distance": 2.0, "slot": 2, "robot_speed": 0.0, "panel_pose_error": 0.001},
                     GRAPH, ENTITY_TYPES),
    ]
    for _ in range(400):
        expr = _random_condition(rng)
        guards = parse_guards(f"version: 1\nguards:\n  g:\n    expr: \"{expr}\"\n", "f.yaml", PANEL_SCHEMA)
        for context in contexts:
            explanation = guards.explain("g", context)
            assert explanation.value is guards.evaluate("g", context), expr
            if not explanation.value:
                assert explanation.terms or explanation.reason, expr


@pytest.mark.parametrize(("check", "ok"), [("start", True), ("always", True), ("sometimes", False)])
def test_guard_check_mode(tmp_path: Path, check: str, ok: bool) -> None:
    path = tmp_path / "g.yaml"
    path.write_text(f"version: 1\nguards:\n  g:\n    expr: slot > 1\n    check: {check}\n")
    if ok:
        assert load_guards(path, PANEL_SCHEMA).guards["g"].check == check
    else:
        with pytest.raises(GuardError, match=r"g.yaml:5:\d+: check 'sometimes' of guard 'g' is not known; expected one of always, start"):
            load_guards(path, PANEL_SCHEMA)


def test_a_known_skill_the_policy_lacks_is_a_note_and_combined_behaviours_inherit_their_parts() -> None:
    text = """version: 1
guards:
  separation: {expr: worker_robot_distance >= 1 m}
attach:
  behaviours:
    chassis_to_location: [separation]
    arm_to_configuration: [separation]
    detach: [separation]
"""
    schema = GuardSchema({"worker_robot_distance": "m"}, set(), {}, {"arm_to_configuration+chassis_to_location"},
                         set(), known_behaviours=frozenset({"arm_to_configuration", "chassis_to_location", "detach"}))
    guards = parse_guards(text, "g.yaml", schema)
    assert guards.notes == [
        "g.yaml:6:5: note: behaviour 'chassis_to_location' is a known skill this policy does not use",
        "g.yaml:7:5: note: behaviour 'arm_to_configuration' is a known skill this policy does not use",
        "g.yaml:8:5: note: behaviour 'detach' is a known skill this policy does not use",
    ]
    assert guards.attached(behaviour="arm_to_configuration+chassis_to_location") == ("separation",)
    assert guards.attached(behaviour="grasp") == ()
    with pytest.raises(GuardError, match=r"g.yaml:8:5: unknown behaviour 'detach'"):
        parse_guards(text, "g.yaml", GuardSchema({"worker_robot_distance": "m"}, set(), {},
                                                  {"arm_to_configuration+chassis_to_location"}, set(),
                                                  known_behaviours=frozenset({"arm_to_configuration",
                                                                              "chassis_to_location"})))


@pytest.mark.parametrize("attach, message", [
    ("  motion:\n    wheels: [g]\n", "8:5: unknown key 'wheels' in attach.motion; expected one of chassis, arm, tool"),
    ("  motion:\n    arm: g\n", "8:10: attach.motion.arm is not a list; expected a list of guard names: [a, b]"),
    ("  motion: [separaton]\n", "7:12: unknown guard 'separaton'"),
])
def test_attach_motion_problems_name_the_place(attach: str, message: str) -> None:
    text = guard_file({"g": "worker_robot_distance > 1 m"}) + "attach:\n" + attach
    with pytest.raises(GuardError) as err:
        parse_guards(text, "g.yaml", PANEL_SCHEMA)
    assert f"g.yaml:{message}" in str(err.value)
