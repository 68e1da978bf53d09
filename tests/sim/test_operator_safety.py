"""The safety layer under the demonstration operators: a call that would drive the robot into the worker is held
at rest (and recorded), whoever made it."""
from __future__ import annotations

import numpy as np
import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import SkillRunner
from sim.panel_installation.worker import Subject


def _worker_close(ep: Episode, within: float = 0.35, limit: float = 40.0) -> None:
    while ep.semantics.worker_robot_distance() > within:
        assert ep.time < limit, "the worker never came close to the robot"
        ep.step_physics(8)


@pytest.mark.parametrize("call", [("position", {"slot": 0}), ("arm_to_configuration", {"configuration": "home"})])
def test_a_call_towards_a_close_worker_is_held(call: tuple[str, dict]) -> None:
    with Episode("panel_installation") as ep:
        ep.reset(Subject.draw(0, 1).plain(), seed=1)
        _worker_close(ep)
        runner = SkillRunner(ep)
        assert runner.safety is not None
        events: list[tuple[str, str, str]] = []
        runner.safety.on_event = lambda *event: events.append(event)
        q0 = ep.robot.joint_positions()
        runner.call(call)
        ep.step_physics(24)  # 0.1 s
        # The governor first slows the robot to its lowest speed; at none does the separation hold: a hold.
        assert events and events[0] == ("safety_speed", call[0], "speed override 1 -> 0.125"), events
        holds = [e for e in events if e[0] != "safety_speed"]
        assert holds and holds[0][0] == "safety_hold" and holds[0][1] == call[0]
        assert "separation: false" in holds[0][2]
        ep.step_physics(120)
        if ep.semantics.worker_robot_distance() < 1.0:  # still close: still held, at rest
            assert runner.active is not None and runner.active.held
            assert np.max(np.abs(ep.robot.joint_positions() - q0)) < 0.05
        outcome = ep.outcome()
        assert outcome.reason.value not in ("collision", "safety_stop")
        assert outcome.details["safety_violations"] == 0


def test_without_the_layer_the_same_call_moves_at_once() -> None:
    with Episode("panel_installation") as ep:
        ep.reset(Subject.draw(0, 1).plain(), seed=1)
        _worker_close(ep)
        runner = SkillRunner(ep, safety=False)
        q0 = ep.robot.joint_positions()
        runner.call(("position", {"slot": 0}))
        ep.step_physics(48)
        assert np.max(np.abs(ep.robot.joint_positions() - q0)) > 0.01
