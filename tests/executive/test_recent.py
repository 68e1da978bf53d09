"""executive.recent.Recent: answers kept for the latest distinct keys, the least recently used forgotten first."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from executive.recent import Recent


class Upper:
    """``upper(key)``: a computation of ``key.upper()`` that notes each time it runs."""

    def __init__(self) -> None:
        self.calls: list[str] = []

    def __call__(self, key: str) -> Callable[[], str]:
        def compute() -> str:
            self.calls.append(key)
            return key.upper()
        return compute


@pytest.mark.parametrize(("size", "keys", "computed"), [
    (2, ["a", "a", "b", "a"], ["a", "b"]),                 # asked again: kept
    (2, ["a", "b", "c", "a"], ["a", "b", "c", "a"]),       # a third key forgets the oldest
    (2, ["a", "b", "a", "c", "a", "b"], ["a", "b", "c", "b"]),  # used again, a is kept over b
    (0, ["a", "a"], ["a", "a"]),                           # size 0: nothing kept
])
def test_answers_are_computed_once_among_the_latest(size: int, keys: list[str], computed: list[str]) -> None:
    upper = Upper()
    recent: Recent[str, str] = Recent(size)
    assert [recent.get(k, upper(k)) for k in keys] == [k.upper() for k in keys]
    assert upper.calls == computed
    assert len(recent) == min(size, len(set(keys)))


def test_clear_forgets_and_a_smaller_size_keeps_what_is_there() -> None:
    upper = Upper()
    recent: Recent[str, str] = Recent(4)
    recent.get("a", upper("a"))
    recent.size = 0
    assert recent.get("a", upper("a")) == "A" and upper.calls == ["a"]
    recent.clear()
    assert len(recent) == 0 and recent.get("a", upper("a")) == "A" and upper.calls == ["a", "a"]


def test_a_negative_size_is_refused() -> None:
    with pytest.raises(ValueError, match="size must be >= 0, got -1"):
        Recent(-1)
