"""The ``wrc`` command line as a table of the mistakes a user makes (issue 22): each bad input, its one-line error,
its exit status, and that nothing on disk changed (the working folder hashed before and after). The options are
checked before anything runs, so no row starts a simulation; they run in-process through ``executive.cli.main``,
and by subprocess only where the exit path needs a process (a closed pipe). See docs/cli.md."""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from executive.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "examples" / "panel_demo.jsonl"
WINDOW_ARM = ROOT / "policies" / "window_installation" / "arm.yaml"
PANEL_TASK = ROOT / "sim" / "panel_installation" / "panel_installation.yaml"
SHIPPED_DEMO = ROOT / "policies" / "panel_installation" / "demonstration.jsonl"


def _tree_hash(folder: Path) -> str:
    """A hash of every path and file content under ``folder``."""
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        digest.update(str(path.relative_to(folder)).encode())
        if path.is_file():
            digest.update(path.read_bytes())
    return digest.hexdigest()


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A working folder with earlier results in ``out/`` (which no refused command may touch) and bad task files."""
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    for name in ("run-panel_installation.jsonl", "run-window_installation.jsonl", "demo.jsonl", "policy.yaml",
                 "scene-panel_installation.png"):
        (out / name).write_text(f"an earlier result: {name}\n", encoding="utf-8")
    (out / "policy_dir").mkdir()
    text = PANEL_TASK.read_text(encoding="utf-8")
    (tmp_path / "timout.yaml").write_text(text.replace("\ntimeout:", "\ntimout:"), encoding="utf-8")
    (tmp_path / "heavy.yaml").write_text(text.replace("mass: 8.0", "mass: heavy"), encoding="utf-8")
    yield tmp_path


# argv, a substring of the one-line error on standard error, the exit status
ROWS: list[tuple[str, list[str], str, int]] = [
    # Silently ignored: a task file, an option the task does not take, a policy of another task.
    ("run: a task file with a typo", ["run", "--task", "timout.yaml", "--quiet"], "2 problem(s) in task", 2),
    ("run: a task file with a bad value", ["run", "--task", "heavy.yaml", "--quiet"], "mass", 2),
    ("run: --panels on the window task", ["run", "--task", "window_installation", "--panels", "2"],
     "--panels: task 'window_installation' takes no --panels", 2),
    ("run: --agent-policy on the panel task", ["run", "--agent-policy", f"arm={WINDOW_ARM}"],
     "--agent-policy: task 'panel_installation' takes no --agent-policy", 2),
    ("run: --policy on the window task", ["run", "--task", "window_installation", "--policy", str(WINDOW_ARM)],
     "takes no --policy", 2),
    ("run: a window policy on the panel task", ["run", "--policy", str(WINDOW_ARM)],
     "a policy of task 'window_installation', not of 'panel_installation'", 2),
    ("run: --subject on the window task", ["run", "--task", "window_installation", "--subject", "3"],
     "takes no --subject", 2),
    ("run: --takeover on the window task", ["run", "--task", "window_installation", "--takeover", "scripted"],
     "takes no --takeover", 2),
    ("record: --panels on the window task", ["record", "--task", "window_installation", "--panels", "2", "-o",
                                            "out/demo.jsonl"], "takes no --panels in wrc record", 2),
    ("record: a task file with a typo", ["record", "--task", "timout.yaml", "-o", "out/demo.jsonl"],
     "2 problem(s) in task", 2),
    # Results destroyed by a rejected command: refused before anything is opened.
    ("run: --tick-hz 0", ["run", "--tick-hz", "0"], "argument --tick-hz: expected a number > 0, got 0", 2),
    ("run: --idle-stop -1", ["run", "--idle-stop", "-1"], "argument --idle-stop: expected a number > 0", 2),
    ("run: --max-attempts 0", ["run", "--max-attempts", "0"], "argument --max-attempts: expected an integer >= 1", 2),
    ("run: --log into a missing folder outside", ["run", "--log", "/nonexistent/dir/run.jsonl"],
     "no folder /nonexistent/dir", 2),
    ("run: --log a folder", ["run", "--log", "out"], "argument --log: out: is a folder", 2),
    ("run: --picture of an unknown format", ["run", "--picture", "out/tree.jpg"], "writes .png or .svg or .dot", 2),
    ("learn: -o a folder", ["learn", str(DEMO), "-o", "out/policy_dir"], "out/policy_dir: is a folder", 2),
    ("learn: -o into a missing folder outside", ["learn", str(DEMO), "-o", "/nonexistent/dir/policy.yaml"],
     "no folder /nonexistent/dir", 2),
    ("learn: -o not YAML", ["learn", str(DEMO), "-o", "out/policy.json"], "writes .yaml or .yml files only", 2),
    ("record: -o a folder", ["record", "-o", "out"], "argument -o/--output: out: is a folder", 2),
    ("experiment: -o under a missing folder outside", ["experiment", "x.yaml", "-o", "/nonexistent/dir/out"],
     "no folder /nonexistent/dir", 2),
    ("experiment: --jobs 0", ["experiment", "x.yaml", "-o", "out/x", "--jobs", "0"], "argument --jobs", 2),
    ("export: -o not XML", ["export", "-o", "out/tree.txt"], "writes .xml files only", 2),
    ("viz tree: -o of an unknown format", ["viz", "tree", "-o", "out/tree.jpg"], "writes .png or .svg or .dot", 2),
    # Never ends: --every must be positive.
    ("snapshot: --every 0", ["snapshot", "--replay", str(SHIPPED_DEMO), "--every", "0"],
     "argument --every: expected a number > 0, got 0", 2),
    ("snapshot: --every -1", ["snapshot", "--replay", str(SHIPPED_DEMO), "--every", "-1"], "argument --every", 2),
    ("snapshot: --replay of a missing file", ["snapshot", "--replay", "missing.jsonl"],
     "--replay missing.jsonl: no such recording", 2),
    # Messages: the flag named; the format the extension says.
    ("run: --seed -1", ["run", "--seed", "-1"], "argument --seed: expected an integer >= 0, got -1", 2),
    ("record: --subject -1", ["record", "--subject", "-1", "-o", "out/demo.jsonl"],
     "argument --subject: expected an integer >= 0, got -1", 2),
    ("run: --panels 0", ["run", "--panels", "0"], "argument --panels: expected an integer >= 1", 2),
    ("snapshot: -o x.jpg", ["snapshot", "-o", "out/x.jpg"], "x.jpg: writes .png files only, not .jpg", 2),
    ("record: --perception a file", ["record", "--perception", "p.yaml", "-o", "out/demo.jsonl"],
     "argument --perception: invalid choice", 2),
    # Help: a command's sub-command named as the user types it, not by an internal name.
    ("guards alone", ["guards"], "the following arguments are required: {check}", 2),
    ("viz alone", ["viz"], "the following arguments are required: {tree,esec,run}", 2),
]


@pytest.mark.parametrize(("argv", "error", "status"), [row[1:] for row in ROWS], ids=[row[0] for row in ROWS])
def test_a_bad_input_is_refused_in_one_line_and_changes_nothing(
        argv: list[str], error: str, status: int, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = _tree_hash(workdir)
    assert main(argv) == status
    captured = capsys.readouterr()
    lines = [line for line in captured.err.splitlines() if not line.startswith(("usage:", " "))]
    assert lines and lines[0].startswith(f"wrc {argv[0]}") and ": error: " in lines[0] and error in lines[0], captured.err
    # A task file's problems are listed below its first (the loaders' texts: their own rows in the loaders' tests).
    if "timout.yaml" in argv:
        assert "unknown key 'timout' (did you mean 'timeout'?)" in captured.err, captured.err
        assert captured.err.count("missing key 'timeout'") == 1, captured.err
    assert len(lines) == 1 or "task file" in " ".join(argv) or argv[argv.index("--task") + 1].endswith(".yaml")
    assert "Traceback" not in captured.err and "guards_command" not in captured.err
    assert captured.out == ""
    assert _tree_hash(workdir) == before
    assert not list(workdir.rglob("*.partial*")) and not list(workdir.rglob("*.tmp"))


# ------------------------------------------------------------------------------------------------ the rules


def _commands(parser: argparse.ArgumentParser, prefix: str = "wrc") -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """Every command and sub-command parser, by its command line (``wrc viz tree``)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield f"{prefix} {name}", sub
                yield from _commands(sub, f"{prefix} {name}")


