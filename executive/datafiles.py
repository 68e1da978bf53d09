"""Data that ships inside a package and may be named or given as a path: the one lookup all loaders use.

A robot model, a task, a worker strategy ... is either a *shipped name* (``"panel_installation"``, found as package
data, e.g. ``sim/panel_installation/panel_installation.yaml``) or a *path* to a file of the user's. :func:`resolve`
tells them apart by one rule and fails naming what was looked for and every shipped name::

    resolve("panel_installation", package="sim.panel_installation", what="task", error=TaskError)
    # -> .../sim/panel_installation/panel_installation.yaml
    resolve("r2d2", package="robot_models", pattern="{name}/robot.yaml", what="robot model", error=RobotModelError)
    # RobotModelError: unknown robot model 'r2d2'; known: mobile_manipulator (or pass a path to a YAML)

A policy's defaults are found by one rule too (:func:`policy_default`), used by ``wrc run``, ``viz``, ``export`` and
``decide``: a policy's ``guards.yaml`` and ``perception.yaml`` are the ones beside the policy file, else those of
the folder shipped for the policy's task (:func:`shipped_folder`: the ``policies`` package's, or one a task from
outside registers, :func:`policy_folders`)::

    policy_default("out/policy.yaml", "panel_installation", "guards.yaml")
    # -> out/guards.yaml if there is one, else .../policies/panel_installation/guards.yaml
"""

from __future__ import annotations

import importlib.resources
import os
from importlib.abc import Traversable
from pathlib import Path

from executive.problems import FileProblems, Problem, did_you_mean, is_file, short

SUFFIXES = (".yaml", ".yml")
"""Endings that make a name a path."""


def shipped_names(package: str, folder: str = "", pattern: str = "{name}.yaml") -> list[str]:
    """The names shipped in ``package``/``folder`` (the ``NAME`` of every file matching ``pattern``), sorted."""
    root = _root(package, folder)
    suffix = pattern.format(name="") if pattern.startswith("{name}.") else ""
    names = set()
    for entry in root.iterdir():
        if entry.name.startswith(("_", ".")):
            continue
        name = entry.name[:-len(suffix)] if suffix and entry.name.endswith(suffix) else entry.name
        if _exists(root.joinpath(pattern.format(name=name))):
            names.add(name)
    return sorted(names)


def is_path(name_or_path: str | os.PathLike[str]) -> bool:
    """Whether a value names a file of the user's rather than shipped data: a YAML file name (``*.yaml``,
    ``*.yml``) or anything with a directory separator."""
    text = os.fspath(name_or_path)
    return text.endswith(SUFFIXES) or os.sep in text or "/" in text


def _exists(entry: Traversable) -> bool:
    try:
        return entry.is_file()
    except (OSError, ValueError):  # a name the system refuses (too long, a NUL byte)
        return False


def _root(package: str, folder: str) -> Traversable:
    root = importlib.resources.files(package)
    return root.joinpath(folder) if folder else root


def resolve(name_or_path: str | os.PathLike[str], *, package: str, folder: str = "", pattern: str = "{name}.yaml",
            what: str, error: type[FileProblems]) -> Path:
    """The absolute path of shipped data ``package/folder/pattern`` (``pattern`` with ``{name}``) or of a user's
    file (see :func:`is_path`); raises ``error`` saying what is missing and listing the shipped names."""
    if is_path(name_or_path):
        path = Path(os.path.expanduser(name_or_path))
        if not is_file(path):
            raise error(str(path), [Problem("", None, None, "", f"{what} file {short(str(path), 200)} does not exist")])
        return path.resolve()
    name = os.fspath(name_or_path)
    candidate = _root(package, folder).joinpath(pattern.format(name=name))
    if not name or name.startswith(".") or not _exists(candidate):
        names = shipped_names(package, folder, pattern)
        raise error(name, [Problem("", None, None, "", f"unknown {what} {short(repr(name))}{did_you_mean(name, names)}; "
                                   f"known: {', '.join(names)} (or pass a path to a YAML)")])
    return Path(str(candidate)).resolve()


# ------------------------------------------------------------------------------------------------ policies

POLICIES = "policies"
"""The package of shipped policies: a folder each, holding ``policy.yaml`` and the ``guards.yaml`` and
``perception.yaml`` that go with it."""
POLICY_FILE = "{name}/policy.yaml"


def shipped_policies() -> list[str]:
    """The folders of the ``policies`` package that ship a ``policy.yaml``, sorted."""
    return shipped_names(POLICIES, pattern=POLICY_FILE)


def shipped_policy() -> Path:
    """The default policy: the ``policy.yaml`` of the one folder of the ``policies`` package that ships one; raises
    ``FileNotFoundError`` when there is none, or several (a policy must then be given)."""
    names = shipped_policies()
    if len(names) != 1:
        found = f"several ({', '.join(names)})" if names else "none"
        raise FileNotFoundError(f"no default policy: the {POLICIES} package ships {found}; give a policy file "
                                "(wrc learn RECORDING -o POLICY)")
    return Path(str(_root(POLICIES, "").joinpath(POLICY_FILE.format(name=names[0]))))


