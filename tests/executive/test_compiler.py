"""The compiled tree, ticked against a fake world with fake skills: the status of every node that matters.

Legend per tick: decision (from the observation), then the expected status of the nodes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pytest
from py_trees.common import Status

from executive.catalogue import SkillInfo, SkillStatus, StaticCatalogue
from executive.compiler import Activity, ExecutiveContext, compile_tree, guard_schema
from executive.esec import ESECModel
from executive.guards import load_guards
from executive.learning import learn_model
from executive.observability import Observability, PerceptibleRule
from executive.observation import Observation
from executive.recording import read_recording
from executive.runtime import Runtime, RunLogWriter
from executive.world import Vocabulary
from skills.registry import SkillRegistry
from tests.demo_builder import write_demo

PERCEPTION = Observability((PerceptibleRule("contact"), PerceptibleRule("attached", ("robot", "panel"))))
GUARDS = Path(__file__).resolve().parents[2] / "policies" / "panel_installation" / "guards.yaml"
SAFE = {"worker_robot_distance": 3.0, "robot_speed": 0.0, "worker_speed": 0.0, "approach_speed": 0.0,
        "stopping_time": 0.0, "stopping_distance": 0.0, "robot_speed_ahead": 0.0, "stopping_time_ahead": 0.0,
        "stopping_distance_ahead": 0.0, "nails_on_held_panel": 0}
SKILLS = SkillRegistry()
"""The installed skills: what the demonstration's skills move (the tests make fake ones with ``skill_factory``)."""


class FakeSkill:
    """Takes ``cycles`` control cycles; ``stop()`` brakes for ``brake`` cycles; can be told to fail."""

    def __init__(self, name: str, cycles: int = 20, brake: int = 5, fail: bool = False) -> None:
        self.name = name
        self.cycles, self.brake, self.fail = cycles, brake, fail
        self.status: SkillStatus | None = None
        self.feedback_message = ""
        self.at_rest = True
        self.starts: list[Mapping[str, Any]] = []
        self.stops = 0

    def setup(self, robot: object) -> None:
        pass

    def start(self, goal: Mapping[str, Any]) -> None:
        self.starts.append(dict(goal))
        self.status, self.at_rest, self._left, self._braking = SkillStatus.RUNNING, False, self.cycles, None

    def step(self) -> SkillStatus:
        assert self.status is not None
        if self._braking is not None:
            self._braking -= 1
            if self._braking <= 0:
                self.status, self.at_rest, self.feedback_message = SkillStatus.FAILURE, True, "stopped"
            return self.status
        self._left -= 1
        if self._left <= 0:
            self.at_rest = True
            self.status = SkillStatus.FAILURE if self.fail else SkillStatus.SUCCESS
            self.feedback_message = "no panel at the cup" if self.fail else "done"
        return self.status

    def stop(self) -> None:
        self.stops += 1
        self._braking = self.brake


class FakeWorld:
    control_period = 1.0 / 240.0
    robot = object()
    finished = False

    def __init__(self, vocabulary: Vocabulary) -> None:
        self.vocabulary = vocabulary
        self.time = 0.0
        self.relations: frozenset = frozenset()
        self.observed: list[str] | None = None
        self.variables = dict(SAFE)
        self.gave_up: list[tuple[str, dict[str, Any], int, str]] = []

    def give_up(self, behaviour: str, goal: Mapping[str, Any], attempts: int, message: str) -> None:
        """Told when the executive gives up on a behaviour (``World.give_up``): recorded, the episode goes on."""
        self.gave_up.append((behaviour, dict(goal), attempts, message))

    def show(self, relations: frozenset, observed: Iterable[str] | None = None, **variables: float) -> None:
        """What the robot perceives next: ``relations`` among ``observed`` (default: every entity in view)."""
        self.relations = relations
        self.observed = None if observed is None else list(observed)
        self.variables = {**SAFE, **variables}

    def perceive(self) -> tuple[Observation, Mapping[str, Any]]:
        return (Observation.build(self.time, self.relations, self.vocabulary, PERCEPTION, observed=self.observed),
                self.variables)

    def step(self) -> None:
        self.time += self.control_period

    def outcome(self) -> Mapping[str, Any]:
        return {"success": False, "reason": "incomplete"}

    def activity(self) -> str | None:
        return None


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[ESECModel, Vocabulary]:
    rec = read_recording(write_demo(tmp_path_factory.mktemp("demo") / "demo.jsonl"))
    return learn_model(rec)[0], rec.header.vocabulary


