"""Every loader is total: any bytes in give the loaded object or the loader's own error naming ``FILE:LINE``.

Property-based (hypothesis): mutated copies of the shipped files (bytes, tokens, lines and the data tree changed),
random bytes, and hostile inputs that a careless loader would crash or hang on (an alias bomb, deep nesting, huge numbers,
``!!int x``, ...). ``bench/fuzz_loaders.py`` runs the same mutations for longer and counts the outcomes.
"""

from __future__ import annotations

import dataclasses
import json
import random
import re
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive.datafiles import resolve, shipped_names
from executive.observability import ObservabilityError, load_observability
from executive.policy import PolicyError, load_policy
from executive.problems import FileProblems, Problems, brief
from executive.recording import RecordingError, read_recording
from executive.yamlfile import LIMITS, YamlFileError, load_yaml, parse_yaml
from robot_models.model import RobotModelError
from robot_models.model import load as load_robot
from sim.panel_installation.strategy import StrategyError, load_strategy
from sim.panel_installation.task import TaskError, load_task

ROOT = Path(__file__).resolve().parents[1]
PLACES = list(load_task().places)


# --------------------------------------------------------------------------------------------------- the loaders


@dataclass(frozen=True)
class Loader:
    """A loader under test: its shipped input, how to call it, the one error it may raise."""

    name: str
    source: Path
    load: Callable[[Path], Any]
    error: type[FileProblems]
    file_name: str
    json_lines: bool = False
    lines: int | None = None
    """Only the first lines of the source (a shorter recording: faster examples)."""

    def original(self) -> bytes:
        data = self.source.read_bytes()
        if self.lines is None:
            return data
        return b"".join(data.splitlines(keepends=True)[:self.lines])

    def prepare(self, folder: Path) -> Path:
        """The path to write an input to (a robot description needs its URDF beside it)."""
        if self.name == "robot":
            shutil.copy(self.source.with_name("robot.urdf"), folder / "robot.urdf")
        return folder / self.file_name


LOADERS = {
    "policy": Loader("policy", ROOT / "policies/panel_installation/policy.yaml", load_policy, PolicyError,
                     "policy.yaml"),
    "perception": Loader("perception", ROOT / "policies/panel_installation/perception.yaml", load_observability,
                         ObservabilityError, "perception.yaml"),
    **{f"strategy:{name}": Loader(f"strategy:{name}", ROOT / f"sim/panel_installation/strategies/{name}.yaml",
                                  lambda path: load_strategy(path, places=PLACES), StrategyError, "strategy.yaml")
       for name in ("panel_first", "panel_and_gun", "two_then_two")},
    "task": Loader("task", ROOT / "sim/panel_installation/panel_installation.yaml", load_task, TaskError, "task.yaml"),
    "robot": Loader("robot", ROOT / "robot_models/mobile_manipulator/robot.yaml", load_robot, RobotModelError,
                    "robot.yaml"),
    "recording": Loader("recording", ROOT / "policies/panel_installation/demonstration.jsonl", read_recording,
                        RecordingError, "demo.jsonl", json_lines=True, lines=40),
}


# --------------------------------------------------------------------------------------------------- mutations

