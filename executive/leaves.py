"""The leaves of a compiled tree, in the shape of py_trees' action behaviour (``py_trees/demos/action.py``).

Plain configuration in ``__init__`` (a tree builds with no robot around, e.g. only to draw or export it); connect
in ``setup()``; start in ``initialise()``; poll in ``update()`` without blocking, setting ``feedback_message``;
leave the robot safe in ``terminate()``. Every leaf reads and writes the tree's
:class:`~executive.context.ExecutiveContext`. By node name::

    perceive   Perceive    the robot's observation and monitored variables into the context
    decide     Decide      static then dynamic matching of the observation: the decision into the context
    decided: B Decided     SUCCESS when behaviour B's branch may own the robot
    B()        SkillLeaf   runs behaviour B's skill calls on the robot, in order; halts them safely
    done?      TaskDone    SUCCESS once only the final state matches and no skill owns the robot
    wait       Wait        nothing may safely run: hold still and say why (always RUNNING)

The guard decorator between ``decided`` and the skill leaf is :mod:`executive.guard_decorator`; the idioms that
put them together and the compile step are :mod:`executive.compiler`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any

import py_trees
from py_trees.common import Status

from executive.attempts import behaviour_goal, resolve_goal
from executive.catalogue import LeafSkill, SkillCatalogue, SkillHandle, SkillStatus
from executive.context import ExecutiveContext
from executive.decision import WAIT, DecisionMaker
from executive.esec import SkillCall
from executive.events import EventName
from executive.node_description import NodeDescription, NodeKind
from executive.observation import Observation
from executive.ownership import Activity, abandon_reason
from executive.smoothing import RelationSmoother


class Perceive(py_trees.behaviour.Behaviour):
    """Takes the robot's current observation and monitored variables into the context, and watches for a lost
    grip: an ``attached`` relation of the robot that vanishes while no behaviour that lets go (``releasing``: those
    whose learned change removes such a relation) owns the robot is a fault (event ``fault``): the active behaviour
    is stopped and the decision goes on from what is observed. With a ``smoother``
    (:class:`~executive.smoothing.RelationSmoother`) the context gets the smoothed observation; the lost grip is
    watched on the raw one (the force sensor does not flicker)."""

    def __init__(self, context: ExecutiveContext, name: str = "perceive", *, robot: str = "robot",
                 releasing: frozenset[str] = frozenset(), smoother: RelationSmoother | None = None) -> None:
        super().__init__(name)
        self.context = context
        self.robot = robot
        self.releasing = releasing
        self.smoother = smoother
        self._source: Callable[[], tuple[Observation, Mapping[str, Any]]] | None = None
        self._held: frozenset[str] = frozenset()

    def setup(self, **kwargs: Any) -> None:
        self._source = kwargs.get("perceive")

    def reset_episode(self) -> None:
        self._held = frozenset()

    def update(self) -> Status:
        if self._source is None:
            self.feedback_message = "no perception connected (setup(perceive=...))"
            return Status.FAILURE
        ctx = self.context
        raw, ctx.variables = self._source()
        held = frozenset(b for r, a, b in raw.graph.relations if a == self.robot and r == "attached")
        for lost in sorted(self._held - held):
            if ctx.active not in self.releasing and ctx.operator is None:
                ctx.fault = f"lost grip: attached({self.robot}, {lost}) vanished without a release"
                ctx.event(EventName.FAULT, ctx.active, ctx.fault)
        self._held = held
        ctx.observation = self.smoother(raw) if self.smoother is not None else raw
        self.feedback_message = f"{len(ctx.observation.graph.entities)} entities in view"
        return Status.SUCCESS


class Decide(py_trees.behaviour.Behaviour):
    """Static then dynamic matching of the observation; the decision goes into the context. A decision for a
    behaviour the executive gave up on at its goal now (``calls``: each behaviour's skill calls, whose goal that is;
    :mod:`executive.attempts`) becomes a wait whose note says so. Then the owner that may not go on is abandoned
    (:func:`~executive.ownership.abandon_reason`: a fault stops it, a halted behaviour the decision left ends; its
    skill is stopped safely by its leaf's ``terminate``), so every branch of the tick reads the same owner. The
    reason to wait starts empty every tick."""

    def __init__(self, context: ExecutiveContext, maker: DecisionMaker, name: str = "decide", *,
                 calls: Mapping[str, Sequence[SkillCall]] | None = None) -> None:
        super().__init__(name)
        self.context = context
        self.maker = maker
        self.calls = dict(calls or {})

    def update(self) -> Status:
        ctx = self.context
        ctx.wait_reason = ""
        obs = ctx.observation
        if obs is None:
            self.feedback_message = "nothing perceived yet"
            return Status.FAILURE
        decision = self.maker.decide(obs, ctx.last_behaviour)
        if decision.keyframe:
            ctx.keyframe += 1
        owner = ctx.ownership
        if decision.behaviour in self.calls and owner.active != decision.behaviour:
            gave_up = ctx.attempts.given_up(decision.behaviour,
                                            behaviour_goal(self.calls[decision.behaviour], ctx.variables))
            if gave_up is not None:
                decision = replace(decision, behaviour=WAIT, transitions=(), note=gave_up.note)
        ctx.decision = decision
        why = abandon_reason(owner, decision, ctx.fault)
        if why and owner.active is not None:
            owner.abandon(owner.active, why)
        if owner.active is None:
            ctx.fault = None
        self.feedback_message = f"{decision.behaviour} ({', '.join(decision.dynamic) or 'no candidate'})"
        return Status.SUCCESS


class Decided(py_trees.behaviour.Behaviour):
    """SUCCESS when this branch may own the robot: it already does, or the decision is its behaviour, nothing
    else owns the robot, and it did not just end at the current key observation. A condition: it only reads."""

    def __init__(self, context: ExecutiveContext, behaviour: str) -> None:
        super().__init__(f"decided: {behaviour}")
        self.context = context
        self.behaviour = behaviour

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.CONDITION, behaviour=self.behaviour)

    def update(self) -> Status:
        ctx = self.context
        if ctx.active is not None:
            ok = ctx.active == self.behaviour
            self.feedback_message = f"{ctx.active} owns the robot"
            return Status.SUCCESS if ok else Status.FAILURE
        if ctx.operator is not None:
            self.feedback_message = f"{ctx.operator} has the robot (takeover)"
            return Status.FAILURE
        decision = ctx.decision
        if decision is None or decision.behaviour != self.behaviour:
            self.feedback_message = f"decision is {decision.behaviour if decision else 'none'}"
            return Status.FAILURE
        if ctx.blocked.get(self.behaviour) == ctx.keyframe:
            t = ctx.observation.t if ctx.observation is not None else 0.0
            retry = ctx.attempts.retry_at(self.behaviour)
            if retry is None:
                self.feedback_message = "ended at this observation; waiting for it to change"
                return Status.FAILURE
            if t < retry:
                self.feedback_message = f"failed at this observation; trying again at t={retry:.2f} s"
                return Status.FAILURE
            self.feedback_message = "trying again"
            return Status.SUCCESS
        self.feedback_message = "decided"
        return Status.SUCCESS



class SkillLeaf(py_trees.behaviour.Behaviour):
    """Runs a learned behaviour's skill calls in order on the robot: starts in ``initialise``, polls in
    ``update`` (the skill itself is stepped every control cycle by the driver), halts safely in ``terminate``.

    A call parameter named like a monitored variable takes that variable's value when the call starts (e.g. the
    recorded ``slot`` becomes the next free slot), so a policy learned with one panel serves four.
    """

    def __init__(self, context: ExecutiveContext, behaviour: str, calls: Sequence[SkillCall],
                 robot_model: str = "mobile_manipulator", *, skills: SkillCatalogue) -> None:
        super().__init__(f"{behaviour}()")
        self.context = context
        self.behaviour = behaviour
        self.calls = tuple(calls)
        self.skill_name = behaviour
        self.goal = {k: v for c in calls for k, v in c.params.items()}
        self.robot_model = robot_model
        self.catalogue = skills
        self._skills: list[LeafSkill] = []
        self._driver: Any = None
        self._index = 0
        self._started = False
        self._running: SkillHandle | None = None
        """What the driver steps: the skill, or the skill under the safety layer."""
        self._attempt: dict[str, Any] = {}
        """The goal of the attempt that started last (:func:`~executive.attempts.behaviour_goal`)."""

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.SKILL, skill=self.behaviour, goal=self.goal,
                               calls=tuple((c.name, c.params) for c in self.calls))

    def setup(self, **kwargs: Any) -> None:
        """Connect to the robot: ``robot``, ``driver`` (steps the skill every control cycle) and optionally
        ``skill_factory`` (name, robot model -> skill; default: the leaf's skill catalogue makes them)."""
        robot = kwargs.get("robot")
        self._driver = kwargs.get("driver")
        if robot is None or self._driver is None:
            return  # a tree to draw or export, not to run
        factory = kwargs.get("skill_factory")
        if factory is None:
            catalogue = self.catalogue

            def factory(name: str, model: str) -> LeafSkill:
                return catalogue.make(name, model=model)

        self._skills = []
        for call in self.calls:
            skill = factory(call.name, self.robot_model)
            skill.setup(robot)
            self._skills.append(skill)

    def reset_episode(self) -> None:
        self._index, self._started, self._running, self._attempt = 0, False, None, {}

    def _goal(self, call: SkillCall) -> dict[str, Any]:
        """The call's goal now: a parameter named like a monitored variable takes its value; a place learned as
        ``name_{variable}`` (``executive.learning.generalise_params``) is filled in with the variable's value."""
        return resolve_goal(call, self.context.variables)

    def initialise(self) -> None:
        self._index = 0
        self._started = False
        ctx = self.context
        owner = ctx.ownership
        if owner.halted(self.behaviour):
            owner.resume(self.behaviour)
        else:
            self._attempt = behaviour_goal(self.calls, ctx.variables)
            ctx.attempts.started(self.behaviour)
            owner.start(self.behaviour)

    def _start_current(self) -> Status:
        """Start the current call once the robot is free (a halted skill may still be braking)."""
        if self._driver.busy:
            self.feedback_message = "waiting for the robot to come to rest"
            return Status.RUNNING
        call = self.calls[self._index]
        skill = self._skills[self._index]
        try:
            goal = self._goal(call)
            skill.start(goal)
        except Exception as err:  # noqa: BLE001 - a bad goal or an unreachable pose: the skill says why
            return self._end(Status.FAILURE, f"{call.name}: {err}")
        self._running = self._driver.run(skill, goal)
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
        skill = self._running
        assert skill is not None  # started
        if self.context.ownership.active != self.behaviour:
            # The decision abandoned this attempt in this very tick (a fault: ``Decide``); the driver brings the
            # skill to rest. Neither a success nor a failed attempt at its goal.
            self._started = False
            self.feedback_message = f"{skill.name}: abandoned"
            return Status.FAILURE
        self.feedback_message = f"{skill.name}: {skill.feedback_message}"
        status = skill.status
        if status is None or status is SkillStatus.RUNNING:
            return Status.RUNNING
        if status is SkillStatus.SUCCESS:
            if self._index + 1 < len(self._skills):
                self._index += 1
                self._started = False
                return self._start_current()
            return self._end(Status.SUCCESS, "done")
        return self._end(Status.FAILURE, f"{skill.name}: {skill.feedback_message}")

    def _end(self, status: Status, detail: str) -> Status:
        """End the attempt: the robot is free; a failure counts towards giving up on its goal
        (:mod:`executive.attempts`: event ``gave_up`` once it has failed as often as the executive tries)."""
        ctx = self.context
        ctx.blocked[self.behaviour] = ctx.keyframe
        if status == Status.FAILURE:
            ctx.last_failure = f"{self.behaviour} failed: {detail}"
            ctx.wait_reason = ctx.last_failure
            ctx.ownership.fail(self.behaviour, detail)
            t = ctx.observation.t if ctx.observation is not None else 0.0
            gave_up = ctx.attempts.failed(self.behaviour, self._attempt, detail, t, ctx.keyframe)
            if gave_up is not None:
                ctx.wait_reason = gave_up.note
                ctx.event(EventName.GAVE_UP, self.behaviour, gave_up.note, goal=dict(gave_up.goal),
                          attempts=gave_up.attempts, message=gave_up.message)
        else:
            ctx.attempts.succeeded(self.behaviour, self._attempt)
            ctx.ownership.succeed(self.behaviour, detail)
        self.feedback_message = detail
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._skills and self._started:
            skill = self._running
            if skill is not None and skill.status is SkillStatus.RUNNING:
                skill.stop()  # the driver keeps stepping it until it is at rest
                self.context.event(EventName.SKILL_HALTED, self.behaviour, skill.feedback_message)
            self._started = False


class TaskDone(py_trees.behaviour.Behaviour):
    """SUCCESS once only final states (the last state of a demonstration) are candidates and no skill owns the
    robot."""

    def __init__(self, context: ExecutiveContext, finals: Sequence[str]) -> None:
        super().__init__("done?")
        self.context = context
        self.finals = frozenset(finals)

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.CONDITION)

    def update(self) -> Status:
        d = self.context.decision
        if d is not None and d.dynamic and set(d.dynamic) <= self.finals and self.context.active is None:
            self.feedback_message = f"only final states match ({', '.join(d.dynamic)})"
            return Status.SUCCESS
        self.feedback_message = "not yet"
        return Status.FAILURE


class Wait(py_trees.behaviour.Behaviour):
    """Nothing may safely run: hold still (no set-points change) and say why (it only reads the context)."""

    def __init__(self, context: ExecutiveContext) -> None:
        super().__init__(WAIT)
        self.context = context

    def update(self) -> Status:
        ctx = self.context
        d = ctx.decision
        if ctx.operator is not None:
            reason = f"{ctx.operator} has the robot (takeover)"
        elif ctx.activity is Activity.HALTED and ctx.wait_reason:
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
        return Status.RUNNING
