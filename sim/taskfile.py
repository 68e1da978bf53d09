"""The reader of task files, for every task: :class:`TaskError` (every problem at its ``FILE:LINE``),
:class:`Reader` (typed getters of dotted keys that note each bad or missing key and read on), so a task's loader
reports every problem of its file in one pass, :class:`TaskFile` (the keys every task file has: its name, rates,
timeout and contact tolerance) and :func:`read_task` (a task file found, loaded, its ``scene`` checked and its
:class:`TaskFile` keys read).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from executive.datafiles import resolve
from executive.problems import FileProblems, Problems, brief_repr, unknown_key
from executive.yamlfile import line_of, load_mapping


class TaskError(FileProblems):
    """A task file that is missing, unreadable, or has missing, unknown or bad keys: every problem once, as
    ``FILE:LINE: key '...' ...``."""

    what = "task"


MISSING = object()
"""What :meth:`Reader.get` returns for a key that is not there (noted as a problem)."""


class Reader:
    """Reads the dotted keys of one loaded YAML file; every bad or missing key is a problem at its line, and the
    reading goes on (a placeholder stands in), so one pass reports every problem of the file. It remembers every
    key asked for: :meth:`raise_if_any` reports each key of the file that no getter read (and :meth:`taken` did
    not name) as unknown, with the close known names, before it raises."""

    def __init__(self, data: Mapping[str, Any], problems: Problems) -> None:
        self.data = data
        self.problems = problems
        self._read: set[tuple[str, ...]] = set()
        self._said: set[tuple[str, ...]] = set()

    def taken(self, *keys: str) -> None:
        """Mark dotted keys the loader reads without a getter (their values whole) as known."""
        self._read.update(tuple(key.split(".")) for key in keys)

    def unknown(self) -> None:
        """Note every key of the file that was not read: in a mapping the loader read key by key, a key that is
        not one of the keys it asked for there (a value read whole is not looked into)."""
        prefixes = {path[:n] for path in self._read for n in range(len(path) + 1)}
        stack: list[tuple[Any, tuple[str, ...]]] = [(self.data, ())]
        while stack:
            node, path = stack.pop()
            if not isinstance(node, Mapping):
                continue
            known = sorted({p[len(path)] for p in prefixes if len(p) > len(path) and p[:len(path)] == path})
            for key, value in node.items():
                inner = (*path, str(key))
                if inner in self._read or inner in self._said:
                    continue
                if inner in prefixes:
                    stack.append((value, inner))
                    continue
                where = ".".join(path)
                self.problems.note(line_of(node, key), unknown_key(key, known, f"in '{where}'" if where else ""))

    def raise_if_any(self, error: type[FileProblems]) -> None:
        """Note the unknown keys (:meth:`unknown`), then raise ``error`` listing every problem in the file's order,
        if there are any."""
        self.unknown()
        self.problems.raise_if_any(error, in_line_order=True)

    def problem(self, key: str, text: str) -> None:
        """``FILE:LINE: key 'KEY' TEXT``; a key said wrong so is not said unknown too."""
        self._said.add(tuple(key.split(".")))
        self.problems.note(self.line(key), f"key '{key}' {text}")

    def line(self, key: str) -> int:
        """The line of ``key`` (dotted; ``[i]`` indexes a list), or of the deepest part of it that exists."""
        node: Any = self.data
        line = line_of(node) or 1
        for part in key.replace("[", ".[").split("."):
            if re.fullmatch(r"\[\d+\]", part) and isinstance(node, list):
                index = int(part[1:-1])
                if index >= len(node):
                    break
                line, node = line_of(node, index), node[index]
            elif isinstance(node, Mapping) and part in node:
                line, node = line_of(node, part), node[part]
            else:
                break
        return line

    def get(self, key: str) -> Any:
        """The value of a dotted key, or ``MISSING`` (a problem) when a part of it is not there."""
        self.taken(key)
        node: Any = self.data
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                self.problems.note(self.line(key), f"missing key '{key}'")
                return MISSING
            node = node[part]
        return node

    def number(self, key: str, *, positive: bool = False, low: float | None = None) -> float:
        value = self.get(key)
        if value is MISSING:
            return 0.0
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.problem(key, f"must be a number, got {brief_repr(value)}")
        elif positive and value <= 0:
            self.problem(key, f"must be > 0, got {brief_repr(value)}")
        elif low is not None and value < low:
            self.problem(key, f"must be >= {low}, got {brief_repr(value)}")
        else:
            return float(value)
        return 0.0

    def vector(self, key: str, n: int, value: Any = MISSING) -> tuple[float, ...]:
        if value is MISSING:
            value = self.get(key)
            if value is MISSING:
                return (0.0,) * n
        if (not isinstance(value, list) or len(value) != n
                or not all(is_number(v) for v in value)):
            self.problem(key, f"must be a list of {n} numbers, got {brief_repr(value)}")
            return (0.0,) * n
        return tuple(float(v) for v in value)

    def range(self, key: str, *, degrees: bool = False) -> tuple[float, float]:
        """A ``[lo, hi]`` pair with lo <= hi (converted from degrees to rad when ``degrees``)."""
        lo, hi = self.vector(key, 2)
        if lo > hi:
            self.problem(key, f"needs lo <= hi, got {[lo, hi]}")
        return (math.radians(lo), math.radians(hi)) if degrees else (lo, hi)

    def string(self, key: str, choices: tuple[str, ...] | None = None) -> str:
        value = self.get(key)
        if value is MISSING:
            return ""
        if not isinstance(value, str) or not value:
            self.problem(key, f"must be a non-empty string, got {brief_repr(value)}")
        elif choices is not None and value not in choices:
            self.problem(key, f"must be one of {', '.join(choices)}, got {brief_repr(value)}")
        else:
            return value
        return ""

    def mapping(self, key: str, expected: str) -> Mapping[Any, Any]:
        value = self.get(key)
        if value is not MISSING and not isinstance(value, Mapping):
            self.problem(key, f"must be a mapping of {expected}")
        return value if isinstance(value, Mapping) else {}


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class TaskFile:
    """The keys every task file has; a task's loaded file is a subclass of it with the task's own keys. Rates in
    Hz, times in s, lengths in m."""

    path: Path
    name: str
    physics_hz: float
    solver_iterations: int
    record_hz: float
    tick_hz: float
    timeout: float
    contact_tolerance: float


def read_task(name_or_path: str | Path, scene: str, *, package: str, folder: str = "",
              error: type[FileProblems] = TaskError) -> tuple[Reader, dict[str, Any]]:
    """Find a task file by shipped name (in ``package``'s ``folder``) or path, load it, check that its ``scene`` is
    ``scene`` and read the :class:`TaskFile` keys (``name``, ``rates.physics_hz``, ``rates.solver_iterations``,
    ``rates.record_hz``, ``rates.tick_hz``, ``timeout``, ``contact_tolerance``). Returns the reader, to read the
    task's own keys, and the :class:`TaskFile` fields as keyword arguments; the loader raises ``error`` with the
    reader's problems, its unknown keys among them, once it has read every key (``reader.raise_if_any(error)``)."""
    path = resolve(name_or_path, package=package, folder=folder, what="task", error=error)
    data = load_mapping(path, error, "the top level must be a mapping, got {found}")
    r = Reader(data, Problems(path))
    if r.string("scene") not in ("", scene):
        r.problem("scene", f"must be {scene!r} for this loader, got {brief_repr(data.get('scene'))}")
    return r, {"path": path, "name": r.string("name"), "physics_hz": r.number("rates.physics_hz", positive=True),
               "solver_iterations": int(r.number("rates.solver_iterations", positive=True)),
               "record_hz": r.number("rates.record_hz", positive=True),
               "tick_hz": r.number("rates.tick_hz", positive=True), "timeout": r.number("timeout", positive=True),
               "contact_tolerance": r.number("contact_tolerance", positive=True)}