ALIAS_BOMB = ("a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
              + "".join(f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]\n" for a, b in zip("abcdefgh", "bcdefghi")))
"""The "billion laughs": 500 bytes standing for 9**9 strings."""

NASTY_YAML = [
    "[]", "{}", "null", "''", "-1", "0", "1e400", ".inf", "-.inf", ".nan", "!!int x", "!!bool maybe", "!!float x",
    "!!int 1", "!!str", "!foo bar", "!!set {a}", "!!binary x", "!!timestamp x", "!!python/name:os.system", "2001-12-14",
    "1" + "0" * 309, "9" * 4301, "0x" + "f" * 100, "0b" + "1" * 100, "1:2:3:4:5:6:7:8:9:10:11:12", "[" * 1000,
    "{" * 1000, "- " * 500 + "x", "*undefined", "&a [*a]", "&b {<<: *b}", "<<: 1", "\xff", "\x00", "\t", "'open",
    '"\\x"', "yes", "=", "? [a]: b", "[a, b, c]", "{a: 1}", "[[a, b], c]", "a" * 10000, "- a\n- b", ": :", "&x",
    "[robot, robot]", "[attached, robot, robot]", "[contact, panel_0, panel_0]", "{category: agent, type: []}",
]
"""Values of the right syntax and the wrong type, size or shape for a loader, and their neighbours."""

NASTY_DATA: list[Any] = [
    [], {}, None, "", -1, 0, 10**30, -(10**400), float("inf"), float("nan"), True, "x", [[]], {"a": []},
    ["robot", "robot"], ["attached", "robot", "robot"], [1, 2, 3], "a" * 500, 0.5, -1e300,
]
"""Values a data-tree mutation puts in place of another."""

NASTY_JSON = [
    "1" + "0" * 309, "9" * 4301, "[" * 5000 + "]" * 5000, "{\"a\":" * 3000 + "1" + "}" * 3000, "NaN", "-Infinity",
    "1e400", '"\\ud800"', "[]", "{}", "null", "true", "\"x\"", "-1", "0", "[\"contact\", \"robot\", \"robot\"]",
]


def _byte_edit(data: bytes, rng: random.Random) -> bytes:
    out = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        pos = rng.randrange(len(out) + 1)
        op = rng.choice(("flip", "insert", "delete", "special"))
        if op == "flip" and pos < len(out):
            out[pos] = rng.randrange(256)
        elif op == "insert":
            out[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 4)))
        elif op == "delete":
            del out[pos:pos + rng.randint(1, 16)]
        else:
            out[pos:pos] = rng.choice((b"\xff", b"\x00", b"\t", b"{", b"[", b"&a ", b"*a", b"!!", b":", b"- ", b"\n"))
    return bytes(out)


def _lines_edit(data: bytes, rng: random.Random) -> bytes:
    lines = data.splitlines(keepends=True) or [b""]
    for _ in range(rng.randint(1, 3)):
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        op = rng.choice(("delete", "duplicate", "swap", "indent", "dedent", "cut"))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(j, lines[i])
        elif op == "swap":
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "indent":
            lines[i] = b"  " + lines[i]
        elif op == "dedent":
            lines[i] = lines[i].lstrip(b" ")
        else:
            lines = lines[:i + 1]
            lines[-1] = lines[-1][:rng.randrange(len(lines[-1]) + 1)]
    return b"".join(lines)


_SCALAR = re.compile(rb"(?<=[:\[,-] )[^\s,\[\]{}#][^,\[\]{}#\n]*")


def _token_edit(data: bytes, rng: random.Random, json_lines: bool) -> bytes:
    """Replace scalars by nasty values (in YAML text, or inside one JSON record)."""
    if json_lines:
        lines = data.splitlines(keepends=True)
        i = rng.randrange(len(lines))
        spots = [m.span() for m in re.finditer(rb"(?<=[:\[,])[^:\[\],{}]+", lines[i])]
        if spots:
            a, b = rng.choice(spots)
            lines[i] = lines[i][:a] + rng.choice(NASTY_JSON).encode() + lines[i][b:]
        return b"".join(lines)
    spots = [m.span() for m in _SCALAR.finditer(data)]
    for _ in range(rng.randint(1, 3)):
        if not spots:
            break
        a, b = rng.choice(spots)
        data = data[:a] + rng.choice(NASTY_YAML).encode("utf-8", "surrogatepass") + data[b:]
        spots = [m.span() for m in _SCALAR.finditer(data)]
    return data


