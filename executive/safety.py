"""The safety layer: the guard file's motion guards, on every motion the robot makes, whoever commands it.

The compiled tree checks its guards each tick and halts its own behaviours. The safety layer sits below every
commander (the executive's skill driver, a scripted operator, a person at the keyboard) and watches the skill that
owns the robot: while that skill moves the chassis or the arm (``Skill.moves``) and one of the motion guards
(``attach.motion``) is false, the skill is given a protective stop and held at rest; once every motion guard has held
again for ``resume_after`` seconds it is started again towards the same goal (a protective stop with automatic
restart, as speed and separation monitoring allows). The commander sees the skill RUNNING meanwhile, with a feedback
message saying it is held and why; stopping a held skill ends it at rest.

Resume only what is still right: when the robot's sphere (the relations touching the robot or what it holds)
changed while it was held — the worker nailed the held panel, or took it back — the skill is not started again: it
ends at rest in FAILURE, ``abandoned: changed while held: ...``, and its commander decides afresh.

Slow before stopping: given ``govern`` (the world as the guards would see it with the robot's speed override at a
fraction k of its velocity limits, looking further ahead than the guards) and ``set_speed`` (the robot's override),
the layer picks, each period, the largest of ``speed_levels`` at which every motion guard still holds, and sets it: a
robot near a person goes on at reduced speed (ISO/TS 15066 speed and separation monitoring allows any speed whose
protective separation distance the separation keeps) instead of stopping and starting again. Where no level holds the
override stays at the lowest and the guards decide, as without a governor: a protective stop.

Each hold, resume, abandon and change of speed is reported through ``on_event(kind, skill, detail)`` (``safety_hold``,
``safety_resume``, ``safety_abandon``, ``safety_speed``): the run log and a demonstration's recording keep them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from executive.catalogue import MOVING_PARTS, LeafSkill, SkillStatus
from executive.debounce import Debounce
from executive.events import EventName
from executive.guards import GuardContext, GuardSet

OnEvent = Callable[[EventName, str, str], None]
"""Told of a safety event: (event, skill, detail)."""


@dataclass
class SafetyLayer:
    """Motion guards of ``guards`` evaluated at most every ``period`` s of the robot's clock on ``context()``.

    Args:
        guards: A checked guard set (its ``motion_guards`` are used; none: nothing is held).
        context: The world now, as the guards see it (variables in the schema's units, graph, entity types).
        clock: The robot's clock (s).
        period: Seconds between two evaluations (the layer's cycle; the guards' reaction time covers it).
        resume_after: Seconds every motion guard must hold before a held skill starts again.
        on_event: Told of every hold and resume.
    """

    guards: GuardSet
    context: Callable[[], GuardContext]
    clock: Callable[[], float]
    period: float = field(default=1.0 / 30.0, kw_only=True)
    resume_after: float = field(default=0.5, kw_only=True)
    on_event: OnEvent | None = field(default=None, kw_only=True)
    robot: str = field(default="robot", kw_only=True)
    kinematic: frozenset[str] = field(default=frozenset(), kw_only=True)
    """The kinematic relation types (held, attached, fixed): the robot's sphere is made of these (empty: every
    relation), so a worker brushing the held panel does not count as the world moving on."""
    govern: Callable[[float], GuardContext] | None = field(default=None, kw_only=True)
    """The world as the guards would see it with the speed override at fraction k (None: no governor)."""
    set_speed: Callable[[float], None] | None = field(default=None, kw_only=True)
    """Sets the robot's speed override (a fraction of its velocity limits)."""
    speed_levels: tuple[float, ...] = field(default=(1.0, 0.5, 0.25, 0.125), kw_only=True)
    """The overrides the governor chooses from, fastest first."""
    speed: float = field(default=1.0, init=False)
    """The override last set."""
    observers: list[OnEvent] = field(default_factory=list, kw_only=True)
    """Told of every event too, whoever sets ``on_event`` (the world's referee notes each hold)."""
    holds: int = field(default=0, init=False)
    """How many times a skill was held."""
    _next: float = field(default=float("-inf"), init=False)
    _failing: dict[frozenset[str], str] = field(default_factory=dict, init=False)
    _names: dict[frozenset[str], tuple[str, ...]] = field(default_factory=dict, init=False)

    def failing(self, moves: frozenset[str]) -> str:
        """Why a skill moving ``moves`` may not move now ("" when it may): the false motion guards, explained."""
        now = self.clock()
        if now >= self._next:
            self._next = now + self.period
            self._failing = {}
        if moves not in self._failing:
            names = self._names.get(moves)
            if names is None:
                names = self._names[moves] = self.guards.attached(moves=moves & MOVING_PARTS)
            if not names:
                self._failing[moves] = ""
            else:
                ctx = self.context()
                self._failing[moves] = "; ".join(str(self.guards.explain(n, ctx)) for n in names
                                                 if not self.guards.evaluate(n, ctx))
        return self._failing[moves]

    def governs(self) -> bool:
        """Whether the layer slows the robot (it has a governor and a way to set the speed)."""
        return self.govern is not None and self.set_speed is not None

    def pick_speed(self, moves: frozenset[str], skill: str) -> float:
        """Set the robot's override for a skill moving ``moves``: one level faster when every motion guard holds at
        it, else the current level while they hold at it, else the fastest slower level at which they hold (the
        slowest where none does); returns it."""
        assert self.govern is not None and self.set_speed is not None
        names = self.guards.attached(moves=moves & MOVING_PARTS)
        govern = self.govern

        def holds(level: float) -> bool:
            ctx = govern(level)
            return all(self.guards.evaluate(n, ctx) for n in names)

        levels = self.speed_levels
        current = levels.index(self.speed) if self.speed in levels else 0
        if holds(levels[current]):
            # one level faster at a time (each period), while the faster one holds too
            chosen = levels[current - 1] if current > 0 and holds(levels[current - 1]) else levels[current]
        else:
            chosen = next((level for level in levels[current + 1:] if holds(level)), levels[-1])
        if chosen != self.speed:
            self.event(EventName.SAFETY_SPEED, skill, f"speed override {self.speed:g} -> {chosen:g}")
            self.speed = chosen
            self.set_speed(chosen)
        return chosen

    def due(self) -> bool:
        """Whether the guards are evaluated again at the next :meth:`failing` (else its answers stand)."""
        return self.clock() >= self._next

    def sphere(self) -> frozenset[tuple[str, str, str]]:
        """The robot's sphere now: the (kinematic) relations of the robot and of what it holds, from the layer's
        context."""
        relations = [r for r in self.context().graph.relations if not self.kinematic or r[0] in self.kinematic]
        inside = {self.robot} | {b for _r, a, b in relations if a == self.robot}
        return frozenset(r for r in relations if r[1] in inside or r[2] in inside)

    def watch(self, skill: LeafSkill, goal: Mapping[str, Any] | None = None) -> Safeguarded:
        """``skill`` (already started towards ``goal``) under this layer."""
        return Safeguarded(skill, dict(goal or {}), self)

    def event(self, kind: EventName, skill: str, detail: str) -> None:
        if kind is EventName.SAFETY_HOLD:
            self.holds += 1
        if self.on_event is not None:
            self.on_event(kind, skill, detail)
        for observer in self.observers:
            observer(kind, skill, detail)


