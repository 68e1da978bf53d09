import json
from pathlib import Path

import pytest

from executive.cli import main
from tests.demo_builder import write_demo


@pytest.fixture
def demo(tmp_path: Path) -> Path:
    return write_demo(tmp_path / "demo.jsonl")


# The demonstration replayed frame by frame (10 Hz, 18 s): each of the robot's four behaviours for the second the
# world is in the state that behaviour starts from (s3, s5, s12, s13), wait everywhere else. Every 17th frame the demo
# drops the worker-floor contact (tests/demo_builder.py, flicker); such a frame matches no learned state, so at
# t = 14.1 s the decision is wait in the middle of reposition.
DECISIONS = (["wait"] * 40 + ["grasp"] * 10 + ["wait"] * 10 + ["position"] * 10 + ["wait"] * 60 + ["release"] * 10
             + ["reposition"] + ["wait"] + ["reposition"] * 8 + ["wait"] * 30)


def test_learn_inspect_decide(demo: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "out" / "policy.yaml"
    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    out = capsys.readouterr().out
    assert "robot behaviours: grasp, position, release, reposition" in out
    assert out.splitlines() == ["demo: 17 states, 16 transitions, robot behaviours: grasp, position, release, "
                                "reposition", f"wrote {policy}"]
    assert main(["inspect", str(policy), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["states"] == 17 and summary["robot_transitions"] == 4
    assert summary["behaviours"] == ["grasp", "position", "release", "reposition"]
    model = {"name": "demo", "states": 17, "transitions": 16, "robot_transitions": 4,
             "behaviours": ["grasp", "position", "release", "reposition"], "initial": "s0", "final": "s16",
             "finals": ["s16"], "sources": [str(demo)]}
    assert summary == {**model, "models": [model]}
    assert main(["decide", str(policy), str(demo), "--json"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert {"t", "static", "dynamic", "decision"} <= set(lines[0])
    decided = [x["decision"] for x in lines]
    assert {"grasp", "position", "release", "reposition", "wait"} == set(decided)
    assert decided == DECISIONS
    assert [x["t"] for x in lines] == [round(0.1 * i, 1) for i in range(180)]
    starts = {x["t"]: x for i, x in enumerate(lines) if x["decision"] != decided[i - 1]}
    assert [(t, x["decision"], x["static"]) for t, x in starts.items() if x["decision"] != "wait"] == [
        (4.0, "grasp", ["s3"]), (6.0, "position", ["s5"]), (13.0, "release", ["s12"]), (14.0, "reposition", ["s13"]),
        (14.2, "reposition", ["s13"])]
    assert starts[14.1]["note"] == "no learned state matches the observation" and starts[14.1]["static"] == []


def test_decide_prints_one_line_per_frame(demo: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "policy.yaml"
    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    capsys.readouterr()
    assert main(["decide", str(policy), str(demo)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split("-> ")[1].split()[0] for line in lines] == DECISIONS
    assert lines[0] == "t=   0.000  static [s0]  dynamic [s0]  -> wait   (no robot behaviour from the candidates)"
    assert lines[40] == "t=   4.000  static [s3]  dynamic [s3]  -> grasp"
    assert lines[60] == "t=   6.000  static [s5]  dynamic [s5]  -> position"
    assert lines[91] == ("t=   9.100  static [s8, s9, s10, s11, s12]  dynamic [s8, s9, s10, s11, s12]  -> wait   "
                         "(candidates map to different behaviours)")
    assert lines[130] == "t=  13.000  static [s12]  dynamic [s12]  -> release"
    assert lines[140] == "t=  14.000  static [s13]  dynamic [s13]  -> reposition"
    assert lines[141] == "t=  14.100  static []  dynamic [-]  -> wait   (no learned state matches the observation)"
    assert lines[179] == "t=  17.900  static [s16]  dynamic [s16]  -> wait   (no robot behaviour from the candidates)"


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
    assert out.splitlines() == [  # every skill of the wrc.skills entry points, by name, with its description
        "arm_to_configuration move the arm to a named configuration (goal: configuration)",
        "arm_to_pose      move the arm so the tool reaches a pose, via IK (goal: position, quaternion xyzw)",
        "attach           switch the suction on and wait until it holds (fails if nothing is at the cup)",
        "chassis_to_location drive the chassis to a named location (goal: location)",
        "chassis_to_pose  drive the chassis to a pose (goal: pose = x, y, yaw)",
        "detach           switch the suction off and wait until nothing is held",
        "grasp            grasp the panel presented at the cup with the suction (fails if nothing is there)",
        "position         carry the panel to a wall slot: arm to installation, chassis to installation_<slot> "
        "(goal: slot)",
        "release          release the held panel (success when no longer holding)",
        "reposition       return to receive the next panel: chassis to receiving, then arm to receiving",
    ]
