"""``executive.schemas`` and ``wrc schema``: finding schemas through entry points, printing them, checking files
against them with every problem at its line; the schema line ``wrc learn`` writes. (That the schemas agree with
their loaders is tests/sim/test_schemas.py.)"""

from __future__ import annotations

import importlib.metadata as metadata
import json
import sys
from pathlib import Path

import pytest

from executive import schemas
from executive.cli import main
from executive.esec import Policy
from executive.policy import load_policy, save_policy

ROOT = Path(__file__).resolve().parents[2]
VALID_GUARDS = ROOT / "tests" / "data" / "valid" / "guards.yaml"
DEMO_SCHEMA = {"type": "object", "properties": {"on": {"const": "table"}}, "required": ["on"],
               "additionalProperties": False}
"""A schema registered as a module attribute by a test entry point."""

jsonschema = pytest.importorskip("jsonschema")


def test_wrc_schema_lists_every_registered_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == schemas.names()
    assert {"guards", "policy", "perception", "robot", "experiment", "strategy", "panel_installation.task",
            "window_installation.task", "box_handover.task"} <= set(listed)


@pytest.mark.parametrize("name", ["guards", "policy", "perception", "robot"])
def test_wrc_schema_name_prints_the_schema_as_json(capsys: pytest.CaptureFixture[str], name: str) -> None:
    assert main(["schema", name]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(Path(str(schemas.schema_file(name))).read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(printed)


def test_an_unknown_schema_names_the_close_one_and_the_known(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "gaurds"]) == 2
    err = capsys.readouterr().err
    assert "no schema 'gaurds' (did you mean 'guards'?); known: " in err and "policy" in err


def test_check_passes_a_conforming_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "guards", "--check", str(VALID_GUARDS)]) == 0
    assert capsys.readouterr().out == f"{VALID_GUARDS}: conforms to schema guards\n"


def test_check_names_file_line_field_and_expected(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "guards.yaml"
    bad.write_text("version: 1\nguards:\n  near:\n    expr: x < 2 m\n    chek: always\n  far:\n"
                   "    expr: x > 2 m\n    check: sometimes\nattach:\n  motion: {legs: [near]}\n", encoding="utf-8")
    assert main(["schema", "guards", "--check", str(VALID_GUARDS), str(bad)]) == 2
    captured = capsys.readouterr()
    assert captured.out == f"{VALID_GUARDS}: conforms to schema guards\n"
    assert captured.err.splitlines() == [
        f"{bad}:5: guards.near.chek: expected one of the keys expr, description, check, found \"chek\"",
        f"{bad}:8: guards.far.check: expected one of always, start, found \"sometimes\"",
        f"{bad}:10: attach.motion.legs: expected one of the keys chassis, arm, tool, found \"legs\"",
    ]


def test_a_missing_key_is_placed_at_its_mapping(tmp_path: Path) -> None:
    bad = tmp_path / "guards.yaml"
    bad.write_text("version: 1\nguards:\n  near:\n    description: no expr\n", encoding="utf-8")
    problems = schemas.check_file(schemas.load_schema("guards"), bad)
    assert [(p.line, p.field, p.message) for p in problems] == [
        (3, "guards.near.expr", "expected this key (it is required), found nothing")]


def test_a_file_that_is_not_yaml_is_one_problem_at_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "guards.yaml"
    bad.write_text("version: 1\nguards: [\n", encoding="utf-8")
    problems = schemas.check_file(schemas.load_schema("guards"), bad)
    assert len(problems) == 1 and problems[0].line == 3 and "YAML syntax" in problems[0]


def test_check_without_jsonschema_says_what_to_install(monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "jsonschema", None)
    assert main(["schema", "guards", "--check", str(VALID_GUARDS)]) == 2
    assert "--check needs the package 'jsonschema', which is not installed" in capsys.readouterr().err


def test_check_needs_a_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "--check", str(VALID_GUARDS)]) == 2
    assert "--check needs the schema's NAME" in capsys.readouterr().err


def test_a_plugin_registers_a_schema_as_a_module_attribute(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # A plugin's entry point may name a mapping instead of a file; keys stay the text written (`on:` is not true).
    ep = metadata.EntryPoint(name="demo", value="tests.executive.test_schemas:DEMO_SCHEMA", group=schemas.GROUP)
    monkeypatch.setattr(schemas, "_INSTALLED", schemas.entry_points([ep]))
    assert schemas.names() == ["demo"] and schemas.schema_file("demo") is None
    assert schemas.load_schema("demo") == DEMO_SCHEMA
    good, bad = tmp_path / "good.yaml", tmp_path / "bad.yaml"
    good.write_text("on: table\n", encoding="utf-8")
    bad.write_text("on: shelf\nof: table\n", encoding="utf-8")
    assert schemas.check_file(DEMO_SCHEMA, good) == []
    assert [str(p) for p in schemas.check_file(DEMO_SCHEMA, bad)] == [
        f"{bad}:1: on: expected 'table', found \"shelf\"",
        f"{bad}:2: of: expected one of the keys on, found \"of\""]


def test_a_schema_that_cannot_be_loaded_says_why(monkeypatch: pytest.MonkeyPatch) -> None:
    ep = metadata.EntryPoint(name="gone", value="tests.executive.test_schemas:NO_SUCH_SCHEMA", group=schemas.GROUP)
    monkeypatch.setattr(schemas, "_INSTALLED", schemas.entry_points([ep]))
    with pytest.raises(schemas.SchemaError, match=r"schema 'gone' \(tests.executive.test_schemas:NO_SUCH_SCHEMA\) "
                                                  "cannot be loaded"):
        schemas.load_schema("gone")


@pytest.mark.parametrize(("target", "line"), [
    ("policies/panel_installation/policy.yaml", "../../executive/policy.schema.json"),
    ("out/run/policies/a.yaml", "../../../executive/policy.schema.json"),
])
def test_the_modeline_is_the_schema_relative_to_the_file(target: str, line: str) -> None:
    assert schemas.modeline(ROOT / "executive" / "policy.schema.json", ROOT / target) == schemas.MODELINE + line


def test_wrc_learn_writes_the_schema_line_and_the_policy_still_loads(tmp_path: Path) -> None:
    shipped = load_policy(ROOT / "tests" / "data" / "valid" / "policy.yaml")
    target = tmp_path / "learned" / "policy.yaml"
    save_policy(Policy(shipped.models), target, schema_line=True)
    assert schemas.named_schema(target) == (ROOT / "executive" / "policy.schema.json").resolve()
    assert [m.name for m in load_policy(target).models] == ["demo"]
    plain = tmp_path / "plain.yaml"
    save_policy(Policy(shipped.models), plain)
    assert schemas.named_schema(plain) is None
    assert target.read_text(encoding="utf-8").split("\n", 1)[1] == plain.read_text(encoding="utf-8")