def _tasks_of(folder: str) -> frozenset[str]:
    """The tasks of the models in a shipped folder's ``policy.yaml``."""
    from executive.yamlfile import load_yaml  # noqa: PLC0415 - read only when a task's folder is looked for

    path = _root(POLICIES, "").joinpath(POLICY_FILE.format(name=folder))
    data = load_yaml(str(path))
    models = data.get("models") if isinstance(data, dict) else None
    if not isinstance(models, list):
        return frozenset()
    return frozenset(m["task"] for m in models if isinstance(m, dict) and isinstance(m.get("task"), str))


def shipped_folder(task: str) -> str | None:
    """The name of the folder shipped for ``task`` (:func:`policy_folders`): the one named ``task``, else the
    ``policies`` package's folder whose ``policy.yaml`` was learned for that task (its models' ``task``); None when
    no folder is."""
    if task in policy_folders():
        return task
    return next((name for name in shipped_policies() if task in _tasks_of(name)), None)


def policy_default(policy: str | os.PathLike[str] | None, task: str, filename: str) -> Path | None:
    """The default ``filename`` (``guards.yaml``, ``perception.yaml``) of a policy, by the one rule every command
    follows: the file beside the policy file, else the one in the folder shipped for the policy's task
    (:func:`shipped_folder`); None when neither exists. ``policy=None`` is the default policy
    (:func:`shipped_policy`)."""
    beside = (Path(policy) if policy is not None else shipped_policy()).with_name(filename)
    if is_file(beside):
        return beside
    folder = shipped_folder(task)
    if folder is None:
        return None
    candidate = policy_folders()[folder].joinpath(filename)
    return Path(str(candidate)) if _exists(candidate) else None


# ------------------------------------------------------------------------------------------------ a task's folder

POLICY_GROUP = "wrc.policies"
"""The entry-point group through which a task installed from outside names its policy folder: the entry point's
name is the task's, its value ``package:folder`` (``box_handover = "box_handover:policy"``). The folder is read as
package data; nothing is imported. The ``policies`` package's own folders need no entry point."""

SIDE_FILES = frozenset({"guards.yaml", "perception.yaml"})
"""The files of a policy folder that go with its policies and are not policies themselves."""


class TaskPolicyError(LookupError):
    """A ``--task`` that names no policy folder, or names one whose policy is ambiguous or missing."""


def policy_folders() -> dict[str, Traversable]:
    """Every task's shipped policy folder by the task's name: the folders of the ``policies`` package, and those
    registered under :data:`POLICY_GROUP` (which may not shadow one of the package's)."""
    import importlib.metadata  # noqa: PLC0415 - read only when a task's folder is looked for

    root = _root(POLICIES, "")
    folders: dict[str, Traversable] = {
        entry.name: entry for entry in root.iterdir()
        if entry.is_dir() and not entry.name.startswith(("_", ".")) and _policy_files(entry)}
    for point in importlib.metadata.entry_points(group=POLICY_GROUP):
        package, _, folder = point.value.partition(":")
        if point.name not in folders:
            folders[point.name] = _root(package.strip(), folder.strip())
    return dict(sorted(folders.items()))


def _policy_files(folder: Traversable) -> dict[str, Traversable]:
    """A folder's policy files by their stem: every YAML file but the side files."""
    return {entry.name[:-len(".yaml")]: entry for entry in folder.iterdir()
            if entry.name.endswith(".yaml") and entry.name not in SIDE_FILES and _exists(entry)}


def _task_folder(task: str) -> Traversable:
    folders = policy_folders()
    if task not in folders:
        import difflib  # noqa: PLC0415 - only for the error

        close = difflib.get_close_matches(task, list(folders), n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise TaskPolicyError(f"--task {short(repr(task))}: no policy folder is shipped for that task{hint} "
                              f"(tasks with one: {', '.join(folders) or 'none'})")
    return folders[task]


def task_policy(task: str, agent: str | None = None) -> Path:
    """The policy file shipped for ``task``: its folder's ``policy.yaml``, or, in the folder of a team (one file per
    robot: ``arm.yaml``, ``ugv.yaml``), the file of ``agent``; raises :class:`TaskPolicyError` naming the task, the
    agent and what is shipped."""
    files = _policy_files(_task_folder(task))
    if agent is not None:
        if agent not in files:
            raise TaskPolicyError(f"--agent {short(repr(agent))}: task {task!r} ships no policy for that robot "
                                  f"(it ships: {', '.join(sorted(files))})")
        return Path(str(files[agent]))
    if "policy" in files:
        return Path(str(files["policy"]))
    if len(files) == 1:
        return Path(str(next(iter(files.values()))))
    raise TaskPolicyError(f"--task {task!r} ships one policy per robot ({', '.join(sorted(files)) or 'none'}); "
                          "choose one with --agent NAME")


def task_file(task: str, filename: str) -> Path | None:
    """A file of the folder shipped for ``task`` (``guards.yaml``, ``perception.yaml``, ``demonstration.jsonl``),
    None when the folder has none; raises :class:`TaskPolicyError` when no folder is shipped for ``task``."""
    entry = _task_folder(task).joinpath(filename)
    return Path(str(entry)) if _exists(entry) else None
