import json
from pathlib import Path

import pytest

from executive.recording import RecordingError, RecordingWriter, read_recording
from executive.world import Category, Entity

HEADER = {
    "kind": "header", "format": "wrc-demo/1", "task": "t", "robot": "robot",
    "entities": [{"id": "robot", "category": "agent", "type": "robot"},
                 {"id": "box", "category": "movable", "type": "box"}],
    "relations": {"contact": "spatial", "attached": "kinematic"},
    "variables": {"d": "m"},
}


def write_lines(path: Path, records: list[object], raw_tail: str = "") -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records) + raw_tail)
    return path


def test_writer_and_reader_round_trip_and_keep_extra_fields(tmp_path: Path) -> None:
    path = tmp_path / "rec.jsonl"
    ents = [Entity("robot", Category.AGENT, "robot"), Entity("box", Category.MOVABLE, "box")]
    with RecordingWriter(path, task="t", robot="robot", entities=ents,
                         relations={"contact": "spatial"}, variables={"d": "m"}, site="lab") as rec:
        rec.frame(0.0, [("contact", "robot", "box")], {"d": 0.5}, observed=["robot", "box"], camera="tool")
        rec.behaviour(0.1, "grasp", {"force": 10})
        rec.record("outcome", 0.2, success=True)
    got = read_recording(path)
    assert got.header.extra == {"site": "lab"}
    assert got.frames[0].relations == {("contact", "box", "robot")}
    assert got.frames[0].observed == {"robot", "box"}
    assert got.frames[0].extra == {"camera": "tool"}
    assert got.behaviours[0].name == "grasp" and got.behaviours[0].params == {"force": 10}
    assert got.others == [{"kind": "outcome", "t": 0.2, "success": True}]
    assert got.warnings == []


def test_writer_flushes_every_record(tmp_path: Path) -> None:
    path = tmp_path / "rec.jsonl"
    rec = RecordingWriter(path, task="t", robot="robot", entities=[Entity("robot", Category.AGENT, "robot")],
                          relations={"contact": "spatial"}, variables={})
    rec.frame(0.0, [], {})
    # Not closed: as if the process died now. Everything written so far is readable.
    assert len(read_recording(path).frames) == 1
    rec.close()


def test_writer_refuses_time_going_backwards(tmp_path: Path) -> None:
    with RecordingWriter(tmp_path / "r.jsonl", task="t", robot="robot",
                         entities=[Entity("robot", Category.AGENT, "robot")],
                         relations={"contact": "spatial"}, variables={}) as rec:
        rec.frame(1.0, [], {})
        with pytest.raises(ValueError, match="goes backwards"):
            rec.frame(0.5, [], {})


def frame(t: float, relations: object = (), **extra: object) -> dict[str, object]:
    return {"kind": "frame", "t": t, "relations": list(relations), **extra}  # type: ignore[call-overload]


@pytest.mark.parametrize(
    ("records", "expected"),
    [
        ([frame(0.0)], ':1: kind: expected "header" on the first record, found "frame"'),
        ([{**HEADER, "format": "demo/2"}], ':1: format: expected "wrc-demo/1", found "demo/2"'),
        ([{**HEADER, "robot": "ghost"}], ":1: robot: expected the id of a declared entity"),
        ([{**HEADER, "entities": [{"id": "robot", "category": "alive", "type": "robot"}]}],
         ":1: entities[0].category: expected one of agent, movable, static"),
        ([HEADER, frame(0.0, [["contact", "robot", "ghost"]])],
         ":2: relations[0][2]: expected an entity declared in the header, found \"ghost\""),
        ([HEADER, frame(0.0, [["touching", "robot", "box"]])],
         ":2: relations[0][0]: expected a relation type declared in the header"),
        ([HEADER, frame(1.0), frame(0.5)], ":3: t: expected time not going backwards (>= 1.0), found 0.5"),
        ([HEADER, frame(0.0, [["contact", "robot"]])], ":2: relations[0]: expected [type, entity a, entity b]"),
        ([HEADER, {"kind": "frame", "relations": []}], ":2: t: expected a finite number of seconds"),
        ([HEADER, {"kind": "behaviour", "t": 0.0, "name": ""}], ":2: name: expected a non-empty skill name"),
        ([HEADER, frame(0.0, variables={"speed": 1})], ":2: variables.speed: expected a variable declared"),
        ([HEADER, frame(0.0, observed=["ghost"])], ":2: observed: expected entities declared in the header"),
        ([HEADER, HEADER], ":2: kind: expected a single header"),
        ([HEADER, ["not", "an", "object"]], ":2: line: expected a JSON object"),
    ],
)
def test_malformed_recordings_report_file_line_and_field(tmp_path: Path, records: list[object], expected: str) -> None:
    path = write_lines(tmp_path / "bad.jsonl", records)
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert any(expected in p for p in info.value.problems), info.value.problems
    assert all(p.startswith(str(path) + ":") for p in info.value.problems)


