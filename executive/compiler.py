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

The module is the compile step and the two idioms it builds with (:func:`guarded_behaviour`,
:func:`wait_fallback`, after ``py_trees.idioms``: functions that return subtrees). The leaves are
:mod:`executive.leaves`, the guard decorator :mod:`executive.guard_decorator`; they share one
:class:`~executive.context.ExecutiveContext` passed at construction (no global blackboard). A tree can be built
with no robot (to draw or export it); :meth:`py_trees.trees.BehaviourTree.setup` with ``robot=`` and ``driver=``
connects the skill leaves.

The compiler knows the skills only from the :class:`~executive.catalogue.SkillCatalogue` it is handed (what each
moves, the goal keys each takes, how to make one for a leaf): every skill a behaviour calls must be in it, and every
call's goal must fit the skill's goal keys (:func:`check_calls`), before anything is built.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import py_trees
from py_trees.common import Status

from executive.attempts import DEFAULT_MAX_ATTEMPTS, DEFAULT_RETRY_DELAY, Attempts
from executive.catalogue import MOVING_PARTS, SkillCatalogue
from executive.context import Activity, EpisodeNode, ExecutiveContext
from executive.decision import WAIT, DecisionMaker
from executive.esec import ESECModel, SkillCall, Transition
from executive.guard_decorator import GuardCondition
from executive.guards import GuardSet
from executive.leaves import Decide, Decided, Perceive, SkillLeaf, TaskDone, Wait
from executive.observability import Observability
from executive.policy import guard_schema
from executive.smoothing import RelationSmoother

__all__ = [
    "Activity",  # re-exported from executive.context
    "CompiledPolicy",
    "ExecutiveContext",  # re-exported from executive.context
    "SkillCallError",
    "behaviour_moves",
    "check_calls",
    "compile_tree",
    "guard_schema",  # re-exported from executive.policy
    "guarded_behaviour",
    "wait_fallback",
]


# ------------------------------------------------------------------------------------------------ idioms


def guarded_behaviour(context: ExecutiveContext, behaviour: str, calls: Sequence[SkillCall],
                      guards: GuardSet | None, guard_names: Sequence[str], robot_model: str,
                      only_for: Mapping[str, set[str]] | None = None,
                      resume_delay: float = 0.5, *, skills: SkillCatalogue) -> py_trees.behaviour.Behaviour:
    """One learned behaviour: ``decided`` condition, its guards, its skill leaf (its skills made by ``skills``)."""
    leaf: py_trees.behaviour.Behaviour = SkillLeaf(context, behaviour, calls, robot_model, skills=skills)
    if guards is not None and guard_names:
        leaf = GuardCondition(leaf, context, guards, guard_names, behaviour, only_for, resume_delay)
    branch = py_trees.composites.Sequence(behaviour, memory=False, children=[Decided(context, behaviour), leaf])
    return branch


