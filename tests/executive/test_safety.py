"""The safety layer, cycle by cycle: a motion guard that turns false holds the moving skill at rest; it goes on once
the guard has held for ``resume_after``; a skill that moves nothing is never held; a commander's stop ends a held
skill at rest."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pytest

from executive.catalogue import SkillStatus
from executive.guards import GuardContext, parse_guards
from executive.safety import SafetyLayer
from tests.test_guards import PANEL_SCHEMA

GUARDS = """version: 1
guards:
  far:
    expr: worker_robot_distance > 1 m
attach:
  motion: [far]
"""
PERIOD = 0.01


class FakeSkill:
    """Moves for ``cycles`` cycles; a stop brakes for ``brake`` cycles and ends in FAILURE at rest."""

    def __init__(self, moves: frozenset[str], cycles: int = 100, brake: int = 3) -> None:
        self.name, self.moves, self.cycles, self.brake = "position", moves, cycles, brake
        self.status: SkillStatus | None = None
        self.feedback_message = ""
        self.at_rest = True
        self.starts: list[Mapping[str, Any]] = []
        self.progress = 0

    def start(self, goal: Mapping[str, Any]) -> None:
        self.starts.append(dict(goal))
        self.status, self.at_rest, self._braking = SkillStatus.RUNNING, False, None
        self.feedback_message = "moving"

    def step(self) -> SkillStatus:
        assert self.status is not None
        if self.status is not SkillStatus.RUNNING:
            return self.status
        if self._braking is not None:
            self._braking -= 1
            if self._braking <= 0:
                self.status, self.at_rest, self.feedback_message = SkillStatus.FAILURE, True, "stopped"
            return self.status
        self.progress += 1
        if self.progress >= self.cycles:
            self.status, self.at_rest, self.feedback_message = SkillStatus.SUCCESS, True, "done"
        return self.status

    def stop(self) -> None:
        if self.status is SkillStatus.RUNNING and self._braking is None:
            self._braking = self.brake


class Clock:
    def __init__(self) -> None:
        self.t = 0.0
        self.distance = 3.0


@pytest.fixture
def world() -> tuple[Clock, SafetyLayer, list[tuple[str, str, str]]]:
    clock = Clock()
    events: list[tuple[str, str, str]] = []
    layer = SafetyLayer(parse_guards(GUARDS, "g.yaml", PANEL_SCHEMA),
                        lambda: GuardContext({"worker_robot_distance": clock.distance}), lambda: clock.t,
                        period=PERIOD, resume_after=0.05, on_event=lambda *e: events.append(e))
    return clock, layer, events


def cycle(handle: Any, clock: Clock, n: int = 1) -> SkillStatus:
    status = handle.status
    for _ in range(n):
        status = handle.step()
        clock.t += PERIOD
    return status


def test_a_false_motion_guard_holds_the_skill_then_it_goes_on(world: Any) -> None:
    clock, layer, events = world
    skill = FakeSkill(frozenset({"arm", "chassis"}))
    skill.start({"slot": 2})
    handle = layer.watch(skill, {"slot": 2})
    assert cycle(handle, clock, 10) is SkillStatus.RUNNING and skill.progress == 10
    clock.distance = 0.8  # the worker steps in
    assert cycle(handle, clock) is SkillStatus.RUNNING
    assert handle.held and events[-1][0] == "safety_hold"
    assert "far: false" in events[-1][2] and "worker_robot_distance = 0.8 m" in events[-1][2]
    assert handle.feedback_message.startswith("held by the safety layer: far: false")
    assert cycle(handle, clock, 20) is SkillStatus.RUNNING  # braked, at rest, held
    assert skill.at_rest and skill.status is SkillStatus.FAILURE and skill.progress == 10
    clock.distance = 2.0  # the worker leaves: the guard must hold for 0.05 s before the skill goes on
    cycle(handle, clock, 4)
    assert handle.held and skill.starts == [{"slot": 2}]
    cycle(handle, clock, 3)
    assert not handle.held and skill.starts == [{"slot": 2}, {"slot": 2}] and events[-1][0] == "safety_resume"
    assert cycle(handle, clock, 200) is SkillStatus.SUCCESS
    assert layer.holds == 1


def test_a_skill_that_moves_nothing_is_never_held(world: Any) -> None:
    clock, layer, events = world
    skill = FakeSkill(frozenset({"tool"}), cycles=5)
    skill.start({})
    clock.distance = 0.2
    handle = layer.watch(skill)
    assert cycle(handle, clock, 10) is SkillStatus.SUCCESS
    assert events == [] and not handle.held


def test_stopping_a_held_skill_ends_it_at_rest(world: Any) -> None:
    clock, layer, events = world
    skill = FakeSkill(frozenset({"chassis"}))
    skill.start({})
    handle = layer.watch(skill)
    clock.distance = 0.5
    cycle(handle, clock, 2)
    assert handle.held
    handle.stop()
    assert cycle(handle, clock, 10) is SkillStatus.FAILURE
    assert skill.at_rest and handle.feedback_message == "stopped"
    clock.distance = 3.0
    assert cycle(handle, clock, 20) is SkillStatus.FAILURE and len(skill.starts) == 1  # never restarted


def test_a_guard_that_cannot_be_known_holds(world: Any) -> None:
    clock, layer, _events = world
    layer.context = lambda: GuardContext({})  # the distance sensor gives nothing: fail safe
    skill = FakeSkill(frozenset({"arm"}))
    skill.start({})
    handle = layer.watch(skill)
    cycle(handle, clock)
    assert handle.held


def test_a_held_skill_whose_world_changed_is_abandoned_not_resumed(world: Any) -> None:
    from executive.world import SemanticGraph

    clock, layer, events = world
    relations = {("attached", "robot", "panel_0")}
    layer.context = lambda: GuardContext({"worker_robot_distance": clock.distance}, SemanticGraph.of(relations))
    skill = FakeSkill(frozenset({"arm", "chassis"}))
    skill.start({"slot": 0})
    handle = layer.watch(skill, {"slot": 0})
    clock.distance = 0.5
    cycle(handle, clock, 10)
    assert handle.held
    relations.add(("fixed", "nail_0", "panel_0"))  # the worker nailed the held panel meanwhile
    clock.distance = 3.0
    assert cycle(handle, clock, 20) is SkillStatus.FAILURE
    assert handle.feedback_message == "abandoned: changed while held: +fixed(nail_0, panel_0)"
    assert [e[0] for e in events] == ["safety_hold", "safety_abandon"] and len(skill.starts) == 1


def test_a_layer_slower_than_the_control_cycle_still_lets_the_skill_go_on() -> None:
    clock = Clock()
    layer = SafetyLayer(parse_guards(GUARDS, "g.yaml", PANEL_SCHEMA),
                        lambda: GuardContext({"worker_robot_distance": clock.distance}), lambda: clock.t,
                        period=5 * PERIOD, resume_after=0.1)
    skill = FakeSkill(frozenset({"arm"}), cycles=50)
    skill.start({})
    handle = layer.watch(skill)
    clock.distance = 0.5
    cycle(handle, clock, 10)
    assert handle.held
    clock.distance = 3.0
    assert cycle(handle, clock, 300) is SkillStatus.SUCCESS and len(skill.starts) == 2
