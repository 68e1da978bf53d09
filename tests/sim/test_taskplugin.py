"""Tasks as plugins (``sim.taskplugin``): registration through ``wrc.tasks``, finding a task file's plugin, and the
experiment engine reaching a task only through it."""

from __future__ import annotations

import argparse
import importlib.metadata as metadata
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from sim import taskplugin
from sim.experiment.config import ConfigError, load_config
from sim.experiment.jobs import run_job
from sim.taskplugin import GROUP, TaskFileError, TaskInfo, TaskPlugin, plugin_for, plugins


class ToyTask(TaskPlugin):
    """A task written only against the plugin API: its episodes succeed when the seed is even."""

    name = "toy"
    description = "a toy task for the tests"
    # no task_package: it ships no task file, its task files are given by path

    def info(self, task: str | Path) -> TaskInfo:
        return TaskInfo(tick_hz=5.0)

    def shipped_policies(self, task: str | Path) -> str:
        return str(Path(task).with_name("toy_policy.yaml"))

    def record_main(self, args: argparse.Namespace) -> int:
        return 0

    def run_main(self, args: argparse.Namespace) -> int:
        return 0 if args.seed % 2 == 0 else 1

    def episode_job(self, job: Mapping[str, Any]) -> dict[str, Any]:
        even = int(job["seed"]) % 2 == 0
        return {"success": even, "class": "success" if even else "toy_failure", "why": "", "tick_hz": job["tick_hz"]}


class NotAPlugin:
    name = "toy"


def _ep(name: str, value: str) -> metadata.EntryPoint:
    return metadata.EntryPoint(name=name, value=value, group=GROUP)


@pytest.fixture
def with_toy(monkeypatch: pytest.MonkeyPatch) -> None:
    installed = taskplugin._entry_points()
    monkeypatch.setattr(taskplugin, "_entry_points", lambda: [*installed, _ep("toy", f"{__name__}:ToyTask")])


@pytest.fixture
def toy_task(tmp_path: Path) -> Path:
    path = tmp_path / "toy.yaml"
    path.write_text("name: toy\nscene: toy\n", encoding="utf-8")
    return path


def test_the_shipped_tasks_are_installed_plugins_named_as_their_scene() -> None:
    found = plugins()
    assert {"panel_installation", "window_installation"} <= set(found)
    assert found["panel_installation"].shipped_tasks() == ["panel_installation"]
    assert found["window_installation"].shipped_tasks() == ["window_installation"]
    for name, task in found.items():
        assert task.name == name and task.description
        assert task.shipped("guards.yaml").is_file()


@pytest.mark.parametrize("task, name, tick_hz, agents", [
    ("panel_installation", "panel_installation", 30.0, ()),
    ("window_installation", "window_installation", 10.0, ("ugv", "arm")),
])
def test_a_task_file_names_its_plugin(task: str, name: str, tick_hz: float, agents: tuple[str, ...]) -> None:
    found = plugin_for(task)
    assert found.name == name
    info = found.info(task)
    assert (info.tick_hz, info.agents) == (tick_hz, agents)
    assert info.demonstrations is (name == "panel_installation") and info.subjects is (name == "panel_installation")


def test_wrc_tasks_lists_every_installed_plugin(capsys: pytest.CaptureFixture[str], with_toy: None) -> None:
    assert taskplugin.tasks_main(argparse.Namespace()) == 0
    out = capsys.readouterr().out
    assert "panel_installation: a mobile manipulator" in out and "task files: window_installation" in out
    assert "toy: a toy task for the tests" in out and "task files: (none shipped)" in out


