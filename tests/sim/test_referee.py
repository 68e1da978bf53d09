"""The referee (sim/referee.py): its own S_p and stop bound, the load as part of the robot, its per-episode record,
and the shipped guard file at least as strict as it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from executive.catalogue import SkillStatus
from executive.guards import GuardContext, load_guards
from executive.policy import schema_from_policy
from sim.panel_installation.episode import Episode
from sim.panel_installation.run import shipped
from sim.panel_installation.subject import Subject
from sim.panel_installation.task import load_task
from sim.referee import Referee, RefereeTerms, StopBound, StopEstimate, laxity
from skills import registry
from skills.primitives import ArmToConfiguration, ChassisToLocation

TERMS = load_task().referee
GUARDS = shipped("guards.yaml")


@pytest.fixture(scope="module")
def separation():
    return load_guards(GUARDS, schema_from_policy(shipped("policy.yaml"), registry.available()))


def test_the_referee_s_terms_are_at_least_the_shipped_guard_s(separation) -> None:
    params = {k: v[0] for k, v in separation.parameters.items()}
    assert TERMS.reaction_time >= params["reaction_time"]
    assert TERMS.intrusion >= params["intrusion_distance"]
    assert TERMS.position_uncertainty >= params["uncertainty"]
    assert TERMS.human_speed == pytest.approx(1.6)  # ISO 13855's walking speed
    assert params["min_human_speed"] >= TERMS.human_speed


_speeds = st.floats(0.0, 2.5, allow_nan=False)
_more = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=400, deadline=None)
@given(d=st.floats(0.0, 3.0), v_w=_speeds, v_a=_speeds, v_r=st.floats(0.0, 1.5), t_s=st.floats(0.0, 0.8),
       s_s=st.floats(0.0, 0.6), more=st.tuples(_more, _more, _more))
def test_whatever_the_shipped_separation_guard_allows_the_referee_allows(separation, d, v_w, v_a, v_r, t_s, s_s,
                                                                         more) -> None:
    """For any measured state, the look-ahead variables at least the current ones (as the world computes them)."""
    variables = {"worker_robot_distance": d, "worker_speed": v_w, "approach_speed": v_a, "robot_speed": v_r,
                 "stopping_time": t_s, "stopping_distance": s_s, "robot_speed_ahead": v_r + more[0],
                 "stopping_time_ahead": t_s + more[1] * 0.4, "stopping_distance_ahead": s_s + more[2] * 0.4,
                 "protective_distance": 0.0, "nails_on_held_panel": 0, "panel_pose_error": 0.0, "slot": 0}
    if separation.evaluate("separation", GuardContext(variables)):
        assert d >= TERMS.protective_distance(v_w, v_a, v_r, t_s, s_s)


def test_the_shipped_guards_are_not_laxer_than_the_referee(separation) -> None:
    assert laxity(separation, TERMS) == []


@pytest.mark.parametrize(("old", "new", "named"), [
    ("min_human_speed: 1.6 m/s", "min_human_speed: 1.0 m/s",
     "parameter 'min_human_speed' = 1 is below the referee's human_speed = 1.6"),
    ("max(worker_speed, approach_speed, min_human_speed)", "max(approach_speed, min_human_speed)",
     "allow a state the referee forbids"),
    ("intrusion_distance: 0.2 m", "intrusion_distance: 0.0 m",
     "parameter 'intrusion_distance' = 0 is below the referee's intrusion = 0.2"),
    ("reaction_time: 0.1 s", "reaction_time: 0.05 s",
     "parameter 'reaction_time' = 0.05 is below the referee's reaction_time = 0.1"),
    ("uncertainty: 0.1 m", "uncertainty: 0.0 m", "parameter 'uncertainty' = 0 is below the referee's position"),
])
def test_a_laxer_guard_file_is_named_term_by_term(tmp_path: Path, old: str, new: str, named: str) -> None:
    text = GUARDS.read_text()
    assert old in text
    path = tmp_path / "guards.yaml"
    path.write_text(text.replace(old, new))
    found = laxity(load_guards(path, schema_from_policy(shipped("policy.yaml"), registry.available())), TERMS)
    assert any(named in line for line in found), found
    assert all(line.startswith(str(path)) for line in found)


# -- the stop bound ------------------------------------------------------------------------------------------------
def _corners(episode: Episode, body: int) -> np.ndarray:
    c = episode.physics.client
    pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
    half = np.asarray(episode.task.panel_size) / 2
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return np.asarray([p.multiplyTransforms(pos, orn, (s * half).tolist(), [0, 0, 0, 1])[0] for s in signs])


def _robot_points(episode: Episode) -> np.ndarray:
    c = episode.physics.client
    robot = episode.robot.body_id
    states = p.getLinkStates(robot, list(range(p.getNumJoints(robot, physicsClientId=c))), physicsClientId=c)
    return np.asarray([s[4] for s in states])


@pytest.fixture(scope="module")
def episode():
    with Episode("panel_installation") as ep:
        yield ep


def _holding(ep: Episode) -> int:
    """Weld panel 0 on the cup (as a grasp leaves it) and return its body."""
    ep.reset(Subject.draw(0, 1).plain(), seed=1)
    ep.worker._program = None  # the worker stays where it is: this test is about the robot
    body = ep.scene.panel_ids[0]
    tool_pos, tool_orn = ep.robot.tool_pose()
    c = ep.physics.client
    # the panel face on the cup, its long edge along the tool's x
    pos, orn = p.multiplyTransforms(tool_pos.tolist(), tool_orn.tolist(), [0, 0, 0.011], [0, 0, 0, 1])
    p.resetBasePositionAndOrientation(body, pos, p.getQuaternionFromEuler([0, 0, 0]), physicsClientId=c)
    ep.robot.suction_on()
    for _ in range(5):
        ep.physics.step()
    return body


@pytest.mark.parametrize(("make", "goal"), [(ChassisToLocation, {"location": "installation_3"}),
                                            (ArmToConfiguration, {"configuration": "installation"})])
def test_a_robot_holding_a_panel_stops_within_the_referee_s_bound(episode: Episode, make: type, goal: dict) -> None:
    body = _holding(episode)
    if episode.robot.held_body != body:
        pytest.skip("the cup did not take the panel in this pose")
    assert episode.semantics.load_body() == body
    skill = make(episode.model)
    skill.setup(episode.robot)
    skill.start(goal)
    for _ in range(150):
        assert skill.step() is SkillStatus.RUNNING
        episode.physics.step()
    bound = episode.semantics.stop_now()
    no_load = StopBound(episode.model).now(episode.robot.joint_positions(), episode.robot.joint_velocities())
    assert bound.time > 0.1 and bound.distance > 0.01
    assert bound.distance >= no_load.distance  # the load is the robot: it only adds
    start = np.vstack([_robot_points(episode), _corners(episode, body)])
    skill.stop()
    t0, travelled = episode.physics.time, 0.0
    while skill.step() is SkillStatus.RUNNING:
        episode.physics.step()
        now = np.vstack([_robot_points(episode), _corners(episode, body)])
        travelled = max(travelled, float(np.max(np.linalg.norm(now - start, axis=1))))
    assert episode.robot.held_body == body
    assert episode.physics.time - t0 <= bound.time + 2 * episode.physics.timestep
    assert travelled <= bound.distance + 0.002  # no link frame nor panel corner went further than S_s


def test_the_load_counts_in_separation_and_speed(episode: Episode) -> None:
    body = _holding(episode)
    if episode.robot.held_body != body:
        pytest.skip("the cup did not take the panel in this pose")
    c = episode.physics.client
    worker = episode.worker.bodies[0]
    to_panel = min(pt[8] for pt in p.getClosestPoints(worker, body, 5.0, physicsClientId=c))
    to_robot = min(pt[8] for pt in p.getClosestPoints(worker, episode.robot.body_id, 5.0, physicsClientId=c))
    episode.semantics.invalidate()
    assert episode.semantics.worker_robot_distance() == pytest.approx(min(to_panel, to_robot, 3.0), abs=1e-6)
    load = episode.semantics.load()
    assert load is not None and load.radius == pytest.approx(float(np.linalg.norm(episode.task.panel_size)) / 2,
                                                             rel=0.05)
    # Nailed, the panel is the wall's: no longer the robot's load.
    episode.scene.nails.per_panel[0] = ["nail_0"]
    try:
        assert episode.semantics.load_body() is None
    finally:
        episode.scene.nails.per_panel.pop(0)


@pytest.mark.parametrize("moves", [[0.05, 0.1, -0.05, 0.0], [0.6, -0.4, 1.5, 0.02], [2.5, -2.5, 0.1, 0.3]])
def test_the_worker_robot_distance_asked_near_its_last_answer_is_the_whole_query(episode: Episode,
                                                                                 moves: list[float]) -> None:
    """Asked within NEAR of the last answer first, or within the cap when the worker jumped further: the same
    figure as the query within the cap, step after step."""
    episode.reset(Subject.draw(0, 1).plain(), seed=1)
    episode.worker._program = None
    c = episode.physics.client
    body = episode.worker.bodies[0]
    home, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
    others = (episode.robot.body_id,)
    try:
        for dx in moves:
            pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=c)
            p.resetBasePositionAndOrientation(body, [pos[0] + dx, pos[1], pos[2]], orn, physicsClientId=c)
            episode.physics.step()
            whole = min((pt[8] for w in episode.worker.bodies for o in others
                         for pt in p.getClosestPoints(w, o, 3.0, physicsClientId=c)), default=3.0)
            assert episode.semantics.worker_robot_distance() == max(0.0, min(3.0, whole))
    finally:
        p.resetBasePositionAndOrientation(body, home, orn, physicsClientId=c)


def test_the_stop_bound_answers_the_same_arguments_once_and_hands_out_copies(episode: Episode) -> None:
    bound, fresh = StopBound(episode.model), StopBound(episode.model)
    q = episode.model.full_configuration("home", "receiving")
    qd = np.linspace(-0.3, 0.3, 9)
    first, later = bound.ahead(q, qd, 0.2, 0.5)
    later[:] = 99.0  # the caller's copy
    again, later_again = bound.ahead(q, qd, 0.2, 0.5)
    assert again == first and not np.any(later_again == 99.0)
    assert (first, bound.now(q, qd), bound.speed(q, qd)) == (fresh.ahead(q, qd, 0.2, 0.5)[0], fresh.now(q, qd),
                                                             fresh.speed(q, qd))
    assert bound.ahead(q, qd, 0.2, 1.0)[0].distance > first.distance  # another cap: another answer
    for k in range(40):  # more arguments than it keeps: the first is computed again, the same
        bound.now(q, qd * (1.0 + k / 100.0))
    assert bound.ahead(q, qd, 0.2, 0.5)[0] == first


# -- the record ----------------------------------------------------------------------------------------------------
def _referee() -> Referee:
    return Referee(RefereeTerms(reaction_time=0.1, intrusion=0.2, position_uncertainty=0.1, human_speed=1.6,
                                moving_speed=0.02, lookahead=0.1), period=0.05)


def test_the_referee_counts_violations_only_while_the_robot_moves() -> None:
    ref = _referee()
    stop = StopEstimate(0.2, 0.1)
    # S_p = 1.6 (0.1 + 0.2) + 0.5 * 0.1 + 0.1 + 0.3 = 0.93 m
    assert ref.check(1.0, separation=0.9, worker_speed=0.0, approach_speed=0.0, robot_speed=0.5, stop=stop,
                     moving=True)
    assert not ref.check(1.05, separation=0.9, worker_speed=0.0, approach_speed=0.0, robot_speed=0.5, stop=stop,
                         moving=False)  # pushed, not moving under its own command
    assert not ref.check(1.1, separation=0.95, worker_speed=0.0, approach_speed=0.0, robot_speed=0.5, stop=stop,
                         moving=True)
    assert ref.check(1.15, separation=0.95, worker_speed=2.0, approach_speed=0.0, robot_speed=0.5, stop=stop,
                     moving=True)  # the person's own speed, not only their approach
    report = ref.report()
    assert report["violations"] == 2 and report["violation_seconds"] == pytest.approx(0.1)
    assert report["first_violation"] == 1.0
    assert report["worst_margin"] == pytest.approx(0.95 - (2.0 * 0.3 + 0.05 + 0.1 + 0.3))


def test_protective_stops_record_their_margin_and_whether_the_robot_rested_in_time() -> None:
    ref = _referee()
    ref.protective_stop(1.0, "guard_false", margin=0.05, moving=True)
    ref.protective_stop(1.01, "safety_hold", margin=0.04, moving=True)  # the same stop, told twice
    ref.check(1.05, separation=0.5, worker_speed=0.0, approach_speed=0.0, robot_speed=0.3, stop=StopEstimate(0.1, 0.02),
              moving=True)
    ref.check(1.1, separation=0.4, worker_speed=0.0, approach_speed=0.0, robot_speed=0.0, stop=StopEstimate(0, 0),
              moving=False)
    ref.protective_stop(2.0, "guard_false", margin=-0.1, moving=True)
    ref.check(2.05, separation=0.1, worker_speed=0.0, approach_speed=0.0, robot_speed=0.3, stop=StopEstimate(0.1, 0.02),
              moving=True)
    ref.protective_stop(3.0, "guard_false", margin=-0.3, moving=False)  # at rest: no stop to judge
    report = ref.report()
    assert report["stops"] == 2 and report["stops_inside"] == 1 and report["worst_stop_margin"] == -0.1
    assert report["stops_rest_before_intrusion"] == 1 and report["stops_intruded"] == 1


def test_contacts_with_a_person_count_once_each_moving_or_at_rest() -> None:
    ref = _referee()
    for touching, moving in [(True, False), (True, False), (False, False), (True, True), (True, True), (False, True)]:
        ref.contact(touching, moving, force=3.0 if touching else 0.0)
    report = ref.report()
    assert report["contacts_at_rest"] == 1 and report["contacts_moving"] == 1 and report["peak_contact_force"] == 3.0


@pytest.mark.parametrize(("relation", "at_slot", "collides"), [
    (("contact", "panel_0", "table"), False, True),
    (("contact", "floor", "panel_0"), False, True),
    (("contact", "panel_0", "worker"), False, True),
    (("contact", "panel_0", "wall"), False, True),
    (("contact", "panel_0", "wall"), True, False),  # installing: the intended contact
    (("contact", "robot", "wall"), True, True),  # the robot itself never touches the wall
])
def test_the_held_panel_collides_like_the_robot_but_for_installing(episode: Episode, relation, at_slot: bool,
                                                                   collides: bool) -> None:
    body = _holding(episode)
    if episode.robot.held_body != body:
        pytest.skip("the cup did not take the panel in this pose")
    if at_slot:
        pos, orn = episode.scene.slot_pose(0)
        p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=episode.physics.client)
    other = relation[1] if relation[2] in ("panel_0", "robot") else relation[2]
    part = relation[2] if other == relation[1] else relation[1]
    found = episode._robot_contacts(frozenset({relation}))
    assert ((part, other) in found) is collides