def wait_fallback(context: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    """The last branch of ``act``: hold still and say why nothing else may run."""
    return Wait(context)


# ------------------------------------------------------------------------------------------------ compile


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
    smoother: RelationSmoother | None = None

    def reset(self) -> None:
        """Forget the last run before the next episode: the shared context (events, decision, active behaviour,
        blocked behaviours, key frames, ...), matching history, smoothing, and every node's status and what a node
        remembers of the episode (:meth:`~executive.context.EpisodeNode.reset_episode`). The configuration (model, guards, tree) stays.

        Nothing is stopped: a skill still running when the last episode ended belonged to that episode's robot."""
        self.context.reset()
        self.maker.reset()
        if self.smoother is not None:
            self.smoother.reset()
        for node in self.root.iterate():
            node.status = Status.INVALID
            node.feedback_message = ""
            if isinstance(node, py_trees.composites.Composite):
                node.current_child = None
            if isinstance(node, EpisodeNode):
                node.reset_episode()


def releasing_behaviours(model: ESECModel) -> frozenset[str]:
    """The behaviours whose learned change removes an ``attached`` relation of the robot (they let go)."""
    out = set()
    for t in model.robot_transitions:
        removed = model.states[t.source].graph.relations - model.states[t.target].graph.relations
        if any(r == "attached" and a == model.robot for r, a, _ in removed) and t.behaviour:
            out.add(t.behaviour)
    return frozenset(out)


class UnguardedMotionError(ValueError):
    """A behaviour that moves the chassis or the arm would run with no guard checked while it runs."""


class SkillCallError(ValueError):
    """A policy's skill calls do not fit the skill catalogue: an unknown skill, a goal key the skill does not take,
    a required goal key missing, a goal value of the wrong type. ``problems`` holds one line per problem, each
    ``FILE:LINE: behaviour B (transition T): ...`` (``policy model M: ...`` for a model made in memory)."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


def check_calls(model: ESECModel, skills: SkillCatalogue) -> None:
    """Every skill the robot's behaviours call is in ``skills`` and every call's goal fits the skill's goal keys
    (:meth:`~executive.catalogue.SkillInfo.goal_problems`); else :class:`SkillCallError` listing every problem,
    each naming the call's place in the policy file, the behaviour, and what was expected (the known skills, the
    skill's goal keys)."""
    known = skills.names()
    problems: list[str] = []
    for t in model.robot_transitions:
        if t.behaviour == WAIT:
            where = (t.calls[0].where if t.calls else None) or f"policy model {model.name!r}"
            problems.append(f"{where}: behaviour {WAIT!r} (transition {t.id}): the name is the decision to wait; "
                            "expected another name for a behaviour")
        for call in t.calls:
            where = f"{call.where or f'policy model {model.name!r}'}: behaviour {t.behaviour!r} (transition {t.id})"
            if call.name not in known:
                problems.append(f"{where} calls an unknown skill {call.name!r}; known skills: "
                                f"{', '.join(known) or 'none'}")
                continue
            problems += [f"{where}: {p}" for p in skills.info(call.name).goal_problems(call.params)]
    if problems:
        raise SkillCallError(problems)


def behaviour_moves(calls: Iterable[SkillCall], skills: SkillCatalogue) -> frozenset[str]:
    """What a behaviour's skill calls move (chassis, arm, tool), as ``skills`` says
    (:attr:`~executive.catalogue.SkillInfo.moves`)."""
    return frozenset().union(*(skills.info(c.name).moves for c in calls))


def compile_tree(model: ESECModel, guards: GuardSet | None, observability: Observability | None = None, *,
                 skills: SkillCatalogue, robot_model: str = "mobile_manipulator", resume_delay: float = 0.5,
                 smoothing: float = 0.0, max_attempts: int = DEFAULT_MAX_ATTEMPTS,
                 retry_delay: float = DEFAULT_RETRY_DELAY) -> CompiledPolicy:
    """Policy + guards (+ which relations the robot perceives) -> a py_trees tree (see the module doc).

    ``skills``: the skills the tree may call (what each moves, their goal keys, how to make one); a behaviour
    calling a skill it lacks, or a call whose goal does not fit the skill's goal keys, is a :class:`SkillCallError`
    listing the known skills or the expected keys (:func:`check_calls`).
    With a guard file, every behaviour whose skills move the chassis or the arm must have at least one guard checked
    while it runs (``check: always``), from ``attach.motion`` or by name; else :class:`UnguardedMotionError`; the
    guard file may name every skill of ``skills`` as a behaviour. ``guards=None`` compiles an unguarded tree
    (``--no-guards``: the caller says so loudly).

    ``resume_delay``: seconds a halted behaviour's guards must hold again before it resumes. ``smoothing``: the
    flicker window of observations (:mod:`executive.smoothing`; use the one the policy was learned with).
    ``max_attempts``: failures in a row of a behaviour at one goal after which the executive gives up on it;
    ``retry_delay``: seconds a failed behaviour waits before it tries again at an unchanged observation
    (:mod:`executive.attempts`)."""
    observability = observability or Observability.everything(model.vocabulary.relation_kinds)
    check_calls(model, skills)
    if guards is not None:
        guards.check(guard_schema(model, skills.names()))
    context = ExecutiveContext(attempts=Attempts(max_attempts, retry_delay))
    maker = DecisionMaker(model, observability)
    branches: dict[str, list[Transition]] = {}
    for t in model.robot_transitions:
        branches.setdefault(t.behaviour or "", []).append(t)
    children: list[py_trees.behaviour.Behaviour] = [TaskDone(context, model.final_states)]
    for behaviour, transitions in branches.items():
        names: list[str] = []
        only_for: dict[str, set[str]] = {}
        if guards is not None:
            moved = behaviour_moves(transitions[0].calls, skills)
            names = list(guards.attached(behaviour=behaviour, moves=moved))
            own = set(names)
            for t in transitions:
                for n in guards.attached(transition=t.id):
                    if n not in own:
                        only_for.setdefault(n, set()).add(t.id)
                        if n not in names:
                            names.append(n)
            running = [n for n in names if n not in only_for and guards.guards[n].check == "always"]
            if moved & MOVING_PARTS and not running:
                raise UnguardedMotionError(
                    f"{guards.path}: behaviour {behaviour!r} moves the {' and the '.join(sorted(moved & MOVING_PARTS))}"
                    f" but no guard checked while it runs is attached to it; expected one under attach.motion "
                    f"(e.g. motion: [separation]) or attach.behaviours.{behaviour} (or run with --no-guards: unsafe)")
        children.append(guarded_behaviour(context, behaviour, transitions[0].calls, guards, names, robot_model,
                                          only_for, resume_delay, skills=skills))
    children.append(wait_fallback(context))
    act = py_trees.composites.Selector("act", memory=False, children=children)
    smoother = RelationSmoother(smoothing) if smoothing > 0 else None
    root = py_trees.composites.Sequence(
        "wrc executive", memory=False,
        children=[Perceive(context, robot=model.robot, releasing=releasing_behaviours(model), smoother=smoother),
                  Decide(context, maker, calls={b: ts[0].calls for b, ts in branches.items()}), act],
    )
    return CompiledPolicy(root, context, maker, model, guards, branches, smoother)
