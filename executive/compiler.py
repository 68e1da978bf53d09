"""Compile a learned ESEC model and a guard file into a py_trees behaviour tree.

The tree reads like the policy::

    [-] wrc executive                       Sequence: every tick perceive, decide, act
        --> perceive                        the robot's observation -> the executive's context
        --> decide                          static then dynamic matching -> a behaviour or wait
        [o] act                             Selector: the first branch that may run
            --> done?                       SUCCESS once only the final state matches: the root succeeds
            [-] position                    one branch per learned behaviour
                --> decided: position       the decision says position (or position owns the robot)
                {-} guard: separation (position)   its guards, re-checked every tick
                    --> position()          the skill leaf(s): start, poll, halt safely
            ...
            --> wait                        nothing may safely run: hold still, say why

The pieces are built by small idioms (:func:`guarded_behaviour`, :func:`wait_fallback`) and the leaves share one
:class:`ExecutiveContext` passed at construction (no global blackboard). A tree can be built with no robot (to
draw or export it); :meth:`py_trees.trees.BehaviourTree.setup` with ``robot=`` and ``driver=`` connects the skill
leaves.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from executive.esec import ESECModel, SkillCall, Transition
from executive.guards import GuardContext, GuardSchema, GuardSet
from executive.matching import WAIT, Decision, DecisionMaker, Observation
from executive.observability import Observability


def guard_schema(model: ESECModel) -> GuardSchema:
    """What guards may speak of for this model: its variables, entity and relation types, behaviours, transitions."""
    return GuardSchema(
        variables=dict(model.variables),
        entity_types=model.entity_types(),
        relation_types=dict(model.vocabulary.relation_kinds),
        behaviours=set(model.behaviours),
        transitions={t.id for t in model.transitions},
    )


class Activity(str, enum.Enum):
    """What the robot is doing, as the executive sees it."""

    IDLE = "idle"
    """No skill owns the robot."""
    RUNNING = "running"
    """A behaviour's skills are executing."""
    HALTED = "halted"
    """A behaviour was interrupted (guard false) and resumes when its guards hold again."""


@dataclass
class ExecutiveContext:
    """State the leaves of one tree share; one per tree, passed at construction."""

    observation: Observation | None = None
    variables: Mapping[str, Any] = field(default_factory=dict)
    decision: Decision | None = None
    keyframe: int = 0
    """Counts key observations (observations that changed)."""
    active: str | None = None
    """The behaviour that owns the robot: started, running or halted, until it ends."""
    activity: Activity = Activity.IDLE
    blocked: dict[str, int] = field(default_factory=dict)
    """Behaviour -> key frame at which it ended; it may not start again before the observation changes."""
    guard_values: dict[str, bool] = field(default_factory=dict)
    wait_reason: str = ""
    events: list[dict[str, Any]] = field(default_factory=list)
    last_failure: str | None = None

    def event(self, kind: str, behaviour: str | None, detail: str = "") -> None:
        t = self.observation.t if self.observation is not None else 0.0
        self.events.append({"kind": "event", "t": round(t, 4), "event": kind, "behaviour": behaviour, "detail": detail})

    def guard_context(self) -> GuardContext:
        obs = self.observation
        if obs is None:
            return GuardContext(dict(self.variables))
        return GuardContext(dict(self.variables), obs.graph, dict(obs.types))


# ------------------------------------------------------------------------------------------------ leaves


class Perceive(py_trees.behaviour.Behaviour):
    """Takes the robot's current observation and monitored variables into the context."""

    def __init__(self, context: ExecutiveContext, name: str = "perceive") -> None:
        super().__init__(name)
        self.context = context
        self._source: Callable[[], tuple[Observation, Mapping[str, Any]]] | None = None

    def setup(self, **kwargs: Any) -> None:
        self._source = kwargs.get("perceive")

    def update(self) -> Status:
        if self._source is None:
            self.feedback_message = "no perception connected (setup(perceive=...))"
            return Status.FAILURE
        self.context.observation, self.context.variables = self._source()
        self.feedback_message = f"{len(self.context.observation.graph.entities)} entities in view"
        return Status.SUCCESS


