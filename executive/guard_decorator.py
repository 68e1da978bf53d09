"""The guard decorator: a behaviour's skill leaf runs only while the guards attached to it hold.

:class:`GuardCondition` is a :class:`py_trees.decorators.EternalGuard`: py_trees' ``tick`` checks the condition
before every tick of the child, and when it is false stops the child (its ``terminate`` halts the skill safely) and
returns FAILURE, so the tree falls through to ``wait``. This module supplies the condition, which adds what a
robot sharing its workspace with a person needs:

- **the halt**: a running behaviour interrupted by a guard is halted (:meth:`~executive.ownership.Ownership.halt`,
  whose ``guard_false`` event explains which guard failed and why); it stays the active behaviour and resumes when
  its guards hold again;
- **the resume delay**: after a halt the guards must hold for ``resume_delay`` seconds before the behaviour resumes,
  so it does not chatter at the border of a guard;
- **transition-only guards**: a guard attached to transitions (not to the whole behaviour) counts only when the
  decision goes through one of them;
- ``check: start`` **guards**: preconditions, checked before the behaviour starts and not while it runs.

The guards read the tree's :class:`~executive.context.ExecutiveContext`, not py_trees' process-wide blackboard.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import py_trees
from py_trees.common import Status

from executive.context import ExecutiveContext
from executive.debounce import Debounce
from executive.guards import GuardSet
from executive.node_description import NodeDescription, NodeKind


class GuardCondition(py_trees.decorators.EternalGuard):
    """Ticks its child only while every attached guard holds. When one turns false the child is halted (its
    ``terminate`` stops the skill safely) and this returns FAILURE, so the tree falls through to ``wait``; the
    behaviour stays the active one and resumes when the guards hold again."""

    def __init__(self, child: py_trees.behaviour.Behaviour, context: ExecutiveContext, guards: GuardSet,
                 names: Sequence[str], behaviour: str, only_for: Mapping[str, set[str]] | None = None,
                 resume_delay: float = 0.5) -> None:
        super().__init__(name=f"guard: {' and '.join(names)} ({behaviour})", child=child,
                         condition=self._may_tick)
        # EternalGuard attaches a client of py_trees' process-wide blackboard; the guards read the context instead.
        self.blackboards.remove(self.blackboard)
        self.blackboard.unregister(clear=False)
        del self.blackboard
        self.context = context
        self.guards = guards
        self.names = tuple(names)
        self.behaviour = behaviour
        self.only_for = dict(only_for or {})
        """Guard -> transition ids: a guard attached to transitions holds only when deciding through them."""
        self._holding = Debounce(resume_delay)
        self.expression = " and ".join(f"({guards.guards[n].expr.strip()})" for n in names)

    @property
    def resume_delay(self) -> float:
        """Seconds the guards must hold again before a halted behaviour resumes (no chattering at the border)."""
        return self._holding.seconds

    @resume_delay.setter
    def resume_delay(self, seconds: float) -> None:
        self._holding = Debounce(seconds)

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.GUARD, expression=self.expression)

    def _may_tick(self) -> bool:
        """The condition :meth:`py_trees.decorators.EternalGuard.tick` checks before every tick of the child:
        evaluates the guards that count now, records their values, and says why the child may not run."""
        ctx = self.context
        gctx = ctx.guard_context()
        failing = []
        through = set(ctx.decision.transitions) if ctx.decision is not None else set()
        running = self.decorated.status == Status.RUNNING
        for name in self.names:
            if name in self.only_for and not (self.only_for[name] & through):
                continue
            if running and self.guards.guards[name].check == "start":
                continue  # a precondition, checked before the behaviour starts
            value = self.guards.evaluate(name, gctx)
            ctx.guard_values[name] = value
            if not value:
                failing.append(name)
        if failing:
            explanation = "; ".join(str(e) for e in self.guards.failing(failing, gctx))
            if running and ctx.ownership.running(self.behaviour):  # not if the decision abandoned it this tick
                ctx.ownership.halt(self.behaviour, explanation)
            ctx.wait_reason = f"guard false: {explanation}"
            self.feedback_message = explanation
            self._holding.reset()
            return False
        if ctx.ownership.halted(self.behaviour) and not self._holding.update(True, self._now()):
            ctx.wait_reason = f"{' and '.join(self.names)} hold again; resuming {self.behaviour} shortly"
            return False
        self._holding.reset()
        self.feedback_message = "holds"
        return True

    def reset_episode(self) -> None:
        self._holding.reset()

    def _now(self) -> float:
        return self.context.observation.t if self.context.observation is not None else 0.0
