"""Data that ships inside a package and may be named or given as a path: the one lookup all loaders use.

A robot model, a task, a worker strategy ... is either a *shipped name* (``"panels"``, found as package data, e.g.
``sim/tasks/panels.yaml``) or a *path* to a file of the user's. :func:`resolve` tells them apart by one rule and
fails naming what was looked for and every shipped name::

    resolve("panels", package="sim", folder="tasks", what="task", error=TaskError)
    # -> .../sim/tasks/panels.yaml
    resolve("r2d2", package="robot_models", pattern="{name}/robot.yaml", what="robot model", error=RobotModelError)
    # RobotModelError: unknown robot model 'r2d2'; known: mobile_manipulator (or pass a path to a YAML)
"""

from __future__ import annotations

import importlib.resources
import os
from importlib.abc import Traversable
from pathlib import Path

from executive.problems import FileProblems, is_file, short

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
            raise error(str(path), [f"{what} file {short(str(path), 200)} does not exist"])
        return path.resolve()
    name = os.fspath(name_or_path)
    candidate = _root(package, folder).joinpath(pattern.format(name=name))
    if not name or name.startswith(".") or not _exists(candidate):
        known = ", ".join(shipped_names(package, folder, pattern))
        raise error(name, [f"unknown {what} {short(repr(name))}; known: {known} (or pass a path to a YAML)"])
    return Path(str(candidate)).resolve()
