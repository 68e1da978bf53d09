"""`TaskWorld`: what every task's simulated world shares — one physics client, closed with the world (also as a
context manager), the entities, relation kinds and monitored variables its recordings and run logs declare, the
episode's clock, its ground truth and monitored variables (cached per physics step), and its end: the first
failure, or success followed by :attr:`TaskWorld.SETTLE` seconds, or the task's timeout."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, TypeVar

from executive.world import Entity, SemanticGraph
from sim.outcome import Outcome
from sim.physics import Physics

W = TypeVar("W", bound="TaskWorld")


class TaskWorld:
    """The base of a task's world. A subclass sets :attr:`physics` and :attr:`task` (whose ``timeout`` is the
    episode's time budget, s) when it is built, and its tables as the class attributes :attr:`ENTITIES`,
    :attr:`RELATION_KINDS` and :attr:`VARIABLES`. Its monitor sets :attr:`_done_at` when the task is complete, and
    a failure is reported with :meth:`fail`. It gives its semantics as :meth:`_relations` and its monitored
    variables as :meth:`_measure`, counting its physics steps in :attr:`_steps`."""

    physics: Physics
    task: Any
    ENTITIES: ClassVar[tuple[Entity, ...]] = ()
    """The world's entities (agents, movable and static objects)."""
    RELATION_KINDS: ClassVar[Mapping[str, str]] = {}
    """Relation type -> ``spatial`` | ``kinematic``."""
    VARIABLES: ClassVar[Mapping[str, str]] = {}
    """Monitored variable -> unit."""
    SETTLE: ClassVar[float] = 0.5
    """s: how long the world runs on once the task is complete before it is finished."""
    _t0: float = 0.0
    """The physics time the episode started at (a world that restores its physics for a new episode resets it)."""
    _failure: Any = None
    """The episode's first failure (an outcome), None while nothing failed."""
    _done_at: float | None = None
    """The episode time the task was complete at, None while it is not."""
    _steps: int = 0
    """Physics steps since the episode started (the key of the caches of :meth:`ground_truth` and
    :meth:`variables`; a world counts its steps and resets the count, and the caches, for a new episode)."""
    _graph: tuple[int, SemanticGraph] | None = None
    _vars: tuple[int, dict[str, float]] | None = None

    @property
    def relation_kinds(self) -> dict[str, str]:
        """Relation type -> ``spatial`` | ``kinematic``."""
        return dict(self.RELATION_KINDS)

    @property
    def variables_units(self) -> dict[str, str]:
        """Monitored variable -> unit."""
        return dict(self.VARIABLES)

    @property
    def entities(self) -> list[Entity]:
        """The world's entities (for a recording header and the vocabulary)."""
        return list(self.ENTITIES)

    @property
    def time(self) -> float:
        """Seconds of simulated time since the episode started."""
        return self.physics.time - self._t0

    @property
    def finished(self) -> bool:
        """Whether the episode is over: a failure, :attr:`SETTLE` s after the task was complete, or the timeout."""
        if self._failure is not None:
            return True
        if self._done_at is not None and self.time >= self._done_at + self.SETTLE:
            return True
        return self.time >= self.task.timeout

    def fail(self, reason: str, **details: Any) -> None:
        """A controller or the monitor reports a failure (the first one wins)."""
        if self._failure is None:
            self._failure = self._failure_outcome(reason, details)

    def _failure_outcome(self, reason: str, details: dict[str, Any]) -> Any:
        """The outcome of a failure reported now (a task whose outcome says more overrides it)."""
        return Outcome(False, reason, self.time, details)

    def ground_truth(self) -> SemanticGraph:
        """The true relations now (:meth:`_relations`, cached per physics step)."""
        if self._graph is None or self._graph[0] != self._steps:
            self._graph = (self._steps, SemanticGraph.of(self._relations(), [e.id for e in self.ENTITIES]))
        return self._graph[1]

    def _relations(self) -> set[tuple[str, str, str]]:
        """The true relations now, from the physics (a subclass's semantics)."""
        raise NotImplementedError(f"{type(self).__name__} gives no _relations(): a TaskWorld's semantics")

    def variables(self) -> dict[str, float]:
        """The monitored variables now (:meth:`_measure`, cached per physics step)."""
        if self._vars is None or self._vars[0] != self._steps:
            self._vars = (self._steps, self._measure())
        return self._vars[1]

    def _measure(self) -> dict[str, float]:
        """The monitored variables now, from the physics (a subclass's measures)."""
        raise NotImplementedError(f"{type(self).__name__} gives no _measure(): a TaskWorld's monitored variables")

    def close(self) -> None:
        """Disconnect the physics client."""
        self.physics.close()

    def __enter__(self: W) -> W:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