class Harness:
    def __init__(self, model: ESECModel, vocab: Vocabulary, *, max_attempts: int = 3,
                 **skill_options: Any) -> None:
        self.model = model
        self.world = FakeWorld(vocab)
        self.skills: dict[str, FakeSkill] = {}
        guards = load_guards(GUARDS, guard_schema(model, SKILLS.names()))
        self.compiled = compile_tree(model, guards, PERCEPTION, skills=SKILLS, max_attempts=max_attempts)

        def factory(name: str, robot_model: str) -> FakeSkill:
            self.skills[name] = FakeSkill(name, **skill_options.get(name, {}))
            return self.skills[name]

        self.runtime = Runtime(self.compiled, self.world, tick_hz=30.0, skill_factory=factory)
        self.nodes = {n.name: n for n in self.compiled.root.iterate()}

    def state(self, behaviour: str, after: bool = False) -> frozenset:
        t = next(t for t in self.model.robot_transitions if t.behaviour == behaviour)
        return self.model.states[t.target if after else t.source].graph.relations

    def tick(self, cycles: int | None = None) -> Status:
        status = self.runtime.tick()
        for _ in range(self.runtime.steps_per_tick if cycles is None else cycles):
            self.runtime.driver.step()
            self.world.step()
        return status

    def status(self, name: str) -> Status:
        return self.nodes[name].status


def test_the_tree_reads_like_the_policy(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo)
    act = h.nodes["act"]
    assert [c.name for c in act.children] == ["done?", "grasp", "position", "release", "reposition", "wait"]
    assert h.nodes["guard: separation (position)"].expression.startswith("(worker_robot_distance >=")
    assert h.nodes["guard: nailed_before_release (release)"].parent.name == "release"
    assert [c.name for c in h.nodes["grasp"].children] == ["decided: grasp", "grasp()"]
    names = [n.name for n in h.compiled.root.iterate()]
    assert len(names) == len(set(names))  # unique: the run log keys each node's status by its name


def test_decision_starts_the_skill_and_ambiguity_does_not_drop_it(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, grasp={"cycles": 100})
    h.world.show(h.state("grasp"))
    # tick 1: decision grasp -> decided: grasp SUCCESS, grasp RUNNING, wait not ticked, root RUNNING
    assert h.tick() == Status.RUNNING
    assert h.status("decided: grasp") == Status.SUCCESS
    assert h.status("grasp()") == Status.RUNNING
    assert h.status("wait") == Status.INVALID
    assert h.skills["grasp"].starts == [{}]
    # tick 2: the observation momentarily fits no candidate (a state no transition leads to) -> grasp keeps running
    h.world.show(h.state("release"))
    assert h.tick() == Status.RUNNING
    assert h.compiled.context.decision.behaviour == "wait"
    assert h.status("grasp()") == Status.RUNNING and h.status("wait") == Status.INVALID
    assert h.skills["grasp"].stops == 0
    # ticks until the skill succeeds: the event is logged and nothing owns the robot
    h.world.show(h.state("grasp", after=True))
    for _ in range(20):
        h.tick()
    assert [e["event"] for e in h.compiled.context.events] == ["skill_started", "skill_succeeded"]
    assert h.compiled.context.active is None
    assert h.status("wait") == Status.RUNNING


HALTED_AND_RESUMED = ["skill_started", "guard_false", "skill_halted", "skill_resumed"]
"""The events of a behaviour the separation guard halted once and that resumed."""


