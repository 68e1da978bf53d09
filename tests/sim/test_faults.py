"""Injected faults: when each one is on, what the robot then perceives or holds, and how a config names them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from executive.attempts import DEFAULT_RETRY_DELAY
from executive.observability import Observability
from robot_models.model import load
from sim.faults import Fault, FaultInjector, out_of_reach
from sim.panel_installation.episode import Episode
from sim.experiment.classify import RunSummary
from sim.panel_installation.run import SimWorld, compile_for, run_episode, shipped
from sim.panel_installation.worker import Subject
from sim.siteview import SiteView
from skills import registry
from skills.skill import SkillError

IDLE_STOP = 20.0
"""s: the fault suite's idle limit (``experiments/faults.yaml``)."""


@pytest.mark.parametrize("data, message", [
    ({"kind": "earthquake", "during": "grasp"}, "unknown fault kind 'earthquake'; expected one of suction_loss, "
                                                "blackout, unreachable"),
    ({"kind": "blackout", "during": ""}, "a fault needs 'during'"),
    ({"kind": "blackout", "during": "grasp", "after": -1}, "after and seconds must be >= 0"),
])
def test_a_bad_fault_names_what_is_wrong(data: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Fault.from_mapping(data)


def test_a_fault_is_on_from_its_behaviours_first_start() -> None:
    faults = FaultInjector.of([{"kind": "blackout", "during": "position", "after": 0.5, "for": 1.0},
                               {"kind": "suction_loss", "during": "chassis_to_location", "after": 0.0, "seconds": 0.2}])
    assert not faults.active("blackout", 10.0)
    faults.behaviour_started(10.0, "grasp")
    faults.behaviour_started(12.0, "position")
    faults.behaviour_started(20.0, "position")  # the first start only
    assert [faults.active("blackout", t) for t in (12.4, 12.5, 13.4, 13.5, 20.6)] == [False, True, True, False,
                                                                                        False]
    faults.behaviour_started(30.0, "arm_to_configuration+chassis_to_location")  # a part of a combined behaviour
    assert faults.active("suction_loss", 30.1) and not faults.active("suction_loss", 30.2)
    assert [e["fault"] for e in faults.log] == ["blackout", "suction_loss"]


def test_an_unreachable_goal_fails_the_skill_at_its_start_saying_why() -> None:
    faults = FaultInjector.of([{"kind": "unreachable", "during": "position"}])
    assert faults.unreachable_for("position") and not faults.unreachable_for("grasp")
    with Episode("panel_installation") as ep:
        skill = registry.make("position", model=out_of_reach(load("mobile_manipulator")))
        skill.setup(ep.robot)
        with pytest.raises(SkillError, match="cannot plan to arm configuration 'installation': target .* outside"):
            skill.start({"slot": 0})


def test_a_blackout_leaves_the_robot_only_its_force_sensor() -> None:
    with Episode("panel_installation") as ep:
        ep.reset(Subject.draw(0, 1).plain(), seed=1)
        ep.faults = FaultInjector.of([{"kind": "blackout", "during": "grasp", "after": 0.0, "for": 0.5}])
        world = SimWorld(ep, Observability.everything(ep.relation_kinds))
        ep.step_physics(240)
        seen, _ = world.perceive()
        assert len(seen.graph.entities) > 1
        ep.behaviour_started("grasp")
        ep.step_physics(12)
        dark, variables = world.perceive()
        assert dark.graph.entities <= {"robot"} and not dark.graph.relations
        assert variables["worker_robot_distance"] > 0  # the separation sensors are other devices
        ep.step_physics(240)
        again, _ = world.perceive()
        assert len(again.graph.entities) > 1


def test_a_suction_loss_drops_what_the_cup_holds() -> None:
    with Episode("panel_installation") as ep:
        ep.reset(Subject.draw(0, 1).plain(), seed=1)
        ep.faults = FaultInjector.of([{"kind": "suction_loss", "during": "position", "after": 0.0, "for": 0.5}])
        ep.robot.vacuum_failed = False
        ep.behaviour_started("position")
        ep.step_physics(2)
        assert ep.robot.vacuum_failed and not ep.robot.suction_holding()
        ep.step_physics(240)
        assert not ep.robot.vacuum_failed


@pytest.mark.parametrize("text, fault", [
    ("suction_loss:position", Fault("suction_loss", "position")),
    ("suction_loss:position:2.0", Fault("suction_loss", "position", 2.0)),
    ("blackout:grasp:0:5", Fault("blackout", "grasp", 0.0, 5.0)),
])
def test_a_fault_from_the_command_line(text: str, fault: Fault) -> None:
    assert Fault.parse(text) == fault
    assert Fault.from_mapping(fault.describe()) == fault


@pytest.mark.parametrize("text, message", [
    ("suction_loss", r"fault 'suction_loss': expected KIND:DURING\[:AFTER\[:SECONDS\]\]"),
    ("suction_loss:position:soon", "fault 'suction_loss:position:soon': AFTER must be seconds"),
    ("suction_loss:position:1:long", "SECONDS must be seconds"),
    ("quake:position", "unknown fault kind 'quake'"),
    ("blackout::1", "expected KIND:DURING"),
])
def test_a_bad_fault_on_the_command_line_names_the_text(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Fault.parse(text)


@pytest.mark.parametrize("max_attempts", [1, 3])
def test_an_unreachable_position_is_given_up_and_ends_as_a_skill_failure_at_once(max_attempts: int) -> None:
    policy = shipped("policy.yaml")
    compiled = compile_for(policy, shipped("guards.yaml"), None, max_attempts=max_attempts)
    summary = RunSummary()
    result = run_episode(compiled, subject=Subject.draw(610, 8900), seed=8900, faults=[Fault("unreachable", "position")],
                         idle_stop=IDLE_STOP, log_sink=summary)
    events = [e for e in result.events if e["behaviour"] == "position"]
    failed = [e for e in events if e["event"] == "skill_failed"]
    assert [e["event"] for e in events] == ["skill_started", "skill_failed"] * max_attempts + ["gave_up"]
    message = failed[-1]["detail"]
    assert "cannot plan to arm configuration 'installation'" in message
    gave_up = events[-1]
    assert gave_up["detail"] == (f"gave up on position(slot=0) after {max_attempts} failed "
                                 f"attempt{'s' if max_attempts > 1 else ''}: {message}")
    assert (gave_up["goal"], gave_up["attempts"], gave_up["message"]) == ({"slot": 0}, max_attempts, message)
    outcome = result.outcome
    assert (outcome["success"], outcome["reason"]) == (False, "skill_failure")
    assert (outcome["skill"], outcome["goal"], outcome["attempts"], outcome["message"]) == (
        "position", {"slot": 0}, max_attempts, message)
    # It ends when the executive gives up: one retry delay per further attempt after the first failure, well before
    # the idle stop would have ended it as a deadlock.
    assert result.sim_time - failed[0]["t"] <= (max_attempts - 1) * DEFAULT_RETRY_DELAY + 0.1 < IDLE_STOP
    cls, why = summary.classify({**outcome, "t": result.sim_time})
    assert cls == "skill_failure"
    assert why.startswith(f"gave up on position(slot=0) after {max_attempts} failed attempt(s)")


class _Failing:
    """A world that only records how it was failed."""

    entities: tuple = ()

    def __init__(self) -> None:
        self.failed: list[tuple[str, dict]] = []

    def fail(self, reason: str, **details: object) -> None:
        self.failed.append((reason, details))


@pytest.mark.parametrize("goal, plain", [({}, {}), ({"slot": 1}, {"slot": 1}),
                                         ({"slot": np.int64(2), "where": Path("wall")}, {"slot": 2, "where": "wall"})])
def test_a_site_view_ends_the_episode_when_the_executive_gives_up(goal: dict, plain: dict) -> None:
    world = _Failing()
    SiteView(world, Observability(()), ()).give_up("pick", goal, 3, "pick: out of reach")
    assert world.failed == [("skill_failure", {"skill": "pick", "goal": plain, "attempts": 3,
                                               "message": "pick: out of reach"})]
    assert all(type(v) is type(plain[k]) for k, v in world.failed[0][1]["goal"].items())
