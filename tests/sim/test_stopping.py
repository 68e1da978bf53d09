"""The simulated robot reports its stopping time and distance from its measured state, the world's SSM monitor
uses them in S_p, and a worker who walks straight at the positioning robot does not catch it moving inside the
protective separation distance."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from executive.catalogue import SkillStatus
from robot_models.model import RobotModel
from sim.panel_installation.robot import SimRobot
from sim.panel_installation.run import compile_for, run_episode, shipped
from sim.panel_installation.subject import Subject
from sim.panel_installation.task import TaskError, load_task
from sim.physics import Physics
from sim.referee import RefereeTerms
from skills.primitives import ArmToConfiguration, ChassisToLocation
from skills.skill import Skill

PANELS_TASK = Path(__file__).resolve().parents[2] / "sim" / "panel_installation" / "panel_installation.yaml"

def _moving(physics: Physics, model: RobotModel, skill: Skill, goal: dict, steps: int) -> SimRobot:
    robot = SimRobot(physics, model, "receiving", "home" if isinstance(skill, ArmToConfiguration) else "receiving")
    skill.setup(robot)
    skill.start(goal)
    for _ in range(steps):
        assert skill.step() is SkillStatus.RUNNING
        physics.step()
    return robot


def _link_positions(robot: SimRobot) -> np.ndarray:
    c = robot.physics.client
    states = p.getLinkStates(robot.body_id, list(range(p.getNumJoints(robot.body_id, physicsClientId=c))),
                             physicsClientId=c)
    return np.asarray([s[4] for s in states])


def test_at_rest_the_robot_stops_in_no_time_and_no_distance(physics: Physics, model: RobotModel) -> None:
    robot = SimRobot(physics, model, "receiving", "receiving")
    assert robot.stopping() == (0.0, 0.0)
    physics.step(240)  # holding still under gravity: joint velocities of ~1e-5
    time, distance = robot.stopping()
    assert 0.0 <= time < 0.01 and 0.0 <= distance < 1e-4


@pytest.mark.parametrize(("make", "goal"), [(ChassisToLocation, {"location": "installation_3"}),
                                            (ArmToConfiguration, {"configuration": "installation"})])
def test_moving_the_robot_stops_within_what_it_reports(physics: Physics, model: RobotModel, make: type,
                                                       goal: dict) -> None:
    skill = make(model)
    robot = _moving(physics, model, skill, goal, 150)
    robot.stopping()  # a first sample: the next one estimates the acceleration (the skill is still speeding up)
    assert skill.step() is SkillStatus.RUNNING
    physics.step()
    time, distance = robot.stopping()
    assert time > 0.1 and distance > 0.01
    start = _link_positions(robot)
    skill.stop()
    t0, travelled = physics.time, 0.0
    while skill.step() is SkillStatus.RUNNING:
        physics.step()
        travelled = max(travelled, float(np.max(np.linalg.norm(_link_positions(robot) - start, axis=1))))
    assert skill.at_rest and "stopped" in skill.feedback_message
    assert physics.time - t0 <= time + 2 * physics.timestep  # at rest (as the skill measures it) in T_s
    assert travelled <= distance + 0.002  # and no link frame travelled further than S_s (2 mm: tracking lag)
    assert robot.stopping()[1] < 1e-3


def test_protective_distance_is_iso_ts_15066_with_the_referee_s_terms() -> None:
    terms = load_task().referee
    t_r, c_z = terms.reaction_time, terms.intrusion + terms.position_uncertainty
    # S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r, v_h = max(worker speed, approach speed, floor)
    assert terms.protective_distance(2.0, 1.2, 0.5, 0.35, 0.09) == pytest.approx(2.0 * (t_r + 0.35) + 0.5 * t_r + 0.09 + c_z)
    assert terms.protective_distance(0.5, 1.9, 0.5, 0.35, 0.09) == pytest.approx(1.9 * (t_r + 0.35) + 0.5 * t_r + 0.09 + c_z)
    assert terms.protective_distance(0.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(terms.human_speed * t_r + c_z)
    slow = RefereeTerms(reaction_time=0.1, intrusion=0.0, position_uncertainty=0.05, human_speed=1.0,
                        moving_speed=0.02, lookahead=0.1)
    assert slow.protective_distance(0.2, 0.1, 0.0, 0.0, 0.0) == pytest.approx(1.0 * 0.1 + 0.05)  # v_h's floor


@pytest.mark.parametrize(("insert", "said"), [
    ("  stopping_time: 0.3\n", r"unknown key 'stopping_time' in 'referee'; expected one of human_speed, intrusion, "),
    ("  reaction_tme: 0.3\n", r"unknown key 'reaction_tme' in 'referee' \(did you mean 'reaction_time'\?\); "
                              r"expected one of human_speed, intrusion, ")])
def test_a_task_file_may_not_type_what_the_referee_does_not_read(tmp_path: Path, insert: str, said: str) -> None:
    text = PANELS_TASK.read_text()
    path = tmp_path / "task.yaml"
    path.write_text(text.replace("  reaction_time: 0.1 ", insert + "  reaction_time: 0.1 ", 1))
    line = path.read_text().splitlines().index(insert.rstrip("\n")) + 1
    with pytest.raises(TaskError, match=rf"task.yaml:{line}: {said}"):
        load_task(path)


def test_a_task_file_with_the_old_safety_section_is_told_of_the_referee(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(PANELS_TASK.read_text().replace("referee:", "safety:", 1))
    with pytest.raises(TaskError, match=r"key 'safety' is no longer read: the world's judge of speed and separation"):
        load_task(path)


def test_the_worker_walking_at_the_positioning_robot_finds_it_stopped(tmp_path: Path) -> None:
    """S_p holds the robot's own stop (up to ~0.9 s at its stop limits, 0.6 m/s^2 for the chassis), so a worker who
    walks into the positioning robot's path (subject 4, seed 11, intruding during position) finds the robot at rest
    when they reach it. A fixed stopping time of 0.3 s would trip the guard at about 1 m with the chassis at 0.6 m/s,
    which takes a second to stop at its motion limits."""
    subject = Subject.draw(4, 11, "panel_first").plain().with_overrides(intrude_during="position", intrude_delay=0.3,
                                                                        intrude_for=2.0)
    log = tmp_path / "intruder.jsonl"
    run_episode(compile_for(shipped("policy.yaml"), shipped("guards.yaml"), None), subject=subject, seed=11,
                log_path=log, idle_stop=20.0)
    records = [json.loads(line) for line in log.read_text().splitlines()]
    outcome = records[-1]
    assert outcome["kind"] == "outcome" and outcome["safety_violations"] == 0, outcome
    assert outcome["reason"] != "safety_stop" and outcome["min_safety_margin"] > 0
    halted = [r for r in records if r["kind"] == "event" and r["event"] in ("guard_false", "safety_hold",
                                                                           "safety_speed")]
    # the worker did come at it; the guards slowed or stopped it
    assert halted and halted[0]["behaviour"] == "position", halted[:3]
    ticks = [r for r in records if r["kind"] == "tick"]
    assert all({"stopping_time", "stopping_distance", "stopping_time_ahead", "stopping_distance_ahead",
                "robot_speed_ahead"} <= set(t["variables"]) for t in ticks)
    moving = [t for t in ticks if t["variables"]["robot_speed"] > 0.05]  # the governor slows it near the worker
    assert moving and all(0.05 < t["variables"]["stopping_time"] < 0.95 for t in moving)  # 0.5 / 0.6 + 0.03 s