def test_a_guard_turning_false_halts_the_skill_and_the_tree_waits_then_resumes(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, position={"cycles": 200, "brake": 10})
    h.world.show(h.state("position"))
    assert h.tick() == Status.RUNNING and h.status("position()") == Status.RUNNING
    # The worker steps close: separation false -> guard FAILURE, skill halted, wait RUNNING, root RUNNING.
    h.world.show(h.state("position"), worker_robot_distance=0.4, robot_speed=0.5)
    assert h.tick() == Status.RUNNING
    assert h.status("position") == Status.FAILURE
    assert h.status("wait") == Status.RUNNING
    assert h.skills["position"].stops == 1
    assert h.compiled.context.activity is Activity.HALTED and h.compiled.context.active == "position"
    assert "separation" in h.nodes["wait"].feedback_message
    # The worker steps back: once the guard has held for the resume delay (0.5 s), position resumes (started
    # again from where the robot is), because the decision still selects it.
    h.world.show(h.state("position"))
    h.tick()
    assert h.status("position") == Status.FAILURE and "resuming position shortly" in h.nodes["wait"].feedback_message
    waited = 1
    while len(h.skills["position"].starts) == 1 and waited < 30:
        h.tick()
        waited += 1
    assert 15 <= waited <= 17  # 0.5 s at 30 Hz
    assert h.status("guard: separation (position)") == Status.RUNNING and h.status("position()") == Status.RUNNING
    assert len(h.skills["position"].starts) == 2
    assert [e["event"] for e in h.compiled.context.events] == HALTED_AND_RESUMED


def halted_position(demo: tuple[ESECModel, Vocabulary]) -> Harness:
    """A harness whose position was started, then halted by the separation guard (the worker stepped close)."""
    h = Harness(*demo, position={"cycles": 200, "brake": 10})
    h.world.show(h.state("position"))
    h.tick()
    h.world.show(h.state("position"), worker_robot_distance=0.4, robot_speed=0.5)
    h.tick()
    assert h.compiled.context.activity is Activity.HALTED
    return h


def assert_position_resumes(h: Harness) -> None:
    """Within 20 ticks position is started a second time and runs, after being halted once."""
    for _ in range(20):
        h.tick()
    assert len(h.skills["position"].starts) == 2 and h.status("position()") == Status.RUNNING
    assert [e["event"] for e in h.compiled.context.events] == HALTED_AND_RESUMED