class Decide(py_trees.behaviour.Behaviour):
    """Static then dynamic matching of the observation; the decision goes into the context."""

    def __init__(self, context: ExecutiveContext, maker: DecisionMaker, name: str = "decide") -> None:
        super().__init__(name)
        self.context = context
        self.maker = maker

    def update(self) -> Status:
        obs = self.context.observation
        if obs is None:
            self.feedback_message = "nothing perceived yet"
            return Status.FAILURE
        decision = self.maker.decide(obs)
        if decision.keyframe:
            self.context.keyframe += 1
        self.context.decision = decision
        self.feedback_message = f"{decision.behaviour} ({', '.join(decision.dynamic) or 'no candidate'})"
        return Status.SUCCESS


class Decided(py_trees.behaviour.Behaviour):
    """SUCCESS when this branch may own the robot: it already does, or the decision is its behaviour, nothing
    else owns the robot, and it did not just end at the current key observation."""

    def __init__(self, context: ExecutiveContext, behaviour: str) -> None:
        super().__init__(f"decided: {behaviour}")
        self.context = context
        self.behaviour = behaviour

    def update(self) -> Status:
        ctx = self.context
        if ctx.active is not None:
            ok = ctx.active == self.behaviour
            self.feedback_message = f"{ctx.active} owns the robot"
            return Status.SUCCESS if ok else Status.FAILURE
        decision = ctx.decision
        if decision is None or decision.behaviour != self.behaviour:
            self.feedback_message = f"decision is {decision.behaviour if decision else 'none'}"
            return Status.FAILURE
        if ctx.blocked.get(self.behaviour) == ctx.keyframe:
            self.feedback_message = "ended at this observation; waiting for it to change"
            return Status.FAILURE
        self.feedback_message = "decided"
        return Status.SUCCESS


class GuardCondition(py_trees.decorators.Decorator):
    """Ticks its child only while every attached guard holds. When one turns false the child is halted (its
    ``terminate`` stops the skill safely) and this returns FAILURE, so the tree falls through to ``wait``; the
    behaviour stays the active one and resumes when the guards hold again."""

    def __init__(self, child: py_trees.behaviour.Behaviour, context: ExecutiveContext, guards: GuardSet,
                 names: Sequence[str], behaviour: str, only_for: Mapping[str, set[str]] | None = None,
                 resume_delay: float = 0.5) -> None:
        super().__init__(name=f"guard: {' and '.join(names)} ({behaviour})", child=child)
        self.context = context
        self.guards = guards
        self.names = tuple(names)
        self.behaviour = behaviour
        self.only_for = dict(only_for or {})
        """Guard -> transition ids: a guard attached to transitions holds only when deciding through them."""
        self.resume_delay = resume_delay
        """Seconds the guards must hold again before a halted behaviour resumes (no chattering at the border)."""
        self._holding_since: float | None = None
        self.expression = " and ".join(f"({guards.guards[n].expr.strip()})" for n in names)

    def tick(self) -> Any:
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
            if self.decorated.status == Status.RUNNING:
                ctx.activity = Activity.HALTED
                ctx.event("guard_false", self.behaviour, explanation)
            ctx.wait_reason = f"guard false: {explanation}"
            self.feedback_message = explanation
            self._holding_since = None
            self.stop(Status.FAILURE)
            yield self
        elif ctx.active == self.behaviour and ctx.activity is Activity.HALTED and not self._resume_now():
            ctx.wait_reason = f"{' and '.join(self.names)} hold again; resuming {self.behaviour} shortly"
            self.stop(Status.FAILURE)
            yield self
        else:
            self._holding_since = None
            self.feedback_message = "holds"
            yield from super().tick()

    def _resume_now(self) -> bool:
        now = self.context.observation.t if self.context.observation is not None else 0.0
        if self._holding_since is None:
            self._holding_since = now
        return now - self._holding_since >= self.resume_delay

    def update(self) -> Status:
        return self.decorated.status


