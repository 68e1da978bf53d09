"""bench/semantic_diff.py: two recordings compared record by record at the semantic level."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pytest

from tests.bench_script import load


def _tool() -> ModuleType:
    return load("semantic_diff")


def _write(path: Path, records: list[dict[str, object]]) -> str:
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return str(path)


HEADER = {"kind": "header", "format": "wrc-demo/1", "policy": "/somewhere"}
FRAME = {"kind": "frame", "t": 0.05, "relations": [["contact", "floor", "table"]], "variables": {"robot_speed": 0.0}}


def test_equal_relations_with_other_variables_and_headers_are_identical(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    tool = _tool()
    a = _write(tmp_path / "a.jsonl", [HEADER, FRAME])
    b = _write(tmp_path / "b.jsonl", [{**HEADER, "policy": "/elsewhere"}, {**FRAME, "variables": {"robot_speed": 1.0}}])
    assert tool.main([a, b]) == 0
    assert "identical: 1 records" in capsys.readouterr().out
    assert tool.main([a, b, "--variables"]) == 1  # the variables differ
    assert "variables differ" in capsys.readouterr().out


def test_the_first_difference_names_the_record_its_time_and_key(tmp_path: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    tool = _tool()
    other = {**FRAME, "t": 0.1, "relations": [["contact", "robot", "wall"]]}
    a = _write(tmp_path / "a.jsonl", [FRAME, {**FRAME, "t": 0.1}])
    b = _write(tmp_path / "b.jsonl", [FRAME, other])
    assert tool.main([a, b]) == 1
    out = capsys.readouterr().out
    assert out.startswith("record 1 (frame, t=0.1): relations differ")


def test_a_shorter_recording_differs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tool = _tool()
    a = _write(tmp_path / "a.jsonl", [FRAME])
    b = _write(tmp_path / "b.jsonl", [FRAME, {"kind": "outcome", "t": 1.0, "success": True}])
    assert tool.main([a, b]) == 1
    assert "A ends after 1 records" in capsys.readouterr().out
