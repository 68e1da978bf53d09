"""`Recent`: the answers of a pure function for its latest few distinct arguments, the least recently used forgotten
first. For a hot path whose arguments repeat (a robot at rest reporting the same joint state step after step): a
kept answer is the one computing it again would give, so what is kept changes the cost, never a result."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class Recent(Generic[K, V]):
    """At most ``size`` answers, each under the key of its arguments (``size`` 0: none kept).

    Args:
        size: How many distinct keys' answers are kept.
    """

    def __init__(self, size: int) -> None:
        if size < 0:
            raise ValueError(f"size must be >= 0, got {size}")
        self.size = size
        self._answers: OrderedDict[K, V] = OrderedDict()

    def get(self, key: K, compute: Callable[[], V]) -> V:
        """The answer kept for ``key``, else ``compute()``'s, kept."""
        answers = self._answers
        if key in answers:
            answers.move_to_end(key)
            return answers[key]
        found = compute()
        if self.size:
            answers[key] = found
            while len(answers) > self.size:
                answers.popitem(last=False)
        return found

    def clear(self) -> None:
        """Forget every answer."""
        self._answers.clear()

    def __len__(self) -> int:
        return len(self._answers)
