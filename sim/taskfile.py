"""The reader of task files, for every task: :class:`TaskError` (every problem at its ``FILE:LINE``) and
:class:`Reader` (typed getters of dotted keys that note each bad or missing key and read on), so a task's loader
reports every problem of its file in one pass.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from executive.problems import FileProblems, Problems, brief_repr
from executive.yamlfile import line_of


class TaskError(FileProblems):
    """A task file that is missing, unreadable, or has missing or bad keys: the message says the first problem,
    then lists every problem as ``FILE:LINE: key '...' ...``."""

    what = "task"
    lead_with_first = True


MISSING = object()
"""What :meth:`Reader.get` returns for a key that is not there (noted as a problem)."""


class Reader:
    """Reads the dotted keys of one loaded YAML file; every bad or missing key is a problem at its line, and the
    reading goes on (a placeholder stands in), so one pass reports every problem of the file."""

    def __init__(self, data: Mapping[str, Any], problems: Problems) -> None:
        self.data = data
        self.problems = problems

    def problem(self, key: str, text: str) -> None:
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
