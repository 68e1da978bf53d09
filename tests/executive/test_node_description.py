"""What a picture and an export read of a node: the executive's nodes describe themselves; any other node is
described by its py_trees class, never by its name."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest

from executive.compiler import compile_tree
from executive.guards import load_guards
from executive.node_description import Describable, NodeDescription, NodeKind, describe
from executive.policy import guard_schema, load_policy
from skills.registry import SkillRegistry

POLICIES = Path(__file__).resolve().parents[2] / "policies"
SKILLS = SkillRegistry()


def _leaf(name: str) -> py_trees.behaviour.Behaviour:
    return py_trees.behaviours.Success(name)


@pytest.mark.parametrize("node, kind", [
    (py_trees.composites.Sequence("s", memory=False), NodeKind.SEQUENCE),
    (py_trees.composites.Selector("s", memory=True), NodeKind.SELECTOR),
    (py_trees.composites.Parallel("p", policy=py_trees.common.ParallelPolicy.SuccessOnAll()), NodeKind.PARALLEL),
    (py_trees.decorators.Inverter("i", child=_leaf("x")), NodeKind.DECORATOR),
    (_leaf("done?"), NodeKind.ACTION),
    (_leaf("decided: position"), NodeKind.ACTION),
    (_leaf("position()"), NodeKind.ACTION),
], ids=["sequence", "selector", "parallel", "decorator", "a name ending in ?", "a name with ': '",
        "a skill-like name"])
def test_a_node_that_does_not_describe_itself_is_what_its_class_is(node: py_trees.behaviour.Behaviour,
                                                                   kind: NodeKind) -> None:
    assert not isinstance(node, Describable)
    assert describe(node) == NodeDescription(kind)


def test_the_compiled_tree_describes_every_node() -> None:
    model = load_policy(POLICIES / "panel_installation" / "policy.yaml").model()
    guards = load_guards(POLICIES / "panel_installation" / "guards.yaml", guard_schema(model, SKILLS.names()))
    root = compile_tree(model, guards, skills=SKILLS).root
    described = {n.name: describe(n) for n in root.iterate()}
    kinds = {name: d.kind for name, d in described.items()}
    behaviours = ["grasp", "position", "release", "reposition"]
    assert kinds == {"wrc executive": NodeKind.SEQUENCE, "perceive": NodeKind.ACTION, "decide": NodeKind.ACTION,
                     "act": NodeKind.SELECTOR, "done?": NodeKind.CONDITION, "wait": NodeKind.ACTION,
                     **{b: NodeKind.SEQUENCE for b in behaviours},
                     **{f"decided: {b}": NodeKind.CONDITION for b in behaviours},
                     **{f"{b}()": NodeKind.SKILL for b in behaviours},
                     **{n: NodeKind.GUARD for n in kinds if n.startswith("guard: ")}}
    assert [n for n in kinds if n.startswith("guard: ")]
    assert described["position()"] == NodeDescription(NodeKind.SKILL, skill="position", goal={"slot": 0},
                                                      calls=(("position", {"slot": 0}),))
    assert described["decided: release"] == NodeDescription(NodeKind.CONDITION, behaviour="release")
    guard = next(d for n, d in described.items() if n.startswith("guard: ") and n.endswith("(position)"))
    assert guard.expression is not None and guard.expression.startswith("(worker_robot_distance >=")


def test_a_skill_leaf_of_several_calls_describes_each() -> None:
    model = load_policy(POLICIES / "window_installation" / "arm.yaml").model()
    root = compile_tree(model, None, skills=SKILLS, robot_model="window_arm").root
    leaf = next(n for n in root.iterate() if n.name == "release+retract()")
    assert describe(leaf) == NodeDescription(NodeKind.SKILL, skill="release+retract", calls=(("release", {}),
                                                                                             ("retract", {})))