def _paths(tree: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(tree, dict):
        for key, value in tree.items():
            out += _paths(value, prefix + (key,))
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            out += _paths(value, prefix + (i,))
    return out


def _strings(tree: Any) -> list[str]:
    if isinstance(tree, dict):
        return [str(k) for k in tree] + [s for v in tree.values() for s in _strings(v)]
    if isinstance(tree, list):
        return [s for v in tree for s in _strings(v)]
    return [tree] if isinstance(tree, str) else []


def _mutate_tree(tree: Any, rng: random.Random) -> Any:
    """Change the data: a value replaced (by a nasty one or another string of the file), a key dropped, an item
    duplicated."""
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in _paths(tree) if p]
        if not paths:
            return rng.choice(NASTY_DATA)
        depth = rng.randint(1, max(len(p) for p in paths))  # every depth as likely: the top keys too
        path = rng.choice([p for p in paths if len(p) == depth] or paths)
        parent = tree
        for part in path[:-1]:
            parent = parent[part]
        last = path[-1]
        op = rng.choice(("nasty", "string", "drop", "duplicate"))
        if op == "nasty":
            parent[last] = rng.choice(NASTY_DATA)
        elif op == "string":
            parent[last] = rng.choice(_strings(tree) or ["x"])
        elif op == "drop":
            del parent[last]
        elif isinstance(parent, list):
            parent.insert(last, parent[last])
    return tree


def _tree_edit(data: bytes, rng: random.Random, json_lines: bool) -> bytes:
    if json_lines:
        lines = data.splitlines(keepends=True)
        i = rng.randrange(len(lines))
        record = _mutate_tree(json.loads(lines[i]), rng)
        lines[i] = json.dumps(record, separators=(",", ":")).encode() + b"\n"
        return b"".join(lines)
    tree = _mutate_tree(yaml.safe_load(data), rng)
    return yaml.safe_dump(tree, sort_keys=False).encode()


KINDS = ("bytes", "lines", "tokens", "tree", "random", "special")


def mutate(loader: Loader, kind: str, rng: random.Random) -> bytes:
    """A mutated copy of the loader's shipped input (or, for ``random`` and ``special``, another input)."""
    data = loader.original()
    if kind == "bytes":
        return _byte_edit(data, rng)
    if kind == "lines":
        return _lines_edit(data, rng)
    if kind == "tokens":
        return _token_edit(data, rng, loader.json_lines)
    if kind == "tree":
        return _tree_edit(data, rng, loader.json_lines)
    if kind == "random":
        return bytes(rng.randrange(256) for _ in range(rng.randint(0, 400)))
    special = [ALIAS_BOMB, "[" * 1000, "{a: " * 1000, "- " * 1000, "\xff", "", "---\n...\n---\n", "a: 1\na: 2\n",
               "!!python/object/apply:os.system [echo hi]", '{"kind": "header", "t": 1' + "0" * 309 + "}\n",
               '{"t": ' + "9" * 4301 + "}\n", "[" * 100000 + "\n"]
    text = rng.choice(special)
    if rng.random() < 0.5:  # inside the shipped file
        cut = rng.randrange(len(data) + 1)
        return data[:cut] + text.encode("utf-8") + data[cut:]
    return text.encode("utf-8")


@dataclass
class Outcome:
    """What one loader call gave."""

    result: str
    """``loaded``, ``error`` (the project's) or ``other`` (any other exception: a bug)."""
    seconds: float
    detail: str = ""


def run_loader(loader: Loader, path: Path, data: bytes) -> Outcome:
    """Write ``data`` to ``path`` and load it; the project's error must name the file and a line on every
    problem (and the column, where it is known)."""
    path.write_bytes(data)
    start = time.perf_counter()
    try:
        loader.load(path)
    except loader.error as err:
        seconds = time.perf_counter() - start
        bad = [p for p in err.problems if not re.match(re.escape(str(path)) + r":[1-9]\d*(:[1-9]\d*)?: ", p)]
        if bad or not err.problems:
            return Outcome("other", seconds, f"a problem without FILE:LINE: {bad[:1] or 'none'}")
        return Outcome("error", seconds, err.problems[0])
    except Exception as err:  # noqa: BLE001 - anything else is what we look for
        return Outcome("other", time.perf_counter() - start, f"{type(err).__name__}: {str(err)[:300]}")
    return Outcome("loaded", time.perf_counter() - start)