@pytest.mark.parametrize("text, message", [
    ("name: x\nscene: drywall\n", r"x.yaml:2: key 'scene' is 'drywall'; expected the task plugin .* panel_installation"),
    ("name: x\nscene: panel_instalation\n",
     r"x.yaml:2: key 'scene' is 'panel_instalation' \(did you mean 'panel_installation'\?\); expected the task plugin"),
    ("name: x\nscene: panels\n", r"x.yaml:2: key 'scene' is 'panels': that task is named 'panel_installation'; "
                                 r"installed: .*panel_installation, window_installation"),
    ("name: x\nscene: window\n", r"x.yaml:2: key 'scene' is 'window': that task is named 'window_installation'"),
    ("name: x\nscene: [window]\n", r'x.yaml:2: key .scene. is \["window"\]; expected the task plugin'),
    ("name: x\n", r"x.yaml:\d+: key 'scene' is missing; expected the task plugin that builds this world, one of: "),
    ("- a list\n", r"the top level must be a mapping"),
])
def test_a_task_file_no_plugin_takes_is_refused_naming_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "x.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(TaskFileError, match=message):
        plugin_for(path)


def test_an_unknown_task_name_lists_the_shipped_ones() -> None:
    # (with the example task installed, as CI does, its box_handover comes first)
    with pytest.raises(TaskFileError, match=r"unknown task 'drywall'; known: (box_handover, )?panel_installation, "
                                            r"window_installation \(or pass a path to a YAML\)"):
        plugin_for("drywall")


@pytest.mark.parametrize("name, message", [
    ("panels", r"no task 'panels': it is named 'panel_installation' \(installed: (box_handover, )?panel_installation, "
               r"window_installation\)"),
    ("wall_panels", r"no task 'wall_panels': it is named 'panel_installation'"),
    ("window", r"no task 'window': it is named 'window_installation'"),
    ("window_instalation", r"unknown task 'window_instalation' \(did you mean 'window_installation'\?\); known: "),
])
def test_a_task_s_other_name_or_a_misspelt_one_names_the_task(name: str, message: str) -> None:
    with pytest.raises(TaskFileError, match=message):
        plugin_for(name)


def test_an_unknown_plugin_name_says_which_is_close() -> None:
    with pytest.raises(ValueError, match=r"unknown task plugin 'panel_instalation' \(did you mean "
                                         r"'panel_installation'\?\); known: "):
        taskplugin.plugin("panel_instalation")


class HandledTask(TaskPlugin):
    """A task whose methods are functions of this module, named in ``handlers``."""

    name = "handled"
    handlers = {"run_main": f"{__name__}:_handled_run", "record_main": f"{__name__}:_handled_run",
                "episode_job": f"{__name__}:_handled_job"}

    def info(self, task: str | Path) -> TaskInfo:
        return TaskInfo(tick_hz=5.0)

    def shipped_policies(self, task: str | Path) -> str:
        return ""


class UnknownHandler(HandledTask):
    handlers = {**HandledTask.handlers, "draw": f"{__name__}:_handled_run"}


class MissingHandler(HandledTask):
    handlers = {"record_main": f"{__name__}:_handled_run"}


def _handled_run(args: argparse.Namespace) -> int:
    return int(args.seed)


def _handled_job(job: Mapping[str, Any]) -> dict[str, Any]:
    return {"success": True, "class": "success", "why": "", "seed": job["seed"]}


@pytest.mark.parametrize("value, message", [
    (f"{__name__}:NotAPlugin", "is not a TaskPlugin"),
    (f"{__name__}:ToyTask", "the plugin calls itself 'toy'"),
    (f"{__name__}:UnknownHandler", r"'handled' = .*UnknownHandler': handlers for unknown methods draw; known: "
                                   "record_main, run_main, snapshot_main, record_job, episode_job"),
    (f"{__name__}:MissingHandler", "the plugin neither writes nor names a handler for run_main, episode_job"),
])
def test_a_broken_registration_is_an_error_naming_the_entry_point(value: str, message: str) -> None:
    name = {"NotAPlugin": "toy", "ToyTask": "other"}.get(value.rsplit(":", 1)[1], "handled")
    with pytest.raises(TypeError, match=message):
        plugins([_ep(name, value)])


