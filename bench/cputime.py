"""The CPU time of a function's calls, for the benchmarks that split an episode's CPU time into its parts."""

from __future__ import annotations

import importlib
import time
from collections import Counter
from collections.abc import Callable
from typing import Any


def timed(fn: Callable[..., Any], totals: dict[str, float], key: str) -> Callable[..., Any]:
    """``fn`` adding the CPU seconds of its calls to ``totals[key]``."""
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[key] += time.process_time() - start
    return wrapper


class Sections:
    """Exclusive CPU seconds per named section of a program: methods are wrapped (:meth:`wrap_method`) so that each
    call adds its process CPU time, less that of the wrapped calls nested in it, to its section. What is computed is
    unchanged; each call costs two clock reads more."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self.calls: Counter[str] = Counter()
        self.missing: list[str] = []
        self._stack: list[list[float]] = []

    def wrap(self, fn: Callable[..., Any], section: str) -> Callable[..., Any]:
        """``fn`` charging its calls' exclusive CPU time to ``section``."""
        totals, calls, stack, clock = self.totals, self.calls, self._stack, time.process_time
        totals.setdefault(section, 0.0)

        def wrapper(*args: Any, **kwargs: Any) -> Any:
            frame = [clock(), 0.0]
            stack.append(frame)
            try:
                return fn(*args, **kwargs)
            finally:
                elapsed = clock() - frame[0]
                stack.pop()
                totals[section] += elapsed - frame[1]
                calls[section] += 1
                if stack:
                    stack[-1][1] += elapsed
        wrapper.__wrapped__ = fn  # type: ignore[attr-defined]
        return wrapper

    def wrap_method(self, target: str, section: str) -> bool:
        """Wrap ``module:Class.method`` (the attribute as the class resolves it) into ``section``; False, and noted
        in :attr:`missing`, when the code at hand has no such method."""
        module_name, _, attr = target.partition(":")
        class_name, _, method = attr.partition(".")
        try:
            cls = getattr(importlib.import_module(module_name), class_name)
            fn = getattr(cls, method)
        except (ImportError, AttributeError):
            self.missing.append(target)
            return False
        setattr(cls, method, self.wrap(fn, section))
        return True