class SkillLeaf(py_trees.behaviour.Behaviour):
    """Runs a learned behaviour's skill calls in order on the robot: starts in ``initialise``, polls in
    ``update`` (the skill itself is stepped every control cycle by the driver), halts safely in ``terminate``.

    A call parameter named like a monitored variable takes that variable's value when the call starts (e.g. the
    recorded ``slot`` becomes the next free slot), so a policy learned with one panel serves four.
    """

    def __init__(self, context: ExecutiveContext, behaviour: str, calls: Sequence[SkillCall],
                 robot_model: str = "mobile_manipulator") -> None:
        super().__init__(f"{behaviour}()")
        self.context = context
        self.behaviour = behaviour
        self.calls = tuple(calls)
        self.skill_name = behaviour
        self.goal = {k: v for c in calls for k, v in c.params.items()}
        self.robot_model = robot_model
        self._skills: list[Any] = []
        self._driver: Any = None
        self._index = 0
        self._started = False

    def setup(self, **kwargs: Any) -> None:
        """Connect to the robot: ``robot``, ``driver`` (steps the skill every control cycle) and optionally
        ``skill_factory`` (name, robot model -> skill; default: the skill registry)."""
        robot = kwargs.get("robot")
        self._driver = kwargs.get("driver")
        if robot is None or self._driver is None:
            return  # a tree to draw or export, not to run
        factory = kwargs.get("skill_factory")
        if factory is None:
            from skills import registry

            def factory(name: str, model: str) -> Any:
                return registry.make(name, model=model)

        self._skills = []
        for call in self.calls:
            skill = factory(call.name, self.robot_model)
            skill.setup(robot)
            self._skills.append(skill)

    def _goal(self, call: SkillCall) -> dict[str, Any]:
        goal = dict(call.params)
        for key in goal:
            if key in self.context.variables:
                goal[key] = self.context.variables[key]
        return goal

    def initialise(self) -> None:
        self._index = 0
        self._started = False
        ctx = self.context
        resumed = ctx.active == self.behaviour and ctx.activity is Activity.HALTED
        ctx.active = self.behaviour
        ctx.activity = Activity.RUNNING
        ctx.event("skill_resumed" if resumed else "skill_started", self.behaviour)

    def _start_current(self) -> Status:
        """Start the current call once the robot is free (a halted skill may still be braking)."""
        if self._driver.busy:
            self.feedback_message = "waiting for the robot to come to rest"
            return Status.RUNNING
        call = self.calls[self._index]
        skill = self._skills[self._index]
        try:
            skill.start(self._goal(call))
        except Exception as err:  # noqa: BLE001 - a bad goal or an unreachable pose: the skill says why
            return self._end(Status.FAILURE, f"{call.name}: {err}")
        self._driver.run(skill)
        self._started = True
        return Status.RUNNING

    def update(self) -> Status:
        if not self._skills:
            self.feedback_message = "not connected to a robot (setup(robot=..., driver=...))"
            return Status.FAILURE
        if not self._started:
            status = self._start_current()
            if not self._started:
                return status
        skill = self._skills[self._index]
        self.feedback_message = f"{skill.name}: {skill.feedback_message}"
        status = skill.status.value if skill.status is not None else "RUNNING"
        if status == "RUNNING":
            return Status.RUNNING
        if status == "SUCCESS":
            if self._index + 1 < len(self._skills):
                self._index += 1
                self._started = False
                return self._start_current()
            return self._end(Status.SUCCESS, "done")
        return self._end(Status.FAILURE, f"{skill.name}: {skill.feedback_message}")

    def _end(self, status: Status, detail: str) -> Status:
        ctx = self.context
        ctx.active = None
        ctx.activity = Activity.IDLE
        ctx.blocked[self.behaviour] = ctx.keyframe
        if status == Status.FAILURE:
            ctx.last_failure = f"{self.behaviour} failed: {detail}"
            ctx.wait_reason = ctx.last_failure
        ctx.event("skill_succeeded" if status == Status.SUCCESS else "skill_failed", self.behaviour, detail)
        self.feedback_message = detail
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._skills and self._started:
            skill = self._skills[self._index]
            if skill.status is not None and skill.status.value == "RUNNING":
                skill.stop()  # the driver keeps stepping it until it is at rest
                self.context.event("skill_halted", self.behaviour, skill.feedback_message)
            self._started = False


