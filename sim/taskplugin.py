"""Tasks as plugins: what a task gives the simulator's commands and its experiment engine.

A task is one :class:`TaskPlugin`, registered under the ``wrc.tasks`` entry-point group of its distribution::

    [project.entry-points."wrc.tasks"]
    box_handover = "box_handover.plugin:BoxHandover"

The entry point names the plugin (a :class:`TaskPlugin` subclass taking no arguments, or an instance); its task files
name it in their ``scene`` key, and their shipped ones lie in the plugin's ``task_package``/``task_folder``. ``wrc
record``, ``wrc run``, experiment configs and experiment jobs reach a task only through its plugin
(:func:`plugin_for`); ``wrc tasks`` lists the installed ones. Each call reads the installed plugins afresh, as the
skill registry does.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata as metadata
import sys
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.datafiles import is_path, policy_folders, resolve, shipped_names
from executive.problems import FileProblems, Problem, brief_repr, did_you_mean
from executive.yamlfile import line_of, load_mapping

GROUP = "wrc.tasks"
NAME_CUTOFF = 0.8
"""How close (difflib's ratio) a task or plugin name must be to one installed to be suggested."""


class TaskFileError(FileProblems):
    """A task file or name that no installed task plugin takes: the message names the file, the line and the
    installed tasks."""

    what = "task"


@dataclass(frozen=True)
class TaskInfo:
    """What the experiment engine must know of one task file before it plans any job."""

    tick_hz: float
    """The executive's default tick rate (Hz)."""
    agents: tuple[str, ...] = ()
    """The robots of a team, each run by its own executive with its own policy (``policies.files`` maps each to a
    file); empty: one robot, one policy file."""
    demonstrations: bool = False
    """Whether the task records demonstrations (an experiment may learn its policies)."""
    subjects: bool = False
    """Whether episodes are drawn per worker subject (``subjects:``); else an evaluation set gives ``trials: N``."""
    evaluation_keys: frozenset[str] = field(default_factory=frozenset)
    """The evaluation-set keys this task takes beyond the common ones (``name``, ``policies``, ``subjects``/``trials``,
    seeds, ``attempts``, ``tick_hz``)."""
    fault_kinds: frozenset[str] | None = None
    """The fault kinds (``sim.faults.KINDS``) this task's world injects, when it takes ``faults``; None: every kind."""
    robot_override: bool = False
    """Whether an experiment may override the robot's description (``robot: {stop_limits_scale: K}``)."""
    robot: str = ""
    """The robot model (shipped name or path) that an experiment's robot override scales: the config checks that
    the scaled stop limits hold (``robot_models.model.load``); empty: unchecked."""
    check_strategy: Callable[[str], object] | None = None
    """Loads a worker strategy (a shipped name or a path) of this task, raising ``ValueError`` naming its problems:
    how an experiment config checks its ``strategy`` keys; None: unchecked."""
    check_overrides: Callable[[Mapping[str, Any]], object] | None = None
    """Raises ``TypeError`` or ``ValueError`` when a mapping is not parameters of this task's worker subject: how an
    experiment config checks its ``overrides`` keys; None: unchecked."""
    takeover: bool = False
    """Whether the task's episode jobs take an operator's takeover (a job's ``takeover``): what an experiment's
    correction rounds (``corrections:``) need."""
    reference: Mapping[str, Any] | None = None
    """Published figures the results table sets beside ours (keys of ``sim.experiment.results.PAPER``); None: the
    table has no paper column."""
    run_options: frozenset[str] = frozenset()
    """The options of ``wrc record`` and ``wrc run`` that only some tasks take (``sim.commands.TASK_OPTIONS``:
    ``panels``, ``subject``, ``policy``, ...) that this task takes; any other given is refused before the command
    starts."""


class TaskPlugin(ABC):
    """One task: its world, its scripted operator, its episodes and its experiment jobs.

    Subclasses set the class attributes and implement the abstract methods; every method takes the task file by
    shipped name or path (the ``--task`` value). A job is a JSON-ready mapping that the experiment engine builds
    (``sim.experiment.runner``) and its result a JSON-ready dict (``sim.experiment.jobs``).
    """

    name: str = ""
    """The plugin's name: its entry point's name and the ``scene`` of its task files."""
    description: str = ""
    """One line for ``wrc tasks``."""
    task_package: str = ""
    """The package whose ``task_folder`` holds the shipped task files (``NAME.yaml``); empty: none shipped (task
    files are given by path)."""
    task_folder: str = "tasks"
    policy_folder: Path | None = None
    """The folder of the shipped demonstration, policies, guards and perception; None (the default): the one the
    executive finds for the task's name (``executive.datafiles.policy_folders``: ``policies/NAME/``, or the folder
    a ``wrc.policies`` entry point of the task's distribution names), so every command finds the same files."""
    renamed_from: tuple[str, ...] = ()
    """Other names of this task that ``--task``, a config's ``task:`` or a task file's ``scene`` may still carry:
    each is refused with an error naming :attr:`name`."""
    handlers: Mapping[str, str] = {}
    """The methods this task runs by a function of its own module, imported when first called (so ``wrc tasks``
    loads no world): method name (one of :data:`HANDLED`) -> ``module:function``, called with the method's
    argument. A method neither written nor named here says the task does not do it."""

    def shipped_tasks(self) -> list[str]:
        """The names of this plugin's shipped task files that are of its scene."""
        if not self.task_package:
            return []
        names = shipped_names(self.task_package, self.task_folder, "{name}.yaml")
        return [n for n in names if _scene(resolve(n, package=self.task_package, folder=self.task_folder,
                                                   what="task", error=TaskFileError)) == self.name]

    def shipped(self, name: str) -> Path:
        """A file of the task's shipped policy folder (``guards.yaml``, ``policy.yaml``, ...)."""
        folder = self.policy_folder
        if folder is None:
            found = policy_folders().get(self.name)
            if found is None:
                raise FileNotFoundError(f"task {self.name!r} ships no policy folder")
            folder = Path(str(found))
        return folder / name

    @abstractmethod
    def info(self, task: str | Path) -> TaskInfo:
        """Load and check the task file; what the experiment engine must know of it."""

    @abstractmethod
    def shipped_policies(self, task: str | Path) -> str | dict[str, str]:
        """The shipped policy file (one robot) or the file of each robot of the team (``agent -> path``)."""

    def record_main(self, args: argparse.Namespace) -> int:
        """``wrc record``: one demonstration by the task's scripted (or interactive) operator."""
        return int(self._handled("record_main", args, "records no demonstrations"))

    def run_main(self, args: argparse.Namespace) -> int:
        """``wrc run``: one episode under the executive; exit 0 when the task succeeded, 1 when not."""
        return int(self._handled("run_main", args, "runs no episodes"))

    def snapshot_main(self, args: argparse.Namespace) -> int:
        """``wrc snapshot``: pictures of the task's scene (and of its robot camera's view)."""
        return int(self._handled("snapshot_main", args, "draws no snapshots"))

    def record_job(self, job: Mapping[str, Any]) -> dict[str, Any]:
        """An experiment's demonstration job: record, learn, return the result with ``policy_text``."""
        return dict(self._handled("record_job", job, "records no demonstrations in experiments"))

    def episode_job(self, job: Mapping[str, Any]) -> dict[str, Any]:
        """An experiment's episode job: run it, return its result (``success``, ``class``, ``why``, ...)."""
        return dict(self._handled("episode_job", job, "runs no episode jobs"))

    def _handled(self, method: str, arg: Any, refusal: str) -> Any:
        """``method``'s handler (:attr:`handlers`) called with ``arg``; ``ValueError`` saying the task ``refusal``
        when it has none."""
        target = self.handlers.get(method)
        if target is None:
            raise ValueError(f"task {self.name!r} {refusal}")
        module, _, function = target.partition(":")
        handler: Callable[[Any], Any] = getattr(importlib.import_module(module), function)
        return handler(arg)


HANDLED = ("record_main", "run_main", "snapshot_main", "record_job", "episode_job")
"""The methods a plugin may name a handler for (:attr:`TaskPlugin.handlers`)."""
REQUIRED = ("record_main", "run_main", "episode_job")
"""The methods every plugin writes or names a handler for: an installed plugin that does neither is an error."""


def _check_methods(ep: metadata.EntryPoint, plugin: TaskPlugin) -> None:
    """Raises ``TypeError`` naming the entry point when ``plugin`` names a handler for an unknown method, or
    neither writes nor names one for a required method."""
    unknown = sorted(set(plugin.handlers) - set(HANDLED))
    if unknown:
        raise TypeError(f"entry point {GROUP} {ep.name!r} = {ep.value!r}: handlers for unknown methods "
                        f"{', '.join(unknown)}; known: {', '.join(HANDLED)}")
    missing = [m for m in REQUIRED
               if getattr(type(plugin), m) is getattr(TaskPlugin, m) and m not in plugin.handlers]
    if missing:
        raise TypeError(f"entry point {GROUP} {ep.name!r} = {ep.value!r}: the plugin neither writes nor names a "
                        f"handler for {', '.join(missing)}")


def _entry_points() -> list[metadata.EntryPoint]:
    return list(metadata.entry_points(group=GROUP))


def plugins(entry_points: Iterable[metadata.EntryPoint] | None = None) -> dict[str, TaskPlugin]:
    """The installed task plugins by name (default: the ``wrc.tasks`` entry points of this environment)."""
    found: dict[str, TaskPlugin] = {}
    for ep in _entry_points() if entry_points is None else entry_points:
        if ep.name in found:
            continue
        obj = ep.load()
        plugin = obj() if isinstance(obj, type) else obj
        if not isinstance(plugin, TaskPlugin):
            raise TypeError(f"entry point {GROUP} {ep.name!r} = {ep.value!r} is not a TaskPlugin (subclass or "
                            "instance)")
        if plugin.name != ep.name:
            raise TypeError(f"entry point {GROUP} {ep.name!r} = {ep.value!r}: the plugin calls itself "
                            f"{plugin.name!r}; the two names must be the same")
        _check_methods(ep, plugin)
        found[ep.name] = plugin
    return dict(sorted(found.items()))


def plugin(name: str) -> TaskPlugin:
    """The installed plugin ``name``; raises ``ValueError`` naming the installed ones."""
    found = plugins()
    if name not in found:
        raise ValueError(unknown_name("task plugin", name, found, found))
    return found[name]


def task_path(name_or_path: str | Path, installed: Mapping[str, TaskPlugin] | None = None) -> Path:
    """The task file of a shipped task name (looked up in the task folder of every plugin of ``installed``, default
    :func:`plugins`) or a path; an unknown name raises :class:`TaskFileError` naming the task it was renamed to, or
    the close ones, and the known ones."""
    if is_path(name_or_path):
        return resolve(name_or_path, package="", what="task", error=TaskFileError)
    found = plugins() if installed is None else installed
    known: list[str] = []
    for p in found.values():
        if not p.task_package:
            continue
        names = shipped_names(p.task_package, p.task_folder, "{name}.yaml")
        if str(name_or_path) in names:
            return resolve(name_or_path, package=p.task_package, folder=p.task_folder, what="task",
                           error=TaskFileError)
        known += names
    raise TaskFileError(str(name_or_path), [Problem("", None, None, "", unknown_name(
        "task", str(name_or_path), sorted(set(known)), found) + " (or pass a path to a YAML)")])


def renamed_to(name: str, installed: Mapping[str, TaskPlugin]) -> str | None:
    """The installed task that was renamed from ``name`` (:attr:`TaskPlugin.renamed_from`), or None."""
    return next((p.name for p in installed.values() if name in p.renamed_from), None)


def unknown_name(what: str, name: str, known: Collection[str], installed: Mapping[str, TaskPlugin]) -> str:
    """The message for a ``what`` (task, task plugin) named ``name`` that is none of ``known``: the task's name when
    ``name`` is one it was renamed from, else the close matches; then the known names."""
    listed = ", ".join(known) or "none"
    renamed = renamed_to(name, installed)
    if renamed is not None:
        return f"no {what} {brief_repr(name)}: it is named {renamed!r} (installed: {listed})"
    return f"unknown {what} {brief_repr(name)}{did_you_mean(name, known, cutoff=NAME_CUTOFF)}; known: {listed}"


def _scene(path: Path) -> Any:
    data = load_mapping(path, TaskFileError, "the top level must be a mapping, got {found}")
    return data.get("scene")


def plugin_for(name_or_path: str | Path) -> TaskPlugin:
    """The plugin of a task file (its ``scene`` key), by shipped name or path; raises :class:`TaskFileError` naming
    the file, the line and the installed plugins."""
    found = plugins()
    path = task_path(name_or_path, found)
    data = load_mapping(path, TaskFileError, "the top level must be a mapping, got {found}")
    scene = data.get("scene")
    if not isinstance(scene, str) or scene not in found:
        line = line_of(data, "scene")
        if not isinstance(scene, str):
            got = "is missing" if "scene" not in data else f"is {brief_repr(scene)}"
            text = (f"key 'scene' {got}; expected the task plugin that builds this world, one of: "
                    f"{', '.join(found) or 'none'}")
        elif renamed_to(scene, found) is not None:
            text = (f"key 'scene' is {brief_repr(scene)}: that task is named {renamed_to(scene, found)!r}; installed: "
                    f"{', '.join(found)}")
        else:
            hint = did_you_mean(scene, found, cutoff=NAME_CUTOFF)
            text = (f"key 'scene' is {brief_repr(scene)}{hint}; expected the task plugin that builds this world, "
                    f"one of: {', '.join(found)}")
        raise TaskFileError(path, [Problem(path, line, None, "", text)])
    return found[scene]


def record_main(args: argparse.Namespace) -> int:
    """``wrc record``: the demonstration of the ``--task``'s plugin (``--fault`` only for a task whose experiments
    take faults: its ``TaskInfo.evaluation_keys`` has ``faults``)."""
    plugin = plugin_for(args.task)
    if getattr(args, "fault", None) and "faults" not in plugin.info(args.task).evaluation_keys:
        raise ValueError(f"--fault: task {plugin.name!r} injects no faults (its experiments take no 'faults' either)")
    return plugin.record_main(args)


def run_main(args: argparse.Namespace) -> int:
    """``wrc run``: an episode of the ``--task``'s plugin (its options checked by ``sim.commands``); ``--mcap``:
    the run log then converted to MCAP."""
    plugin = plugin_for(args.task)
    code = plugin.run_main(args)
    if getattr(args, "mcap", None):  # --mcap FILE: the run log as MCAP typed for ROS 2 (wrc export-run)
        from executive.mcap_export import export_mcap

        print(f"wrote {export_mcap(args.log, args.mcap).path}", file=sys.stderr)
    return code


def snapshot_main(args: argparse.Namespace) -> int:
    """``wrc snapshot``: the pictures of the ``--task``'s plugin."""
    return plugin_for(args.task).snapshot_main(args)


def tasks_main(args: argparse.Namespace) -> int:
    """``wrc tasks``: one block per installed task plugin."""
    for name, task in plugins().items():
        print(f"{name}: {task.description}")
        print(f"  task files: {', '.join(task.shipped_tasks()) or '(none shipped)'}")
        try:
            print(f"  shipped policy folder: {task.shipped('')}")
        except FileNotFoundError:
            print("  shipped policy folder: (none)")
    return 0