def test_a_plugin_s_handlers_run_its_methods_and_a_method_it_has_not_says_so() -> None:
    task = plugins([_ep("handled", f"{__name__}:HandledTask")])["handled"]
    assert task.run_main(argparse.Namespace(seed=3)) == 3
    assert task.episode_job({"seed": 4}) == {"success": True, "class": "success", "why": "", "seed": 4}
    with pytest.raises(ValueError, match="^task 'handled' draws no snapshots$"):
        task.snapshot_main(argparse.Namespace())
    with pytest.raises(ValueError, match="^task 'handled' records no demonstrations in experiments$"):
        task.record_job({})


def test_a_plugin_from_outside_is_found_by_its_task_files_scene(with_toy: None, toy_task: Path) -> None:
    assert isinstance(plugin_for(toy_task), ToyTask)
    assert taskplugin.run_main(argparse.Namespace(task=str(toy_task), seed=2)) == 0
    assert taskplugin.run_main(argparse.Namespace(task=str(toy_task), seed=3)) == 1


def _config(tmp_path: Path, task: Path, evaluation: str) -> Path:
    path = tmp_path / "exp.yaml"
    path.write_text(f"name: toy_exp\ntask: {task}\nguards: none\npolicies:\n  files: {{toy1: shipped}}\n"
                    f"evaluations:\n  - {evaluation}\n", encoding="utf-8")
    return path


def test_an_experiment_on_a_plugin_task_takes_what_its_plugin_says(with_toy: None, toy_task: Path,
                                                                    tmp_path: Path) -> None:
    config = load_config(_config(tmp_path, toy_task, "{name: g, policies: [toy1], trials: 4, seed_start: 0}"))
    assert config.scene == "toy"
    assert config.files["toy1"] == str(toy_task.with_name("toy_policy.yaml"))
    (ev,) = config.evaluations
    assert ev.tick_hz == 5.0 and ev.subjects == (0, 1, 2, 3)


@pytest.mark.parametrize("evaluation, message", [
    ("{name: g, policies: [toy1], trials: 2, seed_start: 0, panels: 2}",
     r"evaluations.g.panels: expected no panels \(task 'toy' takes none\)"),
    ("{name: g, policies: [toy1], seed_start: 0}", "evaluations.g.trials: expected trials: N"),
])
def test_an_experiment_key_the_plugin_does_not_take_is_refused(with_toy: None, toy_task: Path, tmp_path: Path,
                                                              evaluation: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_config(_config(tmp_path, toy_task, evaluation))


@pytest.mark.parametrize("kind, seed, success, cls", [
    ("episode", 2, True, "success"),
    ("episode", 3, False, "toy_failure"),
    ("record", 2, False, "error"),  # the toy task records no demonstrations: the job says so
])
def test_a_job_runs_by_its_tasks_plugin(with_toy: None, kind: str, seed: int, success: bool, cls: str) -> None:
    result = run_job({"kind": kind, "scene": "toy", "seed": seed, "tick_hz": 5.0})
    assert (result["success"], result["class"]) == (success, cls)
    if kind == "record":
        assert "records no demonstrations" in result["why"]


@pytest.mark.parametrize("scene, task, text", [
    ("panel_installation", "panel_installation", "format: wrc-policy/1\nmodels: 3\n"),
    ("window_installation", "window_installation",
     '{"ugv": "format: wrc-policy/1\\nmodels: 3\\n", "arm": "format: wrc-policy/1\\nmodels: 3\\n"}'),
])
def test_an_episode_job_whose_policy_does_not_compile_is_a_policy_error(tmp_path: Path, scene: str, task: str,
                                                                        text: str) -> None:
    result = run_job({"kind": "episode", "scene": scene, "task": task, "policy_text": text, "seed": 1, "subject": 0,
                      "runlog": str(tmp_path / "run.jsonl"), "policy": "p"})
    assert (result["success"], result["class"]) == (False, "policy_error")
    assert result["why"].startswith("the policy does not compile: ") and result["why"].endswith(
        ".yaml:2: models: expected a list of models, found 3")
    assert len(result["why"]) <= 600