class TaskDone(py_trees.behaviour.Behaviour):
    """SUCCESS once the final state is the only candidate and no skill owns the robot."""

    def __init__(self, context: ExecutiveContext, final: str) -> None:
        super().__init__("done?")
        self.context = context
        self.final = final

    def update(self) -> Status:
        d = self.context.decision
        if d is not None and d.dynamic == (self.final,) and self.context.active is None:
            self.feedback_message = f"only the final state {self.final} matches"
            return Status.SUCCESS
        self.feedback_message = "not yet"
        return Status.FAILURE


class Wait(py_trees.behaviour.Behaviour):
    """Nothing may safely run: hold still (no set-points change) and say why."""

    def __init__(self, context: ExecutiveContext) -> None:
        super().__init__(WAIT)
        self.context = context

    def update(self) -> Status:
        ctx = self.context
        d = ctx.decision
        if ctx.activity is Activity.HALTED and ctx.wait_reason:
            reason = ctx.wait_reason
        elif d is None:
            reason = "no decision yet"
        elif d.behaviour == WAIT:
            reason = d.note or "decision: wait"
        elif ctx.blocked.get(d.behaviour) == ctx.keyframe:
            reason = ctx.last_failure if ctx.last_failure and ctx.last_failure.startswith(d.behaviour) else (
                f"{d.behaviour} just ended; waiting for the observation to change")
        else:
            reason = ctx.wait_reason or f"{d.behaviour} may not run"
        self.feedback_message = reason
        ctx.wait_reason = ""
        return Status.RUNNING


# ------------------------------------------------------------------------------------------------ idioms


def guarded_behaviour(context: ExecutiveContext, behaviour: str, calls: Sequence[SkillCall],
                      guards: GuardSet | None, guard_names: Sequence[str], robot_model: str,
                      only_for: Mapping[str, set[str]] | None = None,
                      resume_delay: float = 0.5) -> py_trees.behaviour.Behaviour:
    """One learned behaviour: ``decided`` condition, its guards, its skill leaf."""
    leaf: py_trees.behaviour.Behaviour = SkillLeaf(context, behaviour, calls, robot_model)
    if guards is not None and guard_names:
        leaf = GuardCondition(leaf, context, guards, guard_names, behaviour, only_for, resume_delay)
    branch = py_trees.composites.Sequence(behaviour, memory=False, children=[Decided(context, behaviour), leaf])
    return branch


def wait_fallback(context: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    return Wait(context)


@dataclass
class CompiledPolicy:
    """The tree and what it shares."""

    root: py_trees.behaviour.Behaviour
    context: ExecutiveContext
    maker: DecisionMaker
    model: ESECModel
    guards: GuardSet | None
    branches: dict[str, Sequence[Transition]]
    """Behaviour -> the learned transitions it came from."""


def compile_tree(model: ESECModel, guards: GuardSet | None, observability: Observability | None = None, *,
                 robot_model: str = "mobile_manipulator", resume_delay: float = 0.5) -> CompiledPolicy:
    """Policy + guards (+ which relations the robot perceives) -> a py_trees tree (see the module doc).

    ``resume_delay``: seconds a halted behaviour's guards must hold again before it resumes."""
    observability = observability or Observability.everything(model.vocabulary.relation_kinds)
    if guards is not None:
        guards.check(guard_schema(model))
    context = ExecutiveContext()
    maker = DecisionMaker(model, observability)
    branches: dict[str, list[Transition]] = {}
    for t in model.robot_transitions:
        branches.setdefault(t.behaviour or "", []).append(t)
    children: list[py_trees.behaviour.Behaviour] = [TaskDone(context, model.final)]
    for behaviour, transitions in branches.items():
        names: list[str] = []
        only_for: dict[str, set[str]] = {}
        if guards is not None:
            names = list(guards.attached(behaviour=behaviour))
            for t in transitions:
                for n in guards.attached(transition=t.id):
                    if n not in guards.attached(behaviour=behaviour):
                        only_for.setdefault(n, set()).add(t.id)
                        if n not in names:
                            names.append(n)
        children.append(guarded_behaviour(context, behaviour, transitions[0].calls, guards, names, robot_model,
                                          only_for, resume_delay))
    children.append(wait_fallback(context))
    act = py_trees.composites.Selector("act", memory=False, children=children)
    root = py_trees.composites.Sequence(
        "wrc executive", memory=False, children=[Perceive(context), Decide(context, maker), act]
    )
    return CompiledPolicy(root, context, maker, model, guards, branches)
