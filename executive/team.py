"""Several robots in one world, each running its own compiled policy: one :class:`~executive.runtime.Runtime` per
robot, ticked together, their skills stepped together, the world stepped once per control cycle.

To each robot the others are other agents: each runtime perceives, decides and acts on its own, exactly as a single
robot's does; nothing here knows what the robots are. One run log holds every robot's records, each tagged with
its ``agent`` (:class:`AgentLog`), and one ``outcome``::

    log = RunLogWriter("run.jsonl", task=..., agents=["ugv", "arm"], tick_hz=30)
    team = Team({"ugv": Runtime(ugv_policy, ugv_world, log=AgentLog(log, "ugv")),
                 "arm": Runtime(arm_policy, arm_world, log=AgentLog(log, "arm"))},
                step=world.step, finished=lambda: world.finished, clock=lambda: world.time, log=log)
    results = team.run()            # {"ugv": RunResult, "arm": RunResult}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from executive.runtime import RunLogWriter, RunResult, Runtime, run_lockstep


class AgentLog(RunLogWriter):
    """One robot's view of a shared run log: its records carry ``agent``; closing it leaves the shared log open."""

    def __init__(self, shared: RunLogWriter, agent: str) -> None:  # noqa: D107 - writes no header of its own
        self.shared = shared
        self.agent = agent

    @property
    def active(self) -> bool:
        return self.shared.active

    def write(self, record: Mapping[str, Any]) -> None:
        self.shared.write({**record, "agent": self.agent})

    def close(self) -> None:
        """Nothing: the team closes the shared log."""


class Team:
    """Runs several robots' runtimes in one world.

    Args:
        runtimes: Agent id -> its runtime (all at one tick rate and control period).
        step: Advances the shared world one control cycle.
        finished: Whether the world's episode has ended.
        clock: The world's time (s).
        log: The shared run log (its one ``outcome`` record is the world's, from the first runtime).
    """

    def __init__(self, runtimes: Mapping[str, Runtime], *, step: Callable[[], None], finished: Callable[[], bool],
                 clock: Callable[[], float], log: RunLogWriter | None = None) -> None:
        if not runtimes:
            raise ValueError("a team needs at least one robot's runtime")
        rates = {name: rt.steps_per_tick for name, rt in runtimes.items()}
        if len(set(rates.values())) != 1:
            raise ValueError(f"the robots' runtimes must tick together; control cycles per tick: {rates}")
        self.runtimes = dict(runtimes)
        self.steps_per_tick = next(iter(rates.values()))
        self._step = step
        self._finished = finished
        self._clock = clock
        self.log = log

    def run(self, max_time: float | None = None) -> dict[str, RunResult]:
        """Tick every robot's tree, then step every robot's skill and the world, until the episode ends (or
        ``max_time`` simulated seconds): the one run loop, :func:`~executive.runtime.run_lockstep`, of every
        robot's runtime; then one ``outcome`` record, the world's."""
        try:
            run_lockstep(list(self.runtimes.values()), step=self._step, finished=self._finished, clock=self._clock,
                         max_time=max_time)
            results = {name: rt.finish(log_outcome=False) for name, rt in self.runtimes.items()}
            if self.log is not None:
                outcome = next(iter(results.values())).outcome
                self.log.write({"kind": "outcome", "t": round(self._clock(), 4), **outcome})
            return results
        finally:
            if self.log is not None:
                self.log.close()
