"""The schemas of the files people write agree with the files' loaders.

- every schema file is what tests/schema_source.py builds from its loader's tables;
- every shipped YAML file names its schema on its first line, conforms to it, and loads with its loader;
- every file of the invalid corpus (tests/data/invalid/SCHEMA/*.yaml, each breaking one thing its second line names)
  is rejected by the schema at that field and by the loader;
- for the task files, whose loaders read key by key (no table): dropping any key the schema requires, or giving it
  a value of another type, is rejected by both.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from executive import schemas
from executive.guards import load_guards
from executive.observability import load_observability
from executive.policy import load_policy
from executive.problems import FileProblems
from robot_models.model import load as load_robot
from sim.experiment.config import load_config
from sim.panel_installation.strategy import load_strategy
from sim.panel_installation.task import load_task
from sim.taskplugin import TaskFileError, plugin_for
from sim.window_installation.task import load_window_task
from tests import schema_source

pytest.importorskip("jsonschema")

ROOT = Path(__file__).resolve().parents[2]
INVALID = ROOT / "tests" / "data" / "invalid"


def _panel_task(path: Path) -> Any:
    """A panel task file as ``wrc run --task FILE`` reads it: its ``scene`` finds the plugin, the loader reads the
    rest; the problems of both."""
    problems = []
    for read in (plugin_for, load_task):
        try:
            read(path)
        except FileProblems as err:
            problems += err.problems
    if problems:
        raise TaskFileError(str(path), problems)


def _handover_task(path: Path) -> Any:
    from box_handover.task import load_handover_task

    return load_handover_task(path)


LOADERS: dict[str, Callable[[Path], Any]] = {
    "guards": load_guards,
    "policy": load_policy,
    "perception": load_observability,
    "strategy": load_strategy,
    "experiment": load_config,
    "robot": lambda path: load_robot(path, check_braking=False),
    "panel_installation.task": _panel_task,
    "window_installation.task": load_window_task,
    "box_handover.task": _handover_task,
}
"""Schema name -> the loader of its files (each raises a FileProblems for a file it refuses)."""
SHIPPED_FOLDERS = ("policies", "experiments", "robot_models", "sim", "examples/box_handover", "tests/sim",
                   "tests/data/valid")


def _shipped() -> list[Path]:
    return sorted(p for folder in SHIPPED_FOLDERS for p in (ROOT / folder).rglob("*.yaml")
                  if "egg-info" not in str(p))


BY_FILE = {Path(str(schemas.schema_file(name))).resolve(): name for name in schemas.names()}
"""Schema file -> its registered name."""


def _schema_of(path: Path) -> str:
    """The registered schema whose file ``path``'s first line names."""
    named = schemas.named_schema(path)
    assert named is not None, f"{path}: the first line does not name a schema ({schemas.MODELINE}...)"
    by_file = BY_FILE
    assert named in by_file, f"{path}: names {named}, which is no registered schema"
    return by_file[named]


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def test_every_kind_has_a_schema_and_a_loader() -> None:
    assert sorted(LOADERS) == schemas.names()
    assert sorted(p.name for p in INVALID.iterdir()) == sorted(LOADERS)


@pytest.mark.parametrize("path", sorted(schema_source.OUT))
def test_the_schema_file_is_built_from_its_loaders_tables(path: str) -> None:
    assert (ROOT / path).read_text(encoding="utf-8") == schema_source.text_of(schema_source.OUT[path]), (
        f"{path} differs from its loader's tables: python -m tests.schema_source --write")


@pytest.mark.parametrize("path", _shipped(), ids=_rel)
def test_a_shipped_file_conforms_to_its_schema_and_loads(path: Path) -> None:
    name = _schema_of(path)
    assert schemas.check_file(schemas.load_schema(name), path) == []
    LOADERS[name](path)


def _invalid() -> list[Path]:
    return sorted(INVALID.glob("*/*.yaml"))


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_each_kind_has_at_least_six_invalid_files(kind: str) -> None:
    assert len(list((INVALID / kind).glob("*.yaml"))) >= 6


@pytest.mark.parametrize("path", _invalid(), ids=_rel)
def test_an_invalid_file_is_rejected_by_the_schema_and_the_loader(path: Path) -> None:
    name = path.parent.name
    said = path.read_text(encoding="utf-8").splitlines()[1]
    assert said.startswith("# field: "), f"{path}: the second line names the broken field (# field: ...)"
    problems = schemas.check_file(schemas.load_schema(name), path)
    assert said[len("# field: "):] in {p.field for p in problems}, problems
    assert all(p.path == str(path) and p.line is not None for p in problems)
    with pytest.raises(FileProblems):
        LOADERS[name](path)


# ------------------------------------------------------------------------------------------- the task files

TASK_FILES = {
    "panel_installation.task": ROOT / "sim/panel_installation/panel_installation.yaml",
    "window_installation.task": ROOT / "sim/window_installation/window_installation.yaml",
    "box_handover.task": ROOT / "examples/box_handover/box_handover/tasks/box_handover.yaml",
}


def _required(schema: dict[str, Any], place: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Any]]:
    """Every key the schema requires, at any depth, with its schema."""
    for key in schema.get("required", ()):
        sub = schema.get("properties", {}).get(key) or schema.get("additionalProperties") or {}
        yield (*place, key), sub
        yield from _required(sub, (*place, key))


def _changed(data: Any, places: list[tuple[tuple[str, ...], Any]], change: str) -> Any:
    """``data`` with every place dropped (``drop``) or given a value of another type (``retype``)."""
    out = copy.deepcopy(data)
    for place, sub in places:
        inner = out
        for key in place[:-1]:
            inner = inner[key]
        if change == "drop":
            del inner[place[-1]]
        else:
            types = sub.get("type", "number")
            inner[place[-1]] = 3 if "string" in (types if isinstance(types, list) else [types]) else "wrong"
    return out


@pytest.mark.parametrize("change", ["drop top-level", "drop leaves", "retype leaves"])
@pytest.mark.parametrize("name", sorted(TASK_FILES))
def test_every_required_key_of_a_task_file_is_required_by_the_schema_and_the_loader(
        tmp_path: Path, name: str, change: str) -> None:
    # The task loaders read key by key and report every problem of a file at once: one changed file per task and
    # change shows, key by key, that both refuse a file without each key the schema requires or with a value of
    # another type there.
    schema = schemas.load_schema(name)
    data, _ = schemas.read_for_schema(TASK_FILES[name])
    required = list(_required(schema))
    leaves = [(place, sub) for place, sub in required if not sub.get("required")]
    places = [(place, sub) for place, sub in required if len(place) == 1] if change == "drop top-level" else leaves
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(_changed(data, places, change.split()[0]), sort_keys=False), encoding="utf-8")
    fields = {p.field for p in schemas.check_file(schema, path)}
    with pytest.raises(FileProblems) as refused:
        LOADERS[name](path)
    said = "\n".join(map(str, refused.value.problems))
    for place, _ in places:
        dotted = ".".join(place)
        assert dotted in fields, f"the schema does not refuse {change} {dotted}"
        named = {".".join(place[:n]) for n in (len(place), len(place) - 1) if n}  # the key, or its mapping
        assert any(f"'{key}" in said for key in named), f"the loader does not refuse {change} {dotted}:\n{said}"