def test_every_command_s_help_has_an_example() -> None:
    for name, parser in _commands(build_parser()):
        if parser.add_help:  # a command that cannot load has no help of its own
            assert parser.epilog and parser.epilog.startswith("example:\n  wrc "), name


SHARED = ("--task", "--policy", "--guards", "--no-guards", "--perception", "--seed", "--subject", "--quiet",
          "--agent", "--model", "--camera", "--panels", "--noise", "--strategy", "--plain", "--fault", "--gui")


def test_a_shared_flag_means_the_same_everywhere() -> None:
    """One help text per shared flag across every command that takes it (its default stated in it)."""
    texts: dict[str, set[str]] = {}
    for _, parser in _commands(build_parser()):
        for action in parser._actions:
            for flag in action.option_strings:
                if flag in SHARED and action.help != argparse.SUPPRESS:  # the same but for the default
                    texts.setdefault(flag, set()).add(str(action.help).split("(default: ")[0])
    assert set(texts) == set(SHARED)
    assert {flag: len(helps) for flag, helps in texts.items() if len(helps) > 1} == {}
    helps = {action.option_strings[0]: str(action.help) for _, parser in _commands(build_parser())
             for action in parser._actions if action.option_strings}
    for flag in ("--task", "--seed", "--subject", "--panels", "--camera", "--guards", "--perception", "--policy",
                 "--tick-hz", "--every"):
        assert "default" in helps[flag], flag


