"""``--task NAME`` in the executive's commands: a task's shipped policy, guards, perception and demonstration, found
by the task's name in the ``policies`` package or through a ``wrc.policies`` entry point (the box example's)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main
from executive.commands import UsageError, policy_path
from executive.datafiles import (
    TaskPolicyError,
    policy_default,
    policy_folders,
    shipped_policy,
    task_file,
    task_policy,
)

POLICIES = Path(__file__).resolve().parents[2] / "policies"


def test_every_task_with_a_policy_folder_is_found_by_name() -> None:
    folders = policy_folders()
    assert {"panel_installation", "window_installation"} <= set(folders)
    assert "box_handover" in folders  # registered by the example's `wrc.policies` entry point
    assert Path(str(folders["box_handover"])).name == "policy"


@pytest.mark.parametrize(("task", "agent", "expected"), [
    ("panel_installation", None, "panel_installation/policy.yaml"),
    ("window_installation", "arm", "window_installation/arm.yaml"),
    ("window_installation", "ugv", "window_installation/ugv.yaml"),
    ("box_handover", None, "box_handover/policy/policy.yaml"),
])
def test_a_task_s_policy(task: str, agent: str | None, expected: str) -> None:
    path = task_policy(task, agent)
    assert path.is_file()
    assert path.as_posix().endswith(expected)


@pytest.mark.parametrize(("task", "agent", "message"), [
    ("window_installation", None, "ships one policy per robot (arm, ugv); choose one with --agent NAME"),
    ("window_installation", "crane", "--agent 'crane': task 'window_installation' ships no policy for that robot "
                                     "(it ships: arm, ugv)"),
    ("panels", None, "--task 'panels': no policy folder is shipped for that task; did you mean "
                     "'panel_installation'?"),
    ("drywall", None, "--task 'drywall': no policy folder is shipped for that task (tasks with one: "),
])
def test_a_task_s_policy_errors_name_what_is_shipped(task: str, agent: str | None, message: str) -> None:
    with pytest.raises(TaskPolicyError) as err:
        task_policy(task, agent)
    assert message in str(err.value)


def test_a_task_s_other_files() -> None:
    assert task_file("window_installation", "demonstration.jsonl") == POLICIES / "window_installation" / \
        "demonstration.jsonl"
    assert task_file("panel_installation", "guards.yaml") == POLICIES / "panel_installation" / "guards.yaml"
    assert task_file("panel_installation", "nothing.yaml") is None
    with pytest.raises(TaskPolicyError, match="'nowhere'"):
        task_file("nowhere", "guards.yaml")


@pytest.mark.parametrize(("policy", "task", "agent", "expected"), [
    ("mine.yaml", None, None, "mine.yaml"),
    (None, "window_installation", "arm", str(POLICIES / "window_installation" / "arm.yaml")),
    (None, None, None, str(shipped_policy())),
])
def test_policy_path_file_else_task_else_default(policy: str | None, task: str | None, agent: str | None,
                                                 expected: str) -> None:
    assert policy_path(policy, task, agent) == expected


@pytest.mark.parametrize(("policy", "task", "message"), [
    ("mine.yaml", "panel_installation", "give a policy file (mine.yaml) or --task panel_installation, not both"),
    (None, "window_installation", "choose one with --agent NAME"),
])
def test_policy_path_errors(policy: str | None, task: str, message: str) -> None:
    with pytest.raises(UsageError, match=message.replace("(", r"\(").replace(")", r"\)")):
        policy_path(policy, task)


@pytest.mark.parametrize(("args", "task", "robot"), [
    (["--task", "panel_installation"], "panel_installation", "robot"),
    (["--task", "window_installation", "--agent", "ugv"], "window_installation", "ugv"),
    (["--task", "box_handover"], "box_handover", "arm"),
])
def test_inspect_a_task(args: list[str], task: str, robot: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", *args]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert f"(task {task}, robot {robot}," in first


@pytest.mark.parametrize(("argv", "message"), [
    (["inspect", "--task", "panels"], "did you mean 'panel_installation'?"),
    (["inspect", "--task", "window_installation"], "choose one with --agent NAME"),
    (["export", "--task", "window_installation", "--agent", "crane"], "ships no policy for that robot"),
    (["learn", "-o", "never.yaml"], "give one or more recordings"),
    (["learn", "x.jsonl", "--task", "panel_installation", "-o", "never.yaml"], "give recordings or --task"),
    (["guards", "check"], "give the guard file to check, or --task NAME"),
])
def test_a_wrong_task_is_a_usage_error(argv: list[str], message: str, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_learn_from_a_task_s_demonstration(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "arm.yaml"
    assert main(["learn", "--task", "window_installation", "--agent", "arm", "-o", str(out)]) == 0
    assert capsys.readouterr().err.endswith(f"wrote {out}\n")
    assert main(["inspect", str(out), "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)
    assert main(["inspect", "--task", "window_installation", "--agent", "arm", "--json"]) == 0
    shipped = json.loads(capsys.readouterr().out)
    assert learned["behaviours"] == shipped["behaviours"]
    assert (learned["states"], learned["transitions"]) == (shipped["states"], shipped["transitions"])


def test_export_by_task_equals_export_of_the_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "--task", "window_installation", "--agent", "arm"]) == 0
    by_task = capsys.readouterr().out
    assert main(["export", str(POLICIES / "window_installation" / "arm.yaml")]) == 0
    assert capsys.readouterr().out == by_task
    assert "<root BTCPP_format=\"4\"" in by_task


@pytest.mark.parametrize("task", ["panel_installation", "box_handover"])
def test_guards_check_a_task_s_shipped_guards(task: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["guards", "check", "--task", task]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1].startswith("ok: ") and "syntax and units only" not in out


def test_viz_tree_of_a_team_s_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "arm.dot"
    assert main(["viz", "tree", "--task", "window_installation", "--agent", "arm", "-o", str(target)]) == 0
    assert target.read_text(encoding="utf-8").startswith("digraph")
    assert capsys.readouterr().err.startswith(f"wrote {target}")


@pytest.mark.parametrize(("shipped", "task"), [
    (POLICIES / "window_installation" / "arm.yaml", "window_installation"),  # a team's folder: no policy.yaml
    (None, "box_handover"),  # a folder registered through the wrc.policies entry point
])
def test_a_policy_s_defaults_come_from_any_task_s_folder(shipped: Path | None, task: str, tmp_path: Path) -> None:
    source = shipped if shipped is not None else task_policy(task)
    policy = tmp_path / "policy.yaml"
    policy.write_bytes(source.read_bytes())  # nothing beside it
    for name in ("guards.yaml", "perception.yaml"):
        assert policy_default(policy, task, name) == task_file(task, name) == source.with_name(name)
