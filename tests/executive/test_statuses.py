"""Statuses keyed by node identity: every node gets a run-log key of its own, its name where unique, its path
where not; a behaviour named like a fixed node of the tree (``decide``, ``perceive``, ``act``) keeps both statuses."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import py_trees
import pytest
from py_trees.common import Status

from executive.catalogue import SkillInfo, StaticCatalogue
from executive.compiler import compile_tree
from executive.esec import ESECModel
from executive.runtime import Runtime, RunLogWriter
from executive.statuses import logged_nodes, logged_statuses, node_keys
from executive.world import Vocabulary
from tests.executive.test_compiler import PERCEPTION, SKILLS, FakeSkill, FakeWorld, demo  # noqa: F401 - fixture


def test_unique_names_are_their_own_keys() -> None:
    a, b = py_trees.behaviours.Success("a"), py_trees.behaviours.Failure("b")
    root = py_trees.composites.Sequence("root", memory=False, children=[a, b])
    assert node_keys(root) == {a.id: "a", b.id: "b", root.id: "root"}
    root.tick_once()
    assert logged_statuses(root, node_keys(root)) == {"a": "SUCCESS", "b": "FAILURE", "root": "FAILURE"}


def test_repeated_names_are_keyed_by_path_and_repeated_siblings_by_index() -> None:
    # root: [decide, act: [decide: [x], wait, wait]]
    decide_leaf = py_trees.behaviours.Success("decide")
    x = py_trees.behaviours.Running("x")
    branch = py_trees.composites.Sequence("decide", memory=False, children=[x])
    wait_a, wait_b = py_trees.behaviours.Running("wait"), py_trees.behaviours.Running("wait")
    act = py_trees.composites.Selector("act", memory=False, children=[branch, wait_a, wait_b])
    root = py_trees.composites.Sequence("root", memory=False, children=[decide_leaf, act])
    keys = node_keys(root)
    assert keys == {decide_leaf.id: "root/decide", x.id: "x", branch.id: "root/act/decide",
                    wait_a.id: "root/act/wait[1]", wait_b.id: "root/act/wait[2]", act.id: "act", root.id: "root"}
    root.tick_once()
    # decide SUCCESS; act: its branch decide RUNNING (x RUNNING), so neither wait is ticked
    assert logged_statuses(root, keys) == {"root/decide": "SUCCESS", "x": "RUNNING", "root/act/decide": "RUNNING",
                                           "root/act/wait[1]": "INVALID", "root/act/wait[2]": "INVALID",
                                           "act": "RUNNING", "root": "RUNNING"}
    nodes = logged_nodes(root, keys)  # listed once, read every tick: the same statuses, in the tree's order
    assert [key for key, _ in nodes] == list(logged_statuses(root, keys))
    assert logged_statuses(root, keys, nodes) == logged_statuses(root, keys)
    root.tick_once()
    assert logged_statuses(root, keys, nodes) == logged_statuses(root, keys)


def renamed(model: ESECModel, old: str, new: str) -> ESECModel:
    """``model`` with the skill ``old`` called ``new`` (so its behaviour is named ``new``)."""
    transitions = [replace(t, calls=tuple(replace(c, name=new) if c.name == old else c for c in t.calls))
                   for t in model.transitions]
    return replace(model, transitions=transitions)


@pytest.mark.parametrize(("name", "fixed"), [
    ("decide", "wrc executive/decide"), ("perceive", "wrc executive/perceive"), ("act", "wrc executive/act"),
])
def test_a_behaviour_named_like_a_fixed_node_keeps_both_statuses(demo: tuple[ESECModel, Vocabulary],
                                                                  name: str, fixed: str) -> None:
    model, vocabulary = renamed(demo[0], "grasp", name), demo[1]
    grasp = SKILLS.info("grasp")
    catalogue = StaticCatalogue([SkillInfo(name, grasp.moves, grasp.goal_keys),
                                 *(SKILLS.info(n) for n in SKILLS.names() if n != "grasp")])
    compiled = compile_tree(model, None, PERCEPTION, skills=catalogue)
    world = FakeWorld(vocabulary)
    t = next(t for t in model.robot_transitions if t.behaviour == name)
    world.show(model.states[t.source].graph.relations)
    records: list[dict[str, Any]] = []
    runtime = Runtime(compiled, world, log=RunLogWriter(None, sink=records.append),
                      skill_factory=lambda skill, _model: FakeSkill(skill, cycles=100))
    assert runtime.tick() == Status.RUNNING
    statuses = [r for r in records if r["kind"] == "tick"][-1]["statuses"]
    # the fixed node: perceive and decide SUCCESS, act RUNNING (the branch runs)
    assert statuses[fixed] == ("RUNNING" if name == "act" else "SUCCESS")
    # the behaviour's branch RUNNING, under act, beside the other branches and wait
    assert statuses[f"wrc executive/act/{name}"] == "RUNNING"
    assert statuses[f"decided: {name}"] == "SUCCESS" and statuses[f"{name}()"] == "RUNNING"
    assert statuses["wait"] == "INVALID" and statuses["done?"] == "FAILURE"
    assert name not in statuses  # the shared name keys neither node
    assert len(statuses) == len(list(compiled.root.iterate()))  # every node has its own key
