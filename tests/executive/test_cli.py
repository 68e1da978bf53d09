import importlib.metadata as metadata
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from executive.cli import GROUP, build_parser, main
from executive.commands import handler
from executive.datafiles import policy_default, shipped_folder, shipped_policy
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
        "drive_to         drive a steered vehicle to a named place along a path its steering can follow "
        "(goal: location)",
        "grasp            grasp the panel presented at the cup with the suction (fails if nothing is there)",
        "install          carry the held object to a located target and insert it along the target axis "
        "(goal: object, target)",
        "pick             pick a located object with the suction cup by its top face and lift it (goal: "
        "object)",
        "position         carry the panel to a wall slot: arm to installation while the chassis drives to "
        "installation_<slot> (goal: slot)",
        "release          release the held panel (success when no longer holding)",
        "reposition       return to receive the next panel: chassis to receiving, then arm to receiving",
        "retract          back the cup off along its axis, then move the arm to a named configuration "
        "(default home)",
    ]


def test_a_skill_none_installs_is_an_error_to_learn_and_to_compile(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    from executive.learning import learn
    from executive.policy import save_policy
    from executive.recording import RecordingWriter
    from executive.world import Category, Entity

    demo = tmp_path / "weld.jsonl"
    with RecordingWriter(demo, task="welding", robot="robot", entities=[Entity("robot", Category.AGENT, "robot"),
                         Entity("seam", Category.MOVABLE, "seam")], relations={"welded": "kinematic"},
                         variables={}) as w:
        w.frame(0.0, [], {})
        w.behaviour(0.5, "weld_seam", {})
        w.frame(1.0, [("welded", "robot", "seam")], {})
    policy = tmp_path / "weld.yaml"
    assert main(["learn", str(demo), "-o", str(policy)]) == 2
    err = capsys.readouterr().err
    assert f"{demo}:3: the recording calls an unknown skill 'weld_seam'; known skills: arm_to_configuration, " in err
    assert not policy.exists()
    save_policy(learn([demo])[0], policy)  # learnt with no catalogue: any skill name is taken as it is
    assert main(["export", str(policy), "--no-guards"]) == 2
    err = capsys.readouterr().err
    line = 1 + policy.read_text().split("- name: weld_seam")[0].count("\n")
    assert f"{policy}:{line}: behaviour 'weld_seam' (transition t0) calls an unknown skill 'weld_seam'; known " \
           "skills: arm_to_configuration, " in err


# ------------------------------------------------------------------------------------------------ registration


def _modules_after(argv: list[str]) -> set[str]:
    """The modules a fresh interpreter has imported after ``wrc ARGV`` (run in the repository), which must exit 0."""
    code = ("import sys\nfrom executive.cli import main\ntry:\n    status = main(sys.argv[1:])\n"
            "except SystemExit as done:\n    status = done.code\n"
            "print('\\n'.join(sorted(sys.modules)), file=sys.stderr)\nsys.exit(status)")
    done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120,
                          cwd=Path(__file__).parents[2], check=False)
    assert done.returncode == 0, done.stderr
    return set(done.stderr.split())


@pytest.mark.parametrize("argv", [["--help"], ["inspect", "policies/panel_installation/policy.yaml"]])
def test_the_parser_is_built_without_the_simulator(argv: list[str]) -> None:
    modules = _modules_after(argv)
    assert "executive.cli" in modules and "sim.commands" in modules  # the sim's commands are registered ...
    assert "pybullet" not in modules  # ... without importing PyBullet or the sim's heavy modules
    assert {m for m in modules if m.startswith("sim.")} == {"sim.commands"}


def _listed(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
            entry_points: list[metadata.EntryPoint] | None = None) -> dict[str, str]:
    """The commands ``wrc --help`` lists, with their help, in order."""
    monkeypatch.setenv("COLUMNS", "200")  # one line per command
    with pytest.raises(SystemExit) as done:
        main(["--help"], entry_points=entry_points)
    assert done.value.code == 0
    listing = capsys.readouterr().out.split("\n  COMMAND\n", 1)[1].split("\n\n", 1)[0]
    listed: dict[str, str] = {}
    for line in listing.splitlines():
        if line[4] != " ":  # "    name  help", or "    longname" and the help on the next line
            name, _, text = line.strip().partition(" ")
            listed[name] = text.strip()
        else:
            listed[name] = f"{listed[name]} {line.strip()}".strip()
    return listed


