import json
from pathlib import Path

import pytest

from executive.cli import main
from tests.demo_builder import write_demo


@pytest.fixture
def demo(tmp_path: Path) -> Path:
    return write_demo(tmp_path / "demo.jsonl")


def test_learn_inspect_decide(demo: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "out" / "policy.yaml"
    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    assert "robot behaviours: grasp, position, release, reposition" in capsys.readouterr().out
    assert main(["inspect", str(policy), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["states"] == 17 and summary["robot_transitions"] == 4
    assert summary["behaviours"] == ["grasp", "position", "release", "reposition"]
    assert main(["decide", str(policy), str(demo), "--json"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert {"t", "static", "dynamic", "decision"} <= set(lines[0])
    decided = [x["decision"] for x in lines]
    assert {"grasp", "position", "release", "reposition", "wait"} == set(decided)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["inspect", "missing.yaml"], "missing.yaml: cannot read"),
        (["learn", "missing.jsonl", "-o", "x.yaml"], "missing.jsonl: cannot read"),
    ],
)
def test_errors_exit_2_with_a_message_not_a_traceback(argv: list[str], message: str, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_decide_reports_a_malformed_observation_file(demo: Path, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "policy.yaml"
    main(["learn", str(demo), "-o", str(policy)])
    bad = tmp_path / "obs.jsonl"
    lines = demo.read_text().splitlines()
    lines[3] = lines[3].replace('"contact"', '"kontakt"', 1)
    bad.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["decide", str(policy), str(bad)]) == 2
    assert f"{bad}:4: relations[" in capsys.readouterr().err


def test_skills_lists_the_registered_skills(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["skills"]) == 0
    out = capsys.readouterr().out
    for name in ("grasp", "position", "release", "reposition"):
        assert name in out