# --------------------------------------------------------------------------------------------------- properties

EXAMPLES = {"policy": 60, "recording": 150}
"""Examples per loader (the pure-Python YAML reader takes ~40 ms for the policy); 200 for the small files."""


@pytest.mark.parametrize("name", list(LOADERS))
def test_a_loader_gives_its_object_or_its_error_for_any_input(name: str, tmp_path: Path) -> None:
    loader = LOADERS[name]
    path = loader.prepare(tmp_path)

    @settings(max_examples=EXAMPLES.get(name, 200), deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(kind=st.sampled_from(KINDS), rng=st.randoms(use_true_random=False))
    def check(kind: str, rng: random.Random) -> None:
        outcome = run_loader(loader, path, mutate(loader, kind, rng))
        assert outcome.result != "other", outcome.detail
        assert outcome.seconds < 5.0, f"{kind}: {outcome.seconds:.1f} s"

    check()


@pytest.mark.parametrize("name", list(LOADERS))
def test_the_shipped_input_loads(name: str, tmp_path: Path) -> None:
    loader = LOADERS[name]
    assert run_loader(loader, loader.prepare(tmp_path), loader.original()).result == "loaded"


# --------------------------------------------------------------------------------------------------- the cases found

YAML_LOADERS = [name for name in LOADERS if not LOADERS[name].json_lines]


@pytest.mark.parametrize("name", YAML_LOADERS)
def test_an_alias_bomb_fails_at_once(name: str, tmp_path: Path) -> None:
    loader = LOADERS[name]
    path = loader.prepare(tmp_path)
    outcome = run_loader(loader, path, ALIAS_BOMB.encode())
    assert outcome.result == "error" and outcome.seconds < 1.0, outcome
    assert f"aliases stand for more than {LIMITS.max_alias_expansion} values and characters" in outcome.detail


@pytest.mark.parametrize("name", YAML_LOADERS)
def test_deep_nesting_and_bad_bytes_name_the_line(name: str, tmp_path: Path) -> None:
    loader = LOADERS[name]
    path = loader.prepare(tmp_path)
    outcome = run_loader(loader, path, b"a: " + b"[" * 1000)
    assert outcome.detail == f"{path}:1:103: YAML syntax: nested deeper than 100 levels; expected at most 100"
    outcome = run_loader(loader, path, b"a: 1\nb: \xff\n")
    assert outcome.detail == (f"{path}:2:4: not UTF-8 text: byte 0xff at byte offset 8 (invalid start byte); "
                              "expected UTF-8 text")


@pytest.mark.parametrize(("text", "expected"), [
    ("a: !!int x", ':1:4: YAML value: !!int: expected an integer, found "x"'),
    ("a: !!bool maybe", ':1:4: YAML value: !!bool: expected true or false, found "maybe"'),
    ("a: !!float x", ':1:4: YAML value: !!float: expected a number, found "x"'),
    ("a: 1\nb: !foo 1", ':2:4: YAML value: unsupported tag "!foo"'),
    ("a: !!python/name:os.system", ':1:4: YAML value: unsupported tag "!!python/name:os.system"'),
    ("a: " + "9" * 4301, ":1:4: YAML value: !!int: expected an integer of at most 1000 characters"),
    ("a: 1" + "0" * 309, ":1:4: YAML value: !!int: expected an integer smaller than 2**63 in magnitude"),
    ("a: &a [*a]", ":1:4: YAML value: an alias refers to the node that contains it"),
    ("a: 1\na: 2", ':2:1: YAML value: duplicate key "a" (first on line 1)'),
    ("a:\n  b: \x07", ":2:6: YAML syntax: character #x0007 is not allowed"),
])
def test_the_yaml_reader_turns_bad_values_into_file_line_errors(text: str, expected: str) -> None:
    with pytest.raises(YamlFileError) as info:
        parse_yaml(text, "f.yaml")
    assert str(info.value).startswith("f.yaml" + expected), str(info.value)
    assert len(str(info.value)) < 400


def test_the_yaml_reader_reads_plain_data_with_lines() -> None:
    data = parse_yaml("a: [1, 2.5, true, null, 2001-12-14]\nb:\n  c: =\n  d: &x {e: 1}\n  f: *x\n")
    assert data == {"a": [1, 2.5, True, None, "2001-12-14"], "b": {"c": "=", "d": {"e": 1}, "f": {"e": 1}}}
    assert data.line_of("b") == 2 and data["b"].line_of("c") == 3 and data["a"].line_at(4) == 1


def test_the_yaml_reader_hands_out_a_fresh_copy_of_a_text_read_before(tmp_path: Path) -> None:
    path = tmp_path / "a.yaml"
    path.write_text("a: [1, 2]\nb: {c: 3}\n", encoding="utf-8")
    first = load_yaml(path)
    first["a"].append(99)  # a caller changing what it was given changes nothing for the next one
    first["b"]["c"] = 4
    again = load_yaml(path)
    assert again == {"a": [1, 2], "b": {"c": 3}} and again is not first
    assert again.line_of("b") == 2 and again["a"].line_at(1) == 1
    path.write_text("a: [1, 2]\nb: {c: 5}\n", encoding="utf-8")
    assert load_yaml(path)["b"]["c"] == 5  # a changed file is read anew
    with pytest.raises(YamlFileError, match=r"other\.yaml:2:1: YAML value: duplicate key"):
        parse_yaml("a: 1\na: 2", tmp_path / "other.yaml")
    with pytest.raises(YamlFileError, match=r"other\.yaml:2:1: YAML value: duplicate key"):
        parse_yaml("a: 1\na: 2", tmp_path / "other.yaml")  # an error is raised every time


def test_the_yaml_reader_bounds_the_file_size(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("a: 1\n" * 10)
    monkeypatch.setattr("executive.yamlfile.LIMITS", dataclasses.replace(LIMITS, max_bytes=20))
    with pytest.raises(YamlFileError, match=r"big\.yaml: cannot read: larger than 20 bytes"):
        load_yaml(path)


def test_brief_shows_json_and_cuts_huge_or_deep_values() -> None:
    assert brief({"a": [1, 2.5, None, True], 3: "x"}) == json.dumps({"a": [1, 2.5, None, True], 3: "x"})
    deep: Any = []
    for _ in range(100000):
        deep = [deep]
    assert brief(deep, 20) == "[" * 17 + "..."
    assert brief(10**5000).startswith("<an integer of about 5001 digits")
    wide = {"k": ["lol"] * 10**6}
    assert len(brief(wide)) == 200
    problems = Problems("f.yaml", quote_strings=False)
    problems.add(3, "x", "a number", "y" * 10**6)
    problems.add(4, "x", "a number", "ghost")
    assert problems.items[1] == "f.yaml:4: x: expected a number, found ghost" and len(problems.items[0]) < 300


def test_one_lookup_for_shipped_names_and_paths(tmp_path: Path) -> None:
    assert shipped_names("sim.panel_installation", "strategies") == ["panel_and_gun", "panel_first", "two_then_two"]
    assert shipped_names("robot_models", pattern="{name}/robot.yaml") == ["kuka_iiwa", "mobile_manipulator", "ugv"]
    assert resolve("panel_installation", package="sim.panel_installation", what="task", error=TaskError) == \
        (ROOT / "sim/panel_installation/panel_installation.yaml").resolve()
    with pytest.raises(TaskError, match=r"^unknown task 'pannels'; known: panel_installation \(or pass a path to a YAML\)$"):
        resolve("pannels", package="sim.panel_installation", what="task", error=TaskError)
    with pytest.raises(RobotModelError, match=r"robot model file .*nothere\.yaml does not exist"):
        load_robot(tmp_path / "nothere.yaml")
    with pytest.raises(StrategyError, match="unknown strategy '..'"):
        load_strategy("..")
