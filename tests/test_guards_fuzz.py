"""The guard-file loader is total: any bytes in give a GuardSet or a GuardError naming FILE:LINE:COL, quickly.

Property-based (hypothesis) over mutated copies of the shipped guard file, random bytes and random expressions,
with a bounded number of examples so that the file runs in a few seconds; then hostile shapes (deep nesting, alias bombs, long sums, huge units and numbers, undecodable bytes, nested abs/min/max in
the BT.CPP export), each with its message. ``bench/fuzz_guards.py`` is the longer run.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive.export import MAX_SCRIPT_LENGTH, ExportError, guard_script
from executive.guards import GuardContext, GuardError, GuardSet, load_guards, parse_guards, shipped_guards
from executive.yamlfile import LIMITS
from tests.test_guards import ENTITY_TYPES, GRAPH, PANEL_SCHEMA

FUZZ = settings(max_examples=150, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SHIPPED = shipped_guards("panel_installation").read_bytes()
LOCATED = re.compile(r"(?P<path>.+):(?P<line>\d+):(?P<col>\d+): .+", re.DOTALL)
TOKENS = [
    " and ", " or ", " not ", "(", ")", "[", "]", "{", "}", ",", ":", "-", "+", "*", "/", "^", "<", "<=", "==", "!=",
    " m", " mm", " km", " m/s", "^2", "^103", "1e308", "9" * 400, "0.5", "'", '"', "&a ", "*a", "!!int ", "\n",
    "\t", "#", "holds(worker, panel)", "count('fixed', nail, any)", "abs(", "min(", "max(", "relation(",
    "worker_robot_distance", "robot_speed", "slot", "min_nails", "__import__", "\\", "é", "true", "false", "any",
]
CONTEXT = GuardContext({"worker_robot_distance": 1.0, "robot_speed": 0.5, "slot": 1.0, "nails_on_held_panel": 2.0},
                       GRAPH, ENTITY_TYPES)


def load(data: bytes, folder: Path) -> GuardSet | GuardError:
    """``load_guards`` on ``data`` with and without the schema: the set loaded against the schema, or the error.
    Fails the test on any other exception, a problem without FILE:LINE:COL, or a slow load."""
    path = folder / "guards.yaml"
    path.write_bytes(data)
    result: GuardSet | GuardError | None = None
    for schema in (None, PANEL_SCHEMA):
        start = time.perf_counter()
        try:
            result = load_guards(path, schema)
        except GuardError as err:
            assert err.problems, "a GuardError lists its problems"
            for problem in err.problems:
                match = LOCATED.fullmatch(str(problem))
                assert match is not None and match["path"] == str(path), problem
                assert int(match["line"]) >= 1 and int(match["col"]) >= 1, problem
            result = err
        assert time.perf_counter() - start < 5.0, f"loading took {time.perf_counter() - start:.1f} s"
    assert result is not None
    if isinstance(result, GuardSet):
        for name in result.guards:  # a loaded set evaluates and explains without raising, consistently
            assert result.explain(name, CONTEXT).value is result.evaluate(name, CONTEXT)
    return result


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    """The shipped guard file with 1 to 8 edits: deletions, insertions of tokens or bytes, repeated chunks."""
    data = bytearray(SHIPPED)
    for _ in range(draw(st.integers(1, 8))):
        pos = draw(st.integers(0, len(data)))
        op = draw(st.sampled_from(["delete", "token", "bytes", "repeat"]))
        if op == "delete":
            del data[pos : pos + draw(st.integers(1, 20))]
        elif op == "token":
            data[pos:pos] = draw(st.sampled_from(TOKENS)).encode()
        elif op == "bytes":
            data[pos:pos] = draw(st.binary(min_size=1, max_size=8))
        else:
            data[pos:pos] = bytes(data[pos : pos + draw(st.integers(1, 40))]) * draw(st.integers(2, 50))
    return bytes(data)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@FUZZ
@given(data=mutated())
def test_mutated_copies_of_the_shipped_file_load_or_raise_guard_error(data: bytes, folder: Path) -> None:
    load(data, folder)


@FUZZ
@given(data=st.binary(max_size=600))
def test_random_bytes_load_or_raise_guard_error(data: bytes, folder: Path) -> None:
    load(data, folder)


@FUZZ
@given(tokens=st.lists(st.sampled_from(TOKENS), max_size=30))
def test_random_expressions_load_or_raise_guard_error_and_export_or_raise_export_error(
    tokens: list[str], folder: Path
) -> None:
    expr = "".join(tokens)
    quoted = '"' + expr.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'
    data = f"version: 1\nparameters:\n  margin: 0.5 m\nguards:\n  g:\n    expr: {quoted}\n".encode()
    result = load(data, folder)
    if isinstance(result, GuardSet):
        try:
            script = guard_script(result.guards["g"].expr, result, dict(PANEL_SCHEMA.variables), name="g")
        except ExportError:
            return
        assert len(script) <= MAX_SCRIPT_LENGTH


@FUZZ
@given(text=st.text(max_size=300))
def test_any_text_parses_or_raises_guard_error(text: str) -> None:
    try:
        parse_guards(text, "t.yaml", PANEL_SCHEMA)
    except GuardError as err:
        assert all(str(p).startswith("t.yaml:") for p in err.problems)


# ------------------------------------------------------------------------------------------ hostile shapes


def problems_of(text: str | bytes, folder: Path) -> list[str]:
    path = folder / "hostile.yaml"
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(GuardError) as info:
        load_guards(path, PANEL_SCHEMA)
    return [str(p).replace(str(path), "h.yaml") for p in info.value.problems]


GUARD = "version: 1\nguards:\n  g:\n    expr: "


def test_an_undecodable_byte_is_located(folder: Path) -> None:
    assert problems_of(b"version: 1\nguards:\n  g:\n    expr: slot > \xff1\n", folder) == [
        "h.yaml:4:18: not UTF-8 text: byte 0xff at byte offset 41 (invalid start byte); expected UTF-8 text"]


def test_a_control_character_is_located(folder: Path) -> None:
    assert problems_of(GUARD + "slot > 1\x00\n", folder) == [
        "h.yaml:4:19: YAML syntax: character #x0000 is not allowed (special characters are not allowed); expected "
        "printable text"]


@pytest.mark.parametrize("text", ["[" * 1000, "a: " + "{b: " * 1000 + "1" + "}" * 1000, "- " * 1000 + "x"])
def test_deep_yaml_nesting_is_refused_not_recursed_into(text: str, folder: Path) -> None:
    (problem,) = problems_of(text, folder)
    # the one YAML reader's limit for every file (LIMITS.max_depth), not one of the guard files' own
    assert re.fullmatch(rf"h\.yaml:1:\d+: YAML syntax: nested deeper than {LIMITS.max_depth} levels; expected at most "
                        rf"{LIMITS.max_depth}", problem)


def test_a_yaml_alias_bomb_is_refused(folder: Path) -> None:
    lines = ["x0: &x0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"x{i}: &x{i} [" + ", ".join([f"*x{i - 1}"] * 9) + "]" for i in range(1, 9)]
    text = GUARD + "slot > 1\nattach:\n  behaviours:\n    " + "\n    ".join(lines) + "\n    position: *x8\n"
    start = time.perf_counter()
    assert problems_of(text, folder) == [  # the one YAML reader's alias limit (LIMITS.max_alias_expansion)
        f"h.yaml:10:9: YAML value: aliases stand for more than {LIMITS.max_alias_expansion} values and characters; "
        "expected fewer or shorter aliases"]
    assert time.perf_counter() - start < 1.0


def test_aliases_within_bounds_still_work() -> None:
    text = GUARD + "slot > 1\nattach:\n  behaviours:\n    position: &both [g]\n    reposition: *both\n"
    assert parse_guards(text, "a.yaml", PANEL_SCHEMA).attached("reposition") == ("g",)


def test_a_long_sum_is_an_error_not_a_recursion(folder: Path) -> None:
    assert problems_of(GUARD + " + ".join(["slot"] * 300) + " > 1\n", folder) == [
        "h.yaml:4:709: expression too long: more than 100 operations inside one another (a sum of 100 terms, say);"
        " expected a shorter expression, or several guards"]
    guards = parse_guards(GUARD + " + ".join(["slot"] * 99) + " > 1\n", "ok.yaml", PANEL_SCHEMA)  # just fits
    assert guards.evaluate("g", GuardContext({"slot": 1.0}))


@pytest.mark.parametrize(("unit", "col", "message"), [
    ("km^103/s", 13, "unit 'km^103/s': the power of km is too large; expected at most 99"),
    ("h^99", 13, "unit 'h^99' is out of range: its factor to SI does not fit a float; expected smaller powers"),
    ("m^" + "9" * 5000, 13, "unit 'm^" + "9" * 58 + "'...: the power of m is too large; expected at most 99"),
])
def test_huge_units_are_errors_not_overflows(unit: str, col: int, message: str, folder: Path) -> None:
    assert problems_of(GUARD + f"1 {unit} > robot_speed\n", folder) == [f"h.yaml:4:{col}: {message}"]


def test_huge_numbers_are_values(folder: Path) -> None:
    guards = parse_guards(GUARD + "worker_robot_distance < " + "9" * 5000 + " m\n", "n.yaml", PANEL_SCHEMA)
    assert guards.evaluate("g", GuardContext({"worker_robot_distance": 1e300}))
    assert problems_of("version: " + "1" * 5000 + "\nguards: {}\n", folder) == [
        "h.yaml:1:10: unsupported version '" + "1" * 40 + "'...; expected 1"]


def test_an_oversized_file_is_refused_unread(folder: Path) -> None:
    # the one YAML reader's size limit for every file (LIMITS.max_bytes); a whole-file problem has no line
    assert problems_of(GUARD + "true\n" + "#" * LIMITS.max_bytes + "\n", folder) == [
        f"h.yaml: cannot read: larger than {LIMITS.max_bytes} bytes; expected a file of at most that size"]


def test_many_problems_stop_the_reader(folder: Path) -> None:
    found = problems_of(GUARD + " or ".join(f"q{i} > 1" for i in range(5000)) + "\n", folder)
    assert len(found) == 101
    assert found[-1].endswith(": stopped after 100 problems")


@pytest.mark.parametrize("func", ["abs", "min", "max"])
def test_nested_abs_min_max_export_is_bounded_and_names_the_guard(func: str) -> None:
    tail = ")" if func == "abs" else ", y)"  # min(min(x, y), y): each level repeats the one inside
    expr = f"{func}(" * 16 + "x" + tail * 16 + " > 1"
    start = time.perf_counter()
    with pytest.raises(ExportError, match=r"^deep: its BT.CPP script would be longer than 10000 characters"):
        guard_script(expr, name="deep")
    assert time.perf_counter() - start < 1.0
    assert len(guard_script(f"{func}(" * 3 + "x" + tail * 3 + " > 1")) < 1000  # a few levels are fine


def test_guards_named_in_guards_are_bounded() -> None:
    text = "version: 1\nguards:\n  g0:\n    expr: x > 1\n" + "".join(
        f"  g{i}:\n    expr: g{i - 1} == g{i - 1}\n" for i in range(1, 20))  # each level doubles
    guards = parse_guards(text, "chain.yaml")
    with pytest.raises(ExportError, match="g19: its BT.CPP script would be longer than 10000 characters"):
        guard_script("g19", guards, name="g19")