def test_a_deprecated_spelling_still_works_and_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    args = build_parser().parse_args(["viz", "tree", "-o", "t.svg", "--runlog", "r.jsonl"])
    assert args.log == "r.jsonl"
    assert capsys.readouterr().err == "warning: wrc viz tree --runlog is deprecated; use --log\n"


# ------------------------------------------------------------------------------------------------ outputs


def test_an_output_is_replaced_only_once_written(workdir: Path, capsys: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from executive.commands import output

    target = workdir / "out" / "policy.yaml"
    assert main(["learn", str(DEMO), "-o", "new/policy.yaml"]) == 0  # a missing folder inside the working one
    assert (workdir / "new" / "policy.yaml").read_text(encoding="utf-8").startswith("#")
    assert capsys.readouterr().err == "wrote new/policy.yaml\n"

    def broken(path: str, text: str) -> None:
        with output.writing(path) as temporary:
            temporary.write_text(text[:100], encoding="utf-8")
            raise OSError("disk full")

    monkeypatch.setattr(output, "write_text", broken)
    before = target.read_bytes()
    assert main(["learn", str(DEMO), "-o", str(target)]) == 2
    assert "disk full" in capsys.readouterr().err
    assert target.read_bytes() == before and not list(target.parent.glob(".*partial*"))
    with pytest.raises(OSError), output.writing(workdir / "made" / "deep" / "x.yaml") as temporary:
        temporary.write_text("x", encoding="utf-8")
        raise OSError("failed")
    assert not (workdir / "made").exists()  # the folders made for a file that was never written go too


def test_run_uses_the_task_file_for_the_panel_world(workdir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``wrc run --task FILE`` builds the panel world from FILE (and its default run log names the task)."""
    from sim.panel_installation import run

    short = workdir / "short.yaml"
    short.write_text(PANEL_TASK.read_text(encoding="utf-8").replace("\ntimeout: 150.0", "\ntimeout: 5.0"),
                     encoding="utf-8")
    seen: dict[str, object] = {}

    def fake(compiled: object, **kwargs: object) -> object:
        seen.update(kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(run, "run_episode", fake)
    assert main(["run", "--task", str(short), "--quiet"]) == 130
    assert seen["task"] == str(short) and seen["panels"] == 1 and seen["tick_hz"] == 30.0
    assert Path(str(seen["log_path"])).parent == Path("out")
    assert (workdir / "out" / "run-panel_installation.jsonl").read_text(encoding="utf-8").startswith("an earlier")


# ------------------------------------------------------------------------------------------------ exit paths


def test_ctrl_c_while_the_commands_load_is_130_without_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    class Loading:
        name, value = "slow", "slow:add"

        def load(self) -> object:
            raise KeyboardInterrupt

    assert main(["slow"], entry_points=[Loading()]) == 130  # type: ignore[list-item]
    assert capsys.readouterr().err == "interrupted\n"


def test_a_reader_that_stops_ends_the_command_quietly() -> None:
    """``wrc decide --json | head -1``: exit 0, nothing on standard error."""
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "decide", "--task", "panel_installation",
                             str(SHIPPED_DEMO), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert json.loads(first)["decision"] and err == ""


def test_an_interactive_recording_goes_on_after_a_failed_grasp_and_ends_with_its_input(
        workdir: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """``g`` at t = 0 fails (no panel at the cup): said, recorded, and the session goes on; at the end of the input
    it ends once nothing moves, as ``interrupted by end of input``, exit 1; the recording is kept."""
    monkeypatch.setattr(sys, "stdin", io.StringIO("g\n"))
    assert main(["record", "--interactive", "--subject", "1", "--seed", "1", "--plain", "--no-observation", "-o",
                 "out/demo.jsonl"]) == 1
    captured = capsys.readouterr()
    records = [json.loads(line) for line in (workdir / "out" / "demo.jsonl").read_text().splitlines()]
    assert [r["name"] for r in records if r["kind"] == "behaviour"] == ["grasp"]
    failures = [r for r in records if r["kind"] == "skill_failure"]
    assert len(failures) == 1 and failures[0]["skill"] == "grasp" and failures[0]["t"] < 1.0
    outcome = records[-1]
    assert outcome["kind"] == "outcome" and outcome["reason"] == "interrupted" and outcome["by"] == "end of input"
    assert outcome["t"] > failures[0]["t"]  # the session went on after the failure
    assert "grasp failed:" in captured.err and "keys: g grasp" in captured.err
    assert captured.out.startswith("out/demo.jsonl: subject 1") and "by end of input" in captured.out
