"""The one run loop (executive.runtime.run_lockstep): per tick, every runtime's tree, then per control cycle every
runtime's skill and the world once; it stops when the world's episode ends, even within a tick, or at max_time."""

from __future__ import annotations

from typing import cast

import pytest

from executive.runtime import Runtime, run_lockstep


class Clock:
    def __init__(self, period: float, end_after: int) -> None:
        self.t, self.period, self.steps, self.end_after = 0.0, period, 0, end_after
        self.calls: list[str] = []

    def step(self) -> None:
        self.steps += 1
        self.t = self.steps * self.period
        self.calls.append("world")

    def finished(self) -> bool:
        return self.steps >= self.end_after


class FakeRuntime:
    """What the loop uses of a runtime: its control cycles per tick, its tick, its skill driver's step."""

    def __init__(self, name: str, clock: Clock, steps_per_tick: int = 2) -> None:
        self.name, self.clock, self.steps_per_tick = name, clock, steps_per_tick
        self.driver = self

    def tick(self) -> None:
        self.clock.calls.append(f"tick {self.name}")

    def step(self) -> None:
        self.clock.calls.append(f"skill {self.name}")


def run(names: list[str], end_after: int, max_time: float | None = None) -> list[str]:
    clock = Clock(0.5, end_after)
    runtimes = [cast(Runtime, FakeRuntime(n, clock)) for n in names]
    run_lockstep(runtimes, step=clock.step, finished=clock.finished, clock=lambda: clock.t, max_time=max_time)
    return clock.calls


@pytest.mark.parametrize(("names", "end_after", "max_time", "expected"), [
    # one robot, the episode ends after 4 control cycles: two ticks of two cycles
    (["a"], 4, None, ["tick a", "skill a", "world", "skill a", "world"] * 2),
    # it ends within the second tick: the rest of that tick's cycles are not stepped
    (["a"], 3, None, ["tick a", "skill a", "world", "skill a", "world", "tick a", "skill a", "world"]),
    # two robots: both trees, then both skills and the world once per cycle
    (["a", "b"], 2, None, ["tick a", "tick b", "skill a", "skill b", "world", "skill a", "skill b", "world"]),
    # max_time 1.0 s (two cycles of 0.5 s): one tick
    (["a"], 100, 1.0, ["tick a", "skill a", "world", "skill a", "world"]),
], ids=["one-robot", "ends-within-a-tick", "two-robots", "max-time"])
def test_the_loop(names: list[str], end_after: int, max_time: float | None, expected: list[str]) -> None:
    assert run(names, end_after, max_time) == expected


def test_a_finished_world_is_not_ticked() -> None:
    assert run(["a"], 0) == []