def test_bad_json_in_the_middle_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps(HEADER) + "\n{not json\n" + json.dumps(frame(0.0)) + "\n")
    with pytest.raises(RecordingError, match=r"bad.jsonl:2: line: expected one JSON object, found \"invalid JSON"):
        read_recording(path)


def test_every_problem_is_reported_not_only_the_first(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "bad.jsonl", [HEADER, frame(0.0, [["x", "robot", "box"]]), frame(0.1, [["contact", "a", "box"]])])
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert len(info.value.problems) == 2


def test_truncated_last_line_is_a_warning_and_the_rest_is_used(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "cut.jsonl", [HEADER, frame(0.0), frame(0.1)], raw_tail='{"kind": "frame", "t": 0.2, "rel')
    rec = read_recording(path)
    assert len(rec.frames) == 2
    assert rec.warnings and "cut.jsonl:4: truncated last line" in rec.warnings[0]


def test_empty_and_missing_files(tmp_path: Path) -> None:
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    with pytest.raises(RecordingError, match="expected a header record first"):
        read_recording(empty)
    with pytest.raises(RecordingError, match="cannot read"):
        read_recording(tmp_path / "missing.jsonl")


@pytest.mark.parametrize(("line", "expected"), [
    ('{"kind": "frame", "t": 1' + "0" * 309 + ', "relations": []}', "an integer of 310 digits"),
    ('{"kind": "frame", "t": ' + "9" * 4301 + ', "relations": []}', "an integer of 4301 digits"),
    ('{"kind": "frame", "t": 0.1, "x": ' + "[" * 5000 + "]" * 5000 + "}", "arrays and objects nested deeper than 100"),
    ('{"kind": "frame", "t": 0.1, "x": ' + "[" * 150 + "]" * 150 + "}", "arrays and objects nested deeper than 100"),
])
def test_huge_numbers_and_deep_json_are_problems_at_their_line(tmp_path: Path, line: str, expected: str) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps(HEADER) + "\n" + line + "\n")
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    (problem,) = info.value.problems
    assert problem.startswith(f'{path}:2: line: expected one JSON object, found "unusable JSON (') and expected in problem


def test_undecodable_bytes_name_the_line_and_byte_offset(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_bytes(json.dumps(HEADER).encode() + b'\n{"kind": "frame", "t": 0.0, "note": "\xff"}\n')
    offset = len(json.dumps(HEADER)) + 1 + len('{"kind": "frame", "t": 0.0, "note": "')
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    col = offset - len(json.dumps(HEADER))  # the byte's column on line 2, from 1
    assert info.value.problems == [f"{path}:2:{col}: not UTF-8 text: byte 0xff at byte offset {offset} (invalid start "
                                   "byte); expected UTF-8 text"]


def test_a_huge_value_is_shown_shortened(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "bad.jsonl", [HEADER, frame(0.0, variables=["x" * 100] * 10**4)])
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert info.value.problems[0].startswith(f'{path}:2: variables: expected an object {{name: value}}, found ["xx')
    assert len(info.value.problems[0]) < len(str(path)) + 300


@pytest.mark.parametrize("agent, ok", [("robot", True), (None, True), ("panel_0", False), ("nobody", False)])
def test_a_behaviour_record_may_name_its_agent(tmp_path: Path, agent: str | None, ok: bool) -> None:
    import json

    from executive.recording import RecordingError, read_recording

    path = tmp_path / "agents.jsonl"
    header = {"kind": "header", "format": "wrc-demo/1", "task": "t", "robot": "robot",
              "entities": [{"id": "robot", "category": "agent", "type": "robot"},
                           {"id": "panel_0", "category": "movable", "type": "panel"}],
              "relations": {"contact": "spatial"}, "variables": {}}
    call = {"kind": "behaviour", "t": 0.5, "name": "grasp", "params": {}}
    if agent is not None:
        call["agent"] = agent
    frame = {"kind": "frame", "t": 0.0, "relations": []}
    path.write_text("\n".join(json.dumps(r) for r in (header, frame, call)) + "\n")
    if ok:
        rec = read_recording(path)
        assert rec.behaviours[0].agent == agent and rec.behaviours[0].made_by("robot", rec.header.robot)
    else:
        with pytest.raises(RecordingError, match="agent: expected the id of an agent declared in the header"):
            read_recording(path)
