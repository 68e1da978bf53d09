"""Flicker smoothing at run time: an observed relation counts as appeared or gone once it has stayed so for a
window of time, as learning smoothed the demonstrations (``executive.learning.smooth_flicker``, the same window).

Perception misses relations and reports false contacts now and then (a camera render at a time). Learned states
were built from smoothed demonstrations, so matching raw observations against them compares two different things:
one missed contact refutes the true state, one false contact makes another match, and the decision flips. With the
same window as learning, a relation enters the smoothed observation once it has been observed continuously for
``window`` seconds and leaves it once it has been unobserved for as long; every real change arrives ``window`` late,
which the demonstrations' own smoothing had too. An entity takes part in the smoothed observation while one of its
smoothed relations does, or while it is in view.

Smoothing debounces a *known* relation. The relations of an entity that was not in the smoothed view (it was out of
the camera's field of view, or this is the first render) were unknown, not absent: they enter at once when it comes
into view. Debouncing them would show, for a window, an entity in view with none of its relations (the worker
walking back into view, floating above the floor), which no learned state explains.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from executive.debounce import Debounce
from executive.observation import Observation
from executive.world import Category, Relation, SemanticGraph


@dataclass
class RelationSmoother:
    """Smooths a stream of observations (one instance per run; ``reset`` between runs)."""

    window: float
    _stable: set[Relation] = field(default_factory=set)
    _since: dict[Relation, Debounce] = field(default_factory=dict)
    """Relation -> how long its raw value has differed from its smoothed one (without interruption)."""
    _types: dict[str, str] = field(default_factory=dict)
    _categories: dict[str, Category] = field(default_factory=dict)
    _view: set[str] = field(default_factory=set)
    """The entities of the last smoothed observation: their relations are known."""

    def reset(self) -> None:
        self._stable.clear()
        self._since.clear()
        self._view.clear()

    def __call__(self, obs: Observation) -> Observation:
        if self.window <= 0:
            return obs
        self._types.update(obs.types)
        self._categories.update(obs.categories)
        raw = obs.graph.relations
        t = obs.t
        for r in raw - self._stable:
            if r[1] not in self._view or r[2] not in self._view:  # unknown until now: not a change to debounce
                self._stable.add(r)
                self._since.pop(r, None)
        for r in raw ^ self._stable:
            differs = self._since.get(r)
            if differs is None:
                differs = self._since[r] = Debounce()
            if differs.update(True, t, seconds=self.window - 1e-9):
                if r in raw:
                    self._stable.add(r)
                else:
                    self._stable.discard(r)
                del self._since[r]
        for r in [r for r in self._since if (r in raw) == (r in self._stable)]:
            del self._since[r]  # back to its smoothed value: the change was flicker
        if self._stable == raw:
            self._view = set(obs.graph.entities)
            return obs
        view = set(obs.graph.entities) | {e for _, a, b in self._stable for e in (a, b)}
        self._view = view
        return Observation(t, SemanticGraph.of(self._stable, view), {e: self._types[e] for e in view},
                           {e: self._categories[e] for e in view}, obs.population)
