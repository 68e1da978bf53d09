"""The two-robot window installation: world, randomness, the scripted demonstration, both learned policies, two
executives in one episode."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from executive.learning import learn
from executive.recording import read_recording
from sim.panel_installation.task import TaskError
from sim.taskplugin import plugin_for
from sim.window_installation.run import load_agents, record, run_window, shipped
from sim.window_installation.task import load_window_task
from sim.window_installation.world import STAGES, WindowWorld
from skills.registry import SkillRegistry


@pytest.fixture(scope="module")
def world() -> WindowWorld:
    w = WindowWorld()
    yield w
    w.close()


@pytest.mark.parametrize("task, scene", [("panel_installation", "panel_installation"),
                                         ("window_installation", "window_installation")])
def test_a_task_file_says_which_world_it_builds(task: str, scene: str) -> None:
    assert plugin_for(task).name == scene


@pytest.mark.parametrize("key, bad, message", [
    ("window:\n  size: [0.5, 0.4, 0.03]\n  mass: 0", "mass", "key 'window.mass' must be > 0"),
    ("rates: {physics_hz: 240, solver_iterations: 15, record_hz: 10, tick_hz: x}", "tick", "'rates.tick_hz'"),
])
def test_a_bad_window_task_names_the_key(tmp_path: Path, key: str, bad: str, message: str) -> None:
    text = shipped("guards.yaml").parents[2].joinpath("sim", "window_installation",
                                                      "window_installation.yaml").read_text()
    head = key.split(":")[0] + ":"
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(head))
    end = next((i for i in range(start + 1, len(lines)) if lines[i] and not lines[i].startswith(" ")), len(lines))
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines[:start] + key.splitlines() + lines[end:]) + "\n")
    with pytest.raises(TaskError, match=message):
        load_window_task(path)


@pytest.mark.parametrize("seed", [0, 7, 123])
def test_reset_draws_the_start_and_the_window_s_place_in_their_ranges(world: WindowWorld, seed: int) -> None:
    world.reset(seed)
    t = world.task
    x, y, yaw = world.start
    assert t.start_x[0] <= x <= t.start_x[1] and t.start_y[0] <= y <= t.start_y[1]
    assert t.start_yaw[0] <= yaw <= t.start_yaw[1]
    graph = world.ground_truth().relations
    assert ("contact", "ugv", "window") in graph and ("within", "goal_area", "window") not in graph
    assert world.outcome().reason == "incomplete"


def test_the_scripted_demonstration_installs_the_window_and_each_robot_learns_its_own_policy(
        world: WindowWorld, tmp_path: Path) -> None:
    path = tmp_path / "demo.jsonl"
    outcome = record(world, path, seed=1)
    assert outcome.success and all(outcome.stages[s] is not None for s in STAGES)
    rec = read_recording(path)
    assert {c.agent for c in rec.behaviours} == {"ugv", "arm"}
    ugv, _ = learn([path], agent="ugv", skills=SkillRegistry())
    arm, _ = learn([path], agent="arm", skills=SkillRegistry())
    assert ugv.models[0].robot == "ugv" and ugv.models[0].behaviours == ["drive_to"]
    assert arm.models[0].robot == "arm" and arm.models[0].behaviours[:2] == ["pick", "install"]
    with pytest.raises(ValueError, match="'window' is not an agent"):
        learn([path], agent="window")


@pytest.mark.parametrize("seed", [1, 0])  # seed 0: an insertion the arm's first IK branch cannot finish
def test_two_executives_install_the_window_in_one_episode(world: WindowWorld, tmp_path: Path, seed: int) -> None:
    compiled = load_agents({"ugv": shipped("ugv.yaml"), "arm": shipped("arm.yaml")}, shipped("guards.yaml"), None,
                           world.task.agents)
    log = tmp_path / "run.jsonl"
    outcome, results = run_window(compiled, seed=seed, world=world, log_path=log)
    assert outcome.success, outcome.record_fields()
    assert set(results) == {"ugv", "arm"}
    from executive.runlog import read_runlog

    run = read_runlog(log)
    assert run.outcome is not None and run.outcome.success
    started = [(e.event, e.behaviour) for e in run.events if e.event == "skill_started"]
    assert ("skill_started", "drive_to") in started and ("skill_started", "pick") in started
    assert math.isclose(run.header.tick_hz or 0, world.task.tick_hz)