def _change(relation: tuple[str, str, str], before: frozenset[tuple[str, str, str]]) -> str:
    return f"{'-' if relation in before else '+'}{relation[0]}({relation[1]}, {relation[2]})"


class Safeguarded:
    """A started skill under a :class:`SafetyLayer`: the same ``step``/``stop``/``status`` contract."""

    def __init__(self, skill: LeafSkill, goal: dict[str, Any], layer: SafetyLayer) -> None:
        self.skill = skill
        self.goal = goal
        self.layer = layer
        self.name: str = skill.name
        self.moves = frozenset(getattr(skill, "moves", MOVING_PARTS))
        self._held = False
        self._clear = Debounce(layer.resume_after, at_once=False)
        """How long every motion guard has held while the skill is held (it starts again after ``resume_after``)."""
        self._stopped = False
        self._why = ""
        self._sphere: frozenset[tuple[str, str, str]] = frozenset()
        self._abandoned = ""
        self._first = True
        self._latest = ""
        """The layer's latest answer for this skill (it evaluates once per period)."""

    @property
    def held(self) -> bool:
        """The layer holds the skill at rest (it will go on once the motion guards hold)."""
        return self._held

    @property
    def status(self) -> SkillStatus | None:
        return SkillStatus.RUNNING if self._held else self.skill.status

    @property
    def at_rest(self) -> bool:
        return bool(self.skill.at_rest)

    @property
    def feedback_message(self) -> str:
        if self._held:
            return f"held by the safety layer: {self._why}"
        return self._abandoned or str(self.skill.feedback_message)

    def step(self) -> SkillStatus | None:
        skill = self.skill
        if self._stopped or not self.moves & MOVING_PARTS:
            return skill.step()
        if not self._held:
            if skill.status is SkillStatus.RUNNING and (self._first or self.layer.due()):
                self._first = False
                if self.layer.governs():
                    self.layer.pick_speed(self.moves, self.name)
                why = self.layer.failing(self.moves)
                if why:
                    self._held, self._why, self._latest = True, why, why
                    self._clear.reset()
                    self._sphere = self.layer.sphere()
                    skill.stop()
                    self.layer.event(EventName.SAFETY_HOLD, self.name, why)
            skill.step()
            return self.status
        if skill.status is SkillStatus.RUNNING:
            skill.step()  # braking to rest
            return self.status
        now = self.layer.clock()
        if self.layer.due():
            self._latest = self.layer.failing(self.moves)
        why = self._latest
        if why:
            self._why = why
        if self._clear.update(not why, now, seconds=self.layer.resume_after):
            self._held = False
            changed = sorted(self._sphere ^ self.layer.sphere())
            if changed:
                # The world moved on while the robot was held (the worker nailed the held panel, took it back):
                # going on towards the old goal could be wrong. The skill stays ended, at rest; its commander
                # decides afresh.
                self._stopped = True
                self._abandoned = "abandoned: changed while held: " + ", ".join(
                    _change(r, self._sphere) for r in changed)
                self.layer.event(EventName.SAFETY_ABANDON, self.name, self._abandoned)
                return self.status
            skill.start(self.goal)
            self.layer.event(EventName.SAFETY_RESUME, self.name, "motion guards hold again")
        return self.status

    def stop(self) -> None:
        """The commander stops the skill: a held skill is already at rest (or braking) and ends there."""
        self._stopped = True
        if self._held:
            self._held = False  # already stopped by the hold: braking, or at rest in FAILURE
            return
        self.skill.stop()
