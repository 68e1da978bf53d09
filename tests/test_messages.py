"""The messages of bad input (issue 22, "Messages"): each mistake a user makes is one problem, said once, with the
file and line where there is one, never cut, no traceback, exit 2.

Each row gives the command (``{d}`` is the test's folder, ``{root}`` the project's), the files it needs there, the
exit code and what stderr must hold; every row also checks that no line of stderr is printed twice, that no
traceback is printed and that nothing is written to stdout. The commands run in-process through
``executive.cli.main``; the PyBullet banner is checked in a fresh interpreter (only a new process imports PyBullet
for the first time).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from executive.cli import main
from executive.observability import ObservabilityError, load_observability
from executive.policy import PolicyError, load_policy
from robot_models.model import RobotModelError
from robot_models.model import load as load_robot
from sim.experiment.config import ConfigError, load_config

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "sim" / "panel_installation" / "panel_installation.yaml"
STRATEGY = ROOT / "sim" / "panel_installation" / "strategies" / "panel_first.yaml"
SMOKE = ROOT / "experiments" / "smoke.yaml"
POLICY = ROOT / "policies" / "panel_installation" / "policy.yaml"
PERCEPTION = ROOT / "policies" / "panel_installation" / "perception.yaml"
ROBOT = ROOT / "robot_models" / "mobile_manipulator" / "robot.yaml"


def edited(path: Path, old: str, new: str) -> str:
    text = path.read_text(encoding="utf-8")
    assert old in text, (path, old)
    return text.replace(old, new, 1)


def line_of(text: str, needle: str) -> int:
    return text[:text.index(needle)].count("\n") + 1


# (id, argv, files {name: text}, exit code, [substrings of stderr, each printed once])
BAD_STRATEGY = edited(STRATEGY, "  - walk: [aisle, table]", "  - walkk: [aisle, table]")
BAD_TASK = edited(TASK, "\ntimeout:", "\ntimout:")
CONFIG_TYPOS = [
    ("config_top_key", ("\ndemonstrations:", "\ndemonstration:"),
     "c.yaml:10: unknown key 'demonstration' (did you mean 'demonstrations'?); expected one of name, "),
    ("config_task_key", ("\ntask: panel_installation", "\ntsk: panel_installation"),
     "c.yaml:6: unknown key 'tsk' (did you mean 'task'?)"),
    ("config_set_key", ("    seed_start: 7", "    seed_strat: 7"),
     "c.yaml:23: evaluations.new_subjects: unknown key 'seed_strat' (did you mean 'seed_start'"),
    ("config_strategy", ("    strategy: two_then_two", "    strategy: two_then_too"),
     "c.yaml:24: evaluations.new_subjects.strategy: unknown strategy 'two_then_too' (did you mean 'two_then_two'?); "
     "known: panel_and_gun, panel_first, two_then_two (or pass a path to a YAML)"),
    ("config_task_name", ("\ntask: panel_installation", "\ntask: panel_instalation"),
     "c.yaml:6: task: unknown task 'panel_instalation' (did you mean 'panel_installation'?); known: box_handover, "
     "panel_installation, window_installation (or pass a path to a YAML)"),
]
ROWS = [
    ("strategy_once_with_line", ["record", "--strategy", "{d}/bad.yaml", "-o", "{d}/out.jsonl"],
     {"bad.yaml": BAD_STRATEGY}, 2,
     [f"bad.yaml:{line_of(BAD_STRATEGY, 'walkk')}: steps[0]: unknown step 'walkk' (did you mean 'walk'?); known: "]),
    ("task_typo_unknown_and_missing", ["record", "--task", "{d}/t.yaml", "-o", "{d}/out.jsonl"], {"t.yaml": BAD_TASK},
     2, [f"t.yaml:{line_of(BAD_TASK, 'timout:')}: unknown key 'timout' (did you mean 'timeout'?); expected one of ",
         "missing key 'timeout'"]),
    ("learn_a_yaml_file", ["learn", str(POLICY), "-o", "{d}/p.yaml"], {}, 2,
     [f"{POLICY}:1: not a JSON Lines recording: its first line is '# yaml-language-server: $schema="]),
    ("run_log_a_yaml_file", ["viz", "run", str(POLICY), "-o", "{d}/run.png"], {}, 2,
     [f"{POLICY}:1: not a JSON Lines run log: its first line is "]),
    *[(name, ["experiment", "{d}/c.yaml", "--check", "-o", "{d}/out"], {"c.yaml": edited(SMOKE, *edit)}, 2, [said])
      for name, edit, said in CONFIG_TYPOS],
]


def run_wrc(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_said_once(err: str, expected: list[str]) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err, err
    assert len(lines) == len(set(lines)), f"a line printed twice:\n{err}"
    for text in expected:
        assert err.count(text) == 1, f"{text!r} not said once in:\n{err}"
    assert ":0:" not in err, err  # a real line


@pytest.mark.parametrize("argv, files, code, expected", [row[1:] for row in ROWS], ids=[row[0] for row in ROWS])
def test_a_mistake_is_one_problem_said_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str], argv: list[str],
                                            files: dict[str, str], code: int, expected: list[str]) -> None:
    monkeypatch.chdir(tmp_path)
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    status, out, err = run_wrc([a.format(d=tmp_path) for a in argv], capsys)
    assert (status, out) == (code, "")
    assert_said_once(err, expected)
    if argv[0] == "experiment":
        assert "..." not in err and err.count("\n") == 1, err  # one line, nothing cut
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(files)  # nothing written


def test_a_config_typo_is_not_also_a_missing_key(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(edited(SMOKE, "\ndemonstrations:", "\ndemonstration:"), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert info.value.problems == [f"{path}:10: unknown key 'demonstration' (did you mean 'demonstrations'?); "
                                   "expected one of name, description, task, guards, perception, representative, "
                                   "limits, robot, demonstrations, policies, evaluations, corrections"]


# The unknown-key rule in every loader of a file people write: (loader, file, old, new, the problem).
UNKNOWN_KEYS = [
    ("policy", load_policy, PolicyError, POLICY, "    dwell:", "    dwel:",
     "unknown key 'dwel' (did you mean 'dwell'?)"),
    ("perception", load_observability, ObservabilityError, PERCEPTION, "between:", "betwen:",
     "perceptible[1]: unknown key 'betwen' (did you mean 'between'?); expected one of relation, between"),
    ("robot_joint", load_robot, RobotModelError, ROBOT, "base_x:        {position: [-5.0, 5.0],   velocity:",
     "base_x:        {position: [-5.0, 5.0],   velocty:",
     "unknown key 'velocty' in 'joints.base_x' (did you mean 'velocity'?)"),
    ("strategy_top", None, None, STRATEGY, "release_after_nails:", "release_after_nail:",
     "unknown key 'release_after_nail' (did you mean 'release_after_nails'?)"),
    ("strategy_argument", None, None, STRATEGY, "{object: panel, hand: right}", "{object: panel, hnd: right}",
     "steps[1].pick: unknown key 'hnd' (did you mean 'hand'?); expected one of object, hand"),
    ("task_section", None, None, TASK, "  mass: 8.0", "  mas: 8.0",
     "unknown key 'mas' in 'panel' (did you mean 'mass'?)"),
]


@pytest.mark.parametrize("loader, error, path, old, new, said", [row[1:] for row in UNKNOWN_KEYS],
                         ids=[row[0] for row in UNKNOWN_KEYS])
def test_every_loader_names_an_unknown_key_with_the_close_ones(tmp_path: Path, loader: object, error: type | None,
                                                               path: Path, old: str, new: str, said: str) -> None:
    from sim.panel_installation.strategy import StrategyError, load_strategy
    from sim.panel_installation.task import TaskError, load_task

    if loader is None:
        loader, error = {STRATEGY: (load_strategy, StrategyError), TASK: (load_task, TaskError)}[path]
    bad = tmp_path / path.name
    bad.write_text(edited(path, old, new), encoding="utf-8")
    with pytest.raises(error) as info:  # type: ignore[arg-type]
        loader(bad)  # type: ignore[operator]
    assert sum(said in p for p in info.value.problems) == 1, info.value.problems
    line = line_of(bad.read_text(encoding="utf-8"), new)
    assert any(p.startswith(f"{bad}:{line}:") and said in p for p in info.value.problems), info.value.problems


def test_gui_without_a_display_says_what_to_do(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DISPLAY", raising=False)
    status, out, err = run_wrc(["run", "--gui", "--idle-stop", "1", "--log", str(tmp_path / "run.jsonl")], capsys)
    assert status == 2
    assert err == ("wrc run: error: --gui needs a display (DISPLAY is not set); run without --gui or under "
                   "xvfb-run\n")


def test_a_display_that_cannot_be_opened_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    import ctypes.util

    from sim.physics import NoDisplay, check_display

    if ctypes.util.find_library("X11") is None:
        pytest.skip("no libX11 to open a display with")
    monkeypatch.setenv("DISPLAY", ":987")
    with pytest.raises(NoDisplay, match=r"^--gui needs a display \(cannot open DISPLAY ':987'\); run without --gui "
                                        r"or under xvfb-run$"):
        check_display()


@pytest.mark.parametrize("address, said", [
    ("127.0.0.1:1", "wrc experiment: error: --address 127.0.0.1:1: no Ray cluster answers there (Connection refused); "
                    "start one with `ray start --head`"),
    ("nonsense", "wrc experiment: error: --address 'nonsense': expected HOST:PORT, ray://HOST:PORT or auto"),
])
def test_a_bad_ray_address_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str,
                                       said: str) -> None:
    pytest.importorskip("ray")
    status, out, err = run_wrc(["experiment", str(SMOKE), "-o", str(tmp_path / "out"), "--engine", "ray",
                                "--address", address, "--quiet"], capsys)
    assert (status, out) == (2, "")
    assert err.startswith(said) and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def fresh_python(code: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env,
                          cwd=ROOT, check=False)


def test_pybullet_s_banner_is_not_printed() -> None:
    done = fresh_python("import sim.physics, sys; sim.physics.p.connect(sim.physics.p.DIRECT); print('ok')")
    assert (done.returncode, done.stdout, done.stderr) == (0, "ok\n", "")


def test_experiment_check_imports_no_pybullet() -> None:
    done = fresh_python(f"import sys; from executive.cli import main; code = main(['experiment', {str(SMOKE)!r}, "
                        "'--check', '-o', 'unused']); print(code, 'pybullet' in sys.modules)")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.splitlines()[-1] == "0 False"