def test_help_lists_the_commands_in_order(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    assert list(_listed(capsys, monkeypatch)) == ["learn", "inspect", "decide", "skills", "guards", "robot", "tasks",
                                                  "record", "snapshot", "run", "experiment", "viz", "export",
                                                  "export-run"]


def add_needy(subparsers: Any) -> None:
    """A command whose handler's module is not installed (registered by a test entry point)."""
    p = subparsers.add_parser("needy", help="needs a module that is not there")
    p.set_defaults(func=handler("wrc_test_not_installed.handlers:main"))


def test_a_command_that_cannot_load_is_listed_and_says_what_is_missing(capsys: pytest.CaptureFixture[str],
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    eps = [*metadata.entry_points(group=GROUP),
           metadata.EntryPoint("broken", "wrc_test_not_installed:add_parser", GROUP),
           metadata.EntryPoint("needy", f"{__name__}:add_needy", GROUP)]
    listed = _listed(capsys, monkeypatch, eps)
    assert listed["broken"] == "(unavailable: needs the module 'wrc_test_not_installed', which is not installed)"
    assert listed["needy"] == "needs a module that is not there"
    installed = list(_listed(capsys, monkeypatch))
    assert list(listed)[:len(installed)] == installed  # the others are all still there, in order
    # Running it, with any arguments, says what is missing: exit 2, no traceback.
    assert main(["broken", "-o", "x", "--flag"], entry_points=eps) == 2
    err = capsys.readouterr().err
    assert err.startswith("wrc broken: error: this command needs the module 'wrc_test_not_installed', which is not "
                          "installed (importing wrc_test_not_installed:add_parser)")
    assert main(["needy"], entry_points=eps) == 2  # the registration loads; the handler's module does not
    err = capsys.readouterr().err
    assert err.startswith("wrc needy: error: this command needs the module 'wrc_test_not_installed', which is not "
                          "installed (importing wrc_test_not_installed.handlers)")
    assert "Traceback" not in err
    # An available command still refuses arguments it does not know.
    with pytest.raises(SystemExit) as done:
        main(["skills", "--bogus"], entry_points=eps)
    assert done.value.code == 2 and "unrecognized arguments: --bogus" in capsys.readouterr().err


def test_no_registered_commands_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["learn"], entry_points=[]) == 2
    assert "no commands are registered (entry-point group wrc.commands)" in capsys.readouterr().err


def test_record_takes_camera_and_the_old_perception_spelling(capsys: pytest.CaptureFixture[str]) -> None:
    parser = build_parser()
    assert parser.parse_args(["record", "-o", "x.jsonl", "--camera", "frustum"]).camera == "frustum"
    assert parser.parse_args(["record", "-o", "x.jsonl"]).camera is None
    assert capsys.readouterr().err == ""
    assert parser.parse_args(["record", "-o", "x.jsonl", "--perception", "frustum"]).camera == "frustum"
    assert capsys.readouterr().err == "warning: wrc record --perception is deprecated; use --camera\n"
    assert parser.parse_args(["run", "--camera", "frustum", "--perception", "p.yaml"]).camera == "frustum"



@pytest.mark.parametrize("argv, attempts", [(["run"], 3), (["run", "--max-attempts", "1"], 1),
                                            (["run", "--max-attempts", "5"], 5)])
def test_run_takes_how_often_a_behaviour_is_tried(argv: list[str], attempts: int) -> None:
    assert build_parser().parse_args(argv).max_attempts == attempts


# ------------------------------------------------------------------------------------------------ defaults


def test_a_policy_s_defaults_beside_it_else_shipped_for_its_task(tmp_path: Path) -> None:
    shipped = shipped_policy()
    assert shipped.parent.name == "panel_installation"
    policy = tmp_path / "policy.yaml"
    policy.write_bytes(shipped.read_bytes())
    # the shipped folder of a task: by its own name, which its policy's task is
    assert shipped_folder("panel_installation") == "panel_installation"
    assert shipped_folder("bricklaying") is None
    for name in ("guards.yaml", "perception.yaml"):
        assert policy_default(policy, "panel_installation", name) == shipped.with_name(name)
        assert policy_default(None, "anything", name) == shipped.with_name(name)  # beside the default policy
        assert policy_default(policy, "bricklaying", name) is None
        (tmp_path / name).write_text("x", encoding="utf-8")
        assert policy_default(policy, "panel_installation", name) == tmp_path / name


def test_export_of_a_learned_panel_policy_uses_the_shipped_guards(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "policy.yaml"  # task panel_installation, no guards beside it
    policy.write_bytes(shipped_policy().read_bytes())
    assert main(["export", str(policy)]) == 0
    captured = capsys.readouterr()
    assert "note: no guards" not in captured.err
    assert "worker_robot_distance" in captured.out  # the separation guard of the shipped guards.yaml


def test_run_without_guards_for_the_policy_s_task_says_so(demo: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    policy = tmp_path / "policy.yaml"
    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    text = policy.read_text(encoding="utf-8")
    assert "task: panel_installation\n" in text
    policy.write_text(text.replace("task: panel_installation\n", "task: bricklaying\n"), encoding="utf-8")
    capsys.readouterr()
    assert main(["run", "--policy", str(policy), "--log", str(tmp_path / "run.jsonl"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == ("wrc run: error: no guards: none beside the policy, none shipped for task 'bricklaying'; give "
                   "--guards FILE (or --no-guards to run without: unsafe)\n")
    assert not (tmp_path / "run.jsonl").exists()


def test_decide_s_reasons_do_not_hang_on_the_hash_seed(tmp_path: Path) -> None:
    # The explanation of a rejected state is the deepest failure of a search over sets of neighbours: with the
    # sets iterated in hash order it named another missing contact under another PYTHONHASHSEED.
    shipped = shipped_policy().with_name("demonstration.jsonl")
    observations = tmp_path / "obs.jsonl"
    observations.write_text("".join(shipped.read_text(encoding="utf-8").splitlines(keepends=True)[:300]),
                            encoding="utf-8")
    outputs = []
    for seed in ("1", "2", "3"):
        done = subprocess.run([sys.executable, "-m", "executive.cli", "decide", "--task", "panel_installation",
                               str(observations), "--json"], capture_output=True, text=True, timeout=300,
                              env={**os.environ, "PYTHONHASHSEED": seed}, check=False)
        assert done.returncode == 0, done.stderr
        outputs.append(done.stdout)
    assert outputs[0].count("\n") > 250 and '"rejected"' in outputs[0]
    assert outputs[1] == outputs[0] and outputs[2] == outputs[0]