def test_a_halted_behaviour_the_decision_no_longer_selects_is_abandoned(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = halted_position(demo)
    # Meanwhile the world moved on: the observation is now the release state. Position must not resume there.
    h.world.show(h.state("release"), worker_robot_distance=0.4)
    h.tick()
    assert h.status("decided: position") == Status.FAILURE
    assert h.compiled.context.active != "position"
    events = [(e["event"], e["behaviour"]) for e in h.compiled.context.events]
    assert events[-1] == ("skill_abandoned", "position")
    assert h.compiled.context.events[-1]["detail"].startswith("halted, and the decision is now ")
    for _ in range(15):
        h.tick()
    assert len(h.skills["position"].starts) == 1  # never resumed
    assert h.compiled.context.active is None


def test_a_halted_behaviour_whose_own_progress_is_observed_resumes(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = halted_position(demo)
    # Braking, the panel has already reached the wall: the state position brings about, not a new situation.
    h.world.show(h.state("position", after=True))
    h.tick()
    decision = h.compiled.context.decision
    assert decision is not None and decision.behaviour != "position" and "position" in decision.reached
    assert h.compiled.context.active == "position"
    assert_position_resumes(h)


def test_a_halted_behaviour_is_not_dropped_when_states_ruled_out_come_back_into_question(
        demo: tuple[ESECModel, Vocabulary]) -> None:
    h = halted_position(demo)
    everything = list(h.world.vocabulary.entities)
    at_cup = h.state("position")
    # Halted by the separation guard, the worker steps out of the camera's view, then the nail gun too. The
    # paper's rule would let s4 (the worker still holding the panel at the cup: wait) lead on as itself, the
    # candidates would map to different behaviours, and position would be abandoned. s4 was ruled out when the
    # worker let go; tracking keeps it out: the candidate is s5, where position was decided.
    for hidden in (["worker"], ["worker", "nail_gun"]):
        view = [e for e in everything if e not in hidden]
        h.world.show(frozenset(r for r in at_cup if r[1] in view and r[2] in view), observed=view,
                     worker_robot_distance=0.4)
        h.tick()
        decision = h.compiled.context.decision
        assert decision is not None and decision.dynamic == ("s5",) and decision.behaviour == "position"
    assert decision.reasons["s4"].startswith("dynamic: no successor of the last candidates (s5)")
    assert h.compiled.context.active == "position" and h.status("decided: position") == Status.SUCCESS
    # The worker is far again (the guard holds): position resumes.
    h.world.show(frozenset(r for r in at_cup if r[1] in view and r[2] in view), observed=view)
    assert_position_resumes(h)


def test_a_lost_grip_is_a_fault_that_stops_the_behaviour(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, position={"cycles": 200, "brake": 10})
    h.world.show(h.state("position"))
    h.tick()
    assert h.status("position()") == Status.RUNNING
    # attached(robot, panel_0) vanishes while position runs: nobody released it.
    held = h.state("position")
    h.world.show(frozenset(r for r in held if r[0] != "attached"))
    h.tick()
    events = [(e["event"], e["behaviour"]) for e in h.compiled.context.events]
    assert ("fault", "position") in events and ("skill_abandoned", "position") in events
    fault = next(e for e in h.compiled.context.events if e["event"] == "fault")
    assert fault["detail"] == "lost grip: attached(robot, panel_0) vanished without a release"
    assert h.skills["position"].stops == 1
    assert h.compiled.context.active is None


def test_a_halted_skill_brakes_to_rest_before_it_is_started_again(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, position={"cycles": 200, "brake": 30})
    h.world.show(h.state("position"))
    h.tick()
    h.world.show(h.state("position"), worker_robot_distance=0.4, robot_speed=0.5)
    h.tick(cycles=1)  # halted, braking takes 30 cycles
    h.world.show(h.state("position"))
    h.runtime.compiled.root.children[2].children[2].children[1].resume_delay = 0.0
    h.tick(cycles=1)
    assert h.status("position()") == Status.RUNNING
    assert "come to rest" in h.nodes["position()"].feedback_message
    assert len(h.skills["position"].starts) == 1
    for _ in range(5):
        h.tick()
    assert len(h.skills["position"].starts) == 2


def test_release_waits_for_the_nails(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo)
    h.world.show(h.state("release"), nails_on_held_panel=1)
    h.tick()
    assert h.compiled.context.decision.behaviour == "release"
    assert h.status("release") == Status.FAILURE and h.status("wait") == Status.RUNNING
    assert "nails_on_held_panel" in h.nodes["wait"].feedback_message
    assert "release" not in h.skills or h.skills["release"].starts == []
    h.world.show(h.state("release"), nails_on_held_panel=4)
    h.tick()
    assert h.status("release()") == Status.RUNNING


def test_a_start_guard_is_not_rechecked_while_the_behaviour_runs(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, release={"cycles": 100})
    h.world.show(h.state("release"), nails_on_held_panel=4)
    h.tick()
    assert h.status("release()") == Status.RUNNING
    # The cup let go: no held panel, so no nails on it. A precondition does not halt the running release.
    h.world.show(h.state("release"), nails_on_held_panel=0)
    h.tick()
    assert h.status("release()") == Status.RUNNING and h.skills["release"].stops == 0


@pytest.mark.parametrize("relations", [frozenset(), None], ids=["no match", "ambiguous"])
def test_no_match_or_ambiguity_means_wait(demo: tuple[ESECModel, Vocabulary], relations: frozenset | None) -> None:
    h = Harness(*demo)
    if relations is None:
        # 3 of 4 nails seen: the 3-nail state (the worker acts) and the 4-nail state (release) both match.
        release = h.state("release")
        relations = frozenset(r for r in release if "nail_3" not in r)
    h.world.show(relations)
    assert h.tick() == Status.RUNNING
    assert h.compiled.context.decision.behaviour == "wait"
    assert h.status("wait") == Status.RUNNING
    assert all(s.starts == [] for s in h.skills.values())


def test_a_skill_failure_is_reported_and_not_repeated_blindly(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, grasp={"cycles": 3, "fail": True})
    h.world.show(h.state("grasp"))
    h.tick()
    for _ in range(5):
        h.tick()
    ctx = h.compiled.context
    assert [e["event"] for e in ctx.events] == ["skill_started", "skill_failed"]
    assert "no panel at the cup" in ctx.events[-1]["detail"]
    assert h.status("wait") == Status.RUNNING and "grasp failed" in h.nodes["wait"].feedback_message
    assert len(h.skills["grasp"].starts) == 1
    # A new observation of the same state is a new key frame: the robot may try again.
    h.world.show(frozenset())
    h.tick()
    h.world.show(h.state("grasp"))
    h.tick()
    assert len(h.skills["grasp"].starts) == 2


# -- a behaviour that keeps failing is given up ---------------------------------------------------------------------

GRASP_FAILED = "grasp: no panel at the cup"
"""The leaf's detail of the fake grasp's failure."""


def _events(h: Harness) -> list[tuple[str, str | None]]:
    return [(e["event"], e["behaviour"]) for e in h.compiled.context.events]


def _attempted(behaviour: str, times: int) -> list[tuple[str, str | None]]:
    return [("skill_started", behaviour), ("skill_failed", behaviour)] * times


@pytest.mark.parametrize("max_attempts", [1, 2, 3, 5])
def test_a_failing_behaviour_is_tried_max_attempts_times_then_given_up(demo: tuple[ESECModel, Vocabulary],
                                                                       max_attempts: int) -> None:
    h = Harness(*demo, max_attempts=max_attempts, grasp={"cycles": 3, "fail": True})
    h.world.show(h.state("grasp"))
    ctx = h.compiled.context
    # Tick 1 starts attempt 1, tick 2 sees it fail; tick 3: the tree does not start it again before the retry delay
    # (1 s = 30 ticks): the decision still grasp, decided: grasp FAILURE saying when it tries again, wait RUNNING.
    for _ in range(3):
        h.tick()
    if max_attempts > 1:
        assert ctx.decision.behaviour == "grasp"
        assert h.status("decided: grasp") == Status.FAILURE
        assert h.nodes["decided: grasp"].feedback_message.startswith("failed at this observation; trying again at t=")
        assert h.status("wait") == Status.RUNNING and "grasp failed" in h.nodes["wait"].feedback_message
    for _ in range(40 * max_attempts):
        h.tick()
    note = f"gave up on grasp() after {max_attempts} failed attempt{'s' if max_attempts > 1 else ''}: {GRASP_FAILED}"
    assert len(h.skills["grasp"].starts) == max_attempts
    assert _events(h) == _attempted("grasp", max_attempts) + [("gave_up", "grasp")]
    started = [e["t"] for e in ctx.events if e["event"] == "skill_started"]
    assert all(b - a >= 1.0 for a, b in zip(started, started[1:]))  # simulated seconds apart: the retry delay
    gave_up = ctx.events[-1]
    assert (gave_up["detail"], gave_up["goal"], gave_up["attempts"], gave_up["message"]) == (
        note, {}, max_attempts, GRASP_FAILED)
    assert h.world.gave_up == [("grasp", {}, max_attempts, GRASP_FAILED)]
    # Every later decision for grasp waits, saying why; nothing owns the robot.
    assert (ctx.decision.behaviour, ctx.decision.note) == ("wait", note)
    assert h.status("decided: grasp") == Status.FAILURE and h.status("wait") == Status.RUNNING
    assert h.nodes["wait"].feedback_message == note and ctx.active is None
    # A new key observation of the same state does not bring it back either.
    h.world.show(frozenset())
    h.tick()
    h.world.show(h.state("grasp"))
    h.tick()
    assert len(h.skills["grasp"].starts) == max_attempts and ctx.decision.note == note


def _fail_times(h: Harness, behaviour: str, times: int) -> None:
    """Tick until ``behaviour`` has failed ``times`` more times (each attempt a retry delay apart)."""
    ctx = h.compiled.context
    goal = len([e for e in ctx.events if e["event"] == "skill_failed"]) + times
    for _ in range(40 * times):
        if len([e for e in ctx.events if e["event"] == "skill_failed"]) == goal:
            return
        h.tick()
    raise AssertionError(f"{behaviour} did not fail {times} more time(s): {_events(h)}")


def test_a_success_resets_the_count(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, max_attempts=3, grasp={"cycles": 3, "fail": True})
    ctx = h.compiled.context
    h.world.show(h.state("grasp"))
    _fail_times(h, "grasp", 2)
    assert ctx.attempts.failures("grasp", {}) == 2
    # Attempt 3 succeeds: the count is forgotten.
    h.skills["grasp"].fail = False
    for _ in range(40):
        h.tick()
    assert _events(h) == _attempted("grasp", 2) + [("skill_started", "grasp"), ("skill_succeeded", "grasp")]
    assert ctx.attempts.failures("grasp", {}) == 0
    # Later it fails again: two failures do not give up (the third would).
    h.skills["grasp"].fail = True
    h.world.show(frozenset())
    h.tick()
    h.world.show(h.state("grasp"))
    _fail_times(h, "grasp", 2)
    assert "gave_up" not in [e for e, _ in _events(h)] and h.world.gave_up == []
    _fail_times(h, "grasp", 1)
    assert _events(h)[-1] == ("gave_up", "grasp")
    assert h.world.gave_up == [("grasp", {}, 3, GRASP_FAILED)]


def test_a_different_goal_counts_apart(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo, max_attempts=3, position={"cycles": 3, "fail": True})
    ctx = h.compiled.context
    failed = "position: no panel at the cup"
    h.world.show(h.state("position"), slot=0)
    _fail_times(h, "position", 2)
    h.world.show(h.state("position"), slot=1)
    _fail_times(h, "position", 2)
    assert h.skills["position"].starts == [{"slot": 0}] * 2 + [{"slot": 1}] * 2
    assert (ctx.attempts.failures("position", {"slot": 0}), ctx.attempts.failures("position", {"slot": 1})) == (2, 2)
    assert h.world.gave_up == []
    # The third failure at slot 0 gives up on slot 0 only.
    h.world.show(h.state("position"), slot=0)
    _fail_times(h, "position", 1)
    note = f"gave up on position(slot=0) after 3 failed attempts: {failed}"
    assert ctx.events[-1]["detail"] == note and h.world.gave_up == [("position", {"slot": 0}, 3, failed)]
    h.tick()
    assert (ctx.decision.behaviour, ctx.decision.note) == ("wait", note)
    # At slot 1 the executive still tries.
    h.world.show(h.state("position"), slot=1)
    for _ in range(40):
        h.tick()
    assert h.skills["position"].starts[-1] == {"slot": 1} and len(h.skills["position"].starts) == 6


def _end_halted(h: Harness) -> None:
    h.world.show(h.state("position"))
    h.tick()
    h.world.show(h.state("position"), worker_robot_distance=0.4, robot_speed=0.5)
    h.tick()


def _end_running(h: Harness) -> None:
    h.world.show(h.state("position"))
    h.tick()


def _end_failed(h: Harness) -> None:
    h.world.show(h.state("grasp"))
    for _ in range(6):
        h.tick()


@pytest.mark.parametrize("ending", [_end_halted, _end_running, _end_failed], ids=["halted", "running", "failed"])
def test_a_reset_policy_starts_the_next_episode_clean(demo: tuple[ESECModel, Vocabulary], ending: Any) -> None:
    # Episode 1 ends mid-way: position halted by a guard while holding the panel / position still running, holding
    # the panel / grasp failed (blocked at its key frame).
    h = Harness(*demo, position={"cycles": 200, "brake": 10}, grasp={"cycles": 3, "fail": True})
    ending(h)
    assert h.compiled.context.events and h.compiled.context.decision is not None
    h.compiled.reset()
    # The context is as compiled, every node INVALID; the policy is the same.
    assert h.compiled.context == ExecutiveContext()
    assert {n.name: n.status for n in h.compiled.root.iterate()} == {n: Status.INVALID for n in h.nodes}
    assert h.compiled.branches.keys() == {"grasp", "position", "release", "reposition"}
    # Episode 2, a new world where the robot holds nothing and grasp is due: grasp starts (nothing owns the robot
    # any more, no lost grip is seen), and its log holds only its own event.
    world = FakeWorld(demo[1])
    world.show(h.state("grasp"))
    records: list[Mapping[str, Any]] = []
    runtime = Runtime(h.compiled, world, tick_hz=30.0, log=RunLogWriter(None, sink=records.append),
                      skill_factory=lambda name, model: FakeSkill(name, cycles=100))
    assert runtime.tick() == Status.RUNNING
    assert [(e["event"], e["behaviour"]) for e in h.compiled.context.events] == [("skill_started", "grasp")]
    assert [(r["event"], r["behaviour"]) for r in records if r["kind"] == "event"] == [("skill_started", "grasp")]
    assert h.compiled.context.active == "grasp" and h.compiled.context.keyframe == 1


def test_the_root_succeeds_when_only_the_final_state_matches(demo: tuple[ESECModel, Vocabulary]) -> None:
    h = Harness(*demo)
    h.world.show(h.model.states[h.model.final].graph.relations)
    assert h.tick() == Status.SUCCESS
    assert h.status("done?") == Status.SUCCESS


def test_parameters_named_like_variables_take_their_value(demo: tuple[ESECModel, Vocabulary]) -> None:
    model, vocab = demo
    model.variables = {**model.variables, "slot": "index"}
    h = Harness(model, vocab)
    h.world.show(h.state("position"), slot=2)
    h.tick()
    assert h.skills["position"].starts == [{"slot": 2}]


def test_a_tree_can_be_built_without_a_robot(demo: tuple[ESECModel, Vocabulary]) -> None:
    compiled = compile_tree(demo[0], None, PERCEPTION, skills=SKILLS)
    assert compiled.root.name == "wrc executive"
    assert [c.name for c in compiled.root.children] == ["perceive", "decide", "act"]


# -- every motion is guarded --------------------------------------------------------------------------------------

def _guards_with(tmp_path: Path, attach: str, model: ESECModel) -> Any:
    path = tmp_path / "g.yaml"
    path.write_text("version: 1\nguards:\n  far:\n    expr: worker_robot_distance > 1 m\n"
                    "  nailed:\n    expr: nails_on_held_panel >= 2\n    check: start\n" + attach)
    return load_guards(path, guard_schema(model, SKILLS.names()))


def _guard_names(compiled: Any, behaviour: str) -> list[str]:
    branch = next(n for n in compiled.root.iterate() if n.name == behaviour)
    return [n.name for n in branch.iterate() if n.name.startswith("guard")]


@pytest.mark.parametrize("attach, moves", [
    ("attach:\n  motion: [far]\n", {}),
    ("attach:\n  motion:\n    chassis: [far]\n", {}),
    ("attach:\n  motion:\n    arm: [far]\n", {"position": {"arm"}, "reposition": {"arm"}}),
    ("attach:\n  behaviours:\n    position: [far]\n    reposition: [far]\n", {}),
])
def test_a_moving_behaviour_gets_its_motion_guards(demo: tuple[ESECModel, Vocabulary], tmp_path: Path,
                                                    attach: str, moves: dict[str, set[str]]) -> None:
    declared = {"grasp": {"tool"}, "release": {"tool"}, "position": {"arm", "chassis"},
                "reposition": {"arm", "chassis"}, **moves}
    skills = StaticCatalogue(SkillInfo(name, frozenset(parts), SKILLS.info(name).goal_keys)
                             for name, parts in declared.items())
    compiled = compile_tree(demo[0], _guards_with(tmp_path, attach, demo[0]), PERCEPTION, skills=skills)
    assert _guard_names(compiled, "position") == ["guard: far (position)"]
    assert _guard_names(compiled, "reposition") == ["guard: far (reposition)"]
    assert _guard_names(compiled, "grasp") == []  # the suction does not move towards anyone


@pytest.mark.parametrize("attach", ["attach:\n  behaviours:\n    release: [nailed]\n",
                                    "attach:\n  motion:\n    tool: [far]\n",
                                    "attach:\n  motion: [nailed]\n"])  # checked only at the start: not enough
def test_a_moving_behaviour_without_a_running_guard_does_not_compile(demo: tuple[ESECModel, Vocabulary],
                                                                     tmp_path: Path, attach: str) -> None:
    from executive.compiler import UnguardedMotionError

    with pytest.raises(UnguardedMotionError, match=r"g.yaml: behaviour '(position|reposition)' moves the arm and "
                                                   r"the chassis but no guard checked while it runs"):
        compile_tree(demo[0], _guards_with(tmp_path, attach, demo[0]), PERCEPTION, skills=SKILLS)


def test_a_behaviour_moves_what_its_skills_move() -> None:
    from executive.compiler import behaviour_moves
    from executive.esec import SkillCall

    assert behaviour_moves([SkillCall("grasp", {})], SKILLS) == {"tool"}
    assert behaviour_moves([SkillCall("arm_to_configuration", {}), SkillCall("chassis_to_location", {})],
                           SKILLS) == {"arm", "chassis"}


@pytest.mark.parametrize("guarded", [True, False])
def test_a_behaviour_calling_an_unknown_skill_does_not_compile(demo: tuple[ESECModel, Vocabulary],
                                                               guarded: bool) -> None:
    from executive.compiler import SkillCallError

    skills = StaticCatalogue([SkillInfo("grasp", frozenset({"tool"}), frozenset()),
                              SkillInfo("release", frozenset({"tool"}), frozenset())])
    guards = load_guards(GUARDS, guard_schema(demo[0], SKILLS.names())) if guarded else None
    with pytest.raises(SkillCallError, match=r"^policy model 'demo': behaviour 'position' \(transition t\d+\) calls "
                                             r"an unknown skill 'position'; known skills: grasp, release\n"):
        compile_tree(demo[0], guards, PERCEPTION, skills=skills)


def test_the_skill_leaves_are_made_by_the_catalogue(demo: tuple[ESECModel, Vocabulary]) -> None:
    made: list[tuple[str, Any]] = []

    def make(name: str, **config: Any) -> FakeSkill:
        made.append((name, config))
        return FakeSkill(name)

    skills = StaticCatalogue((SKILLS.info(n) for n in SKILLS.names()), make)
    compiled = compile_tree(demo[0], None, PERCEPTION, skills=skills)
    Runtime(compiled, FakeWorld(demo[1]))
    assert sorted(name for name, _ in made) == ["grasp", "position", "release", "reposition"]
    assert all(config == {"model": "mobile_manipulator"} for _, config in made)


def test_an_unguarded_run_says_so_in_its_log(demo: tuple[ESECModel, Vocabulary]) -> None:
    compiled = compile_tree(demo[0], None, PERCEPTION, skills=SKILLS)
    Runtime(compiled, FakeWorld(demo[1]), skill_factory=lambda name, model: FakeSkill(name))
    assert [(e["event"], e["detail"]) for e in compiled.context.events][:1] == [
        ("unguarded", "no guards (--no-guards): every motion of this run is unguarded; the robot may move near a "
                      "person")]


@pytest.mark.parametrize("variables, options", [
    ({"worker_robot_distance": 0.3}, {"cycles": 200, "brake": 10}),  # its guard turns false in the same tick
    ({}, {"cycles": 2, "fail": True}),  # the skill has already failed when it is abandoned
])
def test_a_behaviour_abandoned_in_a_tick_is_neither_halted_nor_failed_in_it(
        demo: tuple[ESECModel, Vocabulary], variables: dict[str, float], options: dict[str, Any]) -> None:
    """A lost grip seen while the decision is still the same behaviour (the observation lags the cup): ``Decide``
    abandons it, then its guard and its leaf are ticked in the same tick."""
    h = Harness(*demo, position=options)
    h.world.show(h.state("position"))
    h.tick()
    ctx = h.compiled.context
    assert ctx.ownership.active == "position"
    h.world.show(h.state("position"), **variables)
    decide = h.nodes["decide"]
    update = decide.update

    def abandon_then_update() -> Status:
        status = update()
        if ctx.ownership.active == "position":
            ctx.ownership.abandon("position", "lost grip")
        return status

    decide.update = abandon_then_update  # type: ignore[method-assign]
    h.tick()  # no IllegalTransition: the guard does not halt it, the leaf does not fail it
    events = [e["event"] for e in ctx.events if e["behaviour"] == "position"]
    assert "skill_failed" not in events and "guard_false" not in events[1:]
    assert h.status("position()") in (Status.FAILURE, Status.INVALID)
    assert ctx.attempts.given_up("position", {"slot": 0}) is None
