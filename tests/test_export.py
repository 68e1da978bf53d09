"""BehaviorTree.CPP v4 XML of a compiled tree: structure, guard scripts, the node model, and a round trip through
py_trees' own BehaviorTree XML parser."""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import py_trees
import pytest
from py_trees.ports import PortsMixin

from executive.commands.viz import add_parsers
from executive.export import ExportError, guard_script, to_btcpp
from executive.guards import parse_guards
from executive.learning import learn_model
from executive.policy import Policy, save_policy
from executive.recording import read_recording
from tests.demo_builder import write_demo
from tests.test_display import GUARDS_TEXT, GuardDecorator, SkillLeaf, example_tree, leaf

GUARDS = parse_guards(GUARDS_TEXT, "guards.yaml")
VARIABLES = {"worker_robot_distance": "m", "robot_speed": "m/s", "gap": "mm", "nails_on_held_panel": "count"}


def parse(xml: str) -> ET.Element:
    assert xml.startswith('<?xml version="1.0" encoding="UTF-8"?>\n')
    return ET.fromstring(xml.split("\n", 1)[1])


def shape(element: ET.Element) -> list[Any]:
    """(tag, name, [children]) without comments."""
    return [element.tag, element.get("name"), [shape(c) for c in element if isinstance(c.tag, str)]]


# ------------------------------------------------------------------------------------------- guard scripts


@pytest.mark.parametrize("text, script", [
    ("d >= 2 m and not (v > 0.5 m/s) or e", "(d >= 2 && !(v > 0.5)) || e"),
    ("a < b or c < d and e < f", "a < b || (c < d && e < f)"),
    ("200 mm <= d < 5 km", "(0.2 <= d) && (d < 5000)"),
    ("t > 100 ms + 2 * 0.5 s", "t > 0.1 + 2 * 0.5"),
    ("a - (b - c) > a / (b * c)", "a - (b - c) > a / (b * c)"),
    ("-x < abs(y)", "-x < (y < 0 ? -y : y)"),
    ("min(a, b, c) >= 1", "((a < b ? a : b) < c ? (a < b ? a : b) : c) >= 1"),
    ("10 deg < angle", "0.174532925199 < angle"),
    ("true and false", "true && false"),
])
def test_guard_language_to_btcpp_script(text: str, script: str) -> None:
    assert guard_script(text) == script


def test_parameters_are_inlined_in_si_and_variables_scaled_to_si() -> None:
    assert guard_script("worker_robot_distance >= robot_speed * reaction_time + margin", GUARDS, VARIABLES) == \
        "worker_robot_distance >= robot_speed * 0.1 + 0.5"
    assert guard_script("gap < 3 mm", GUARDS, VARIABLES) == "gap * 0.001 < 0.003"


def test_relation_predicates_become_blackboard_entries() -> None:
    assert guard_script("nails_on_held_panel >= 2 and not holds(worker, panel)", GUARDS, VARIABLES) == \
        "nails_on_held_panel >= 2 && !holding__worker__panel"
    assert guard_script('count("fixed", nail, panel) >= 2 or relation(contact, panel, any)') == \
        "count__fixed__nail__panel >= 2 || contact__panel__any"


def test_a_guard_name_stands_for_its_expression() -> None:
    assert guard_script("separation and nailed", GUARDS, VARIABLES) == (
        "(worker_robot_distance >= robot_speed * 0.1 + 0.5) && "
        "(nails_on_held_panel >= 2 && !holding__worker__panel)")


def test_an_untranslatable_guard_says_why() -> None:
    with pytest.raises(ExportError, match=r"cannot translate guard 'd >= 2 m &': column 10: '&' is not an operator"):
        guard_script("d >= 2 m &")


# ----------------------------------------------------------------------------------------------- the tree


def test_the_xml_structure() -> None:
    doc = parse(to_btcpp(example_tree(), tree_id="panel demo", guards=GUARDS, variables=VARIABLES))
    assert doc.tag == "root" and doc.get("BTCPP_format") == "4" and doc.get("main_tree_to_execute") == "panel_demo"
    trees = doc.findall("BehaviorTree")
    assert [t.get("ID") for t in trees] == ["panel_demo"]
    (top,) = list(trees[0])
    assert shape(top) == [
        "ReactiveSequence", "wrc executive", [
            ["Perceive", "perceive", []],
            ["Decide", "decide", []],
            ["ReactiveFallback", "act", [
                ["ReactiveSequence", "grasp", [["Decided", "decided: grasp", []], ["Grasp", "grasp()", []]]],
                ["ReactiveSequence", "position", [["Decided", "decided: position", []],
                                                  ["Position", "position()", []]]],
                ["Wait", "wait", []]]]]]
    # The guard is a _while pre-condition on the branch under the fallback: false -> the branch is skipped (and a
    # running skill halted), the fallback goes on to wait.
    position = top.find("./ReactiveFallback/ReactiveSequence[@name='position']")
    assert position is not None
    assert position.get("_while") == "worker_robot_distance >= robot_speed * 0.1 + 0.5"
    skill = position.find("Position")
    assert skill is not None and skill.get("slot") == "2" and skill.get("speed") == "0.25"
    decided = position.find("Decided")
    assert decided is not None and decided.get("behaviour") == "position"


def test_the_node_model_declares_custom_nodes_and_ports() -> None:
    doc = parse(to_btcpp(example_tree(), guards=GUARDS, variables=VARIABLES))
    model = doc.find("TreeNodesModel")
    assert model is not None
    declared = {(e.tag, e.get("ID")): sorted(p.get("name") for p in e.findall("input_port")) for e in model}
    assert declared == {("Action", "Decide"): [], ("Action", "Perceive"): [], ("Action", "Wait"): [],
                        ("Action", "Grasp"): [], ("Action", "Position"): ["slot", "speed"],
                        ("Condition", "Decided"): ["behaviour"]}


def test_a_goal_parameter_named_like_a_variable_reads_the_blackboard() -> None:
    tree = py_trees.composites.Selector("act", memory=False, children=[
        SkillLeaf("position()", "position", {"slot": 0}), leaf("wait")])
    doc = parse(to_btcpp(tree, variables={"slot": "count"}))
    skill = doc.find(".//Position")
    assert skill is not None and skill.get("slot") == "{slot}"


def test_a_guard_directly_under_a_fallback_guards_its_child() -> None:
    tree = py_trees.composites.Selector("act", memory=False, children=[
        GuardDecorator(SkillLeaf("release()", "release", {}), "guard: nailed", "nailed"), leaf("wait")])
    doc = parse(to_btcpp(tree, guards=GUARDS))
    release = doc.find("./BehaviorTree/ReactiveFallback/Release")
    assert release is not None and release.get("_while") == "nails_on_held_panel >= 2 && !holding__worker__panel"


def test_a_guard_elsewhere_becomes_a_script_condition() -> None:
    tree = py_trees.composites.Sequence("do", memory=True, children=[
        leaf("first"), GuardDecorator(SkillLeaf("grasp()", "grasp", {}), "guard: near", "d < 2 m")])
    doc = parse(to_btcpp(tree))
    top = doc.find("./BehaviorTree/Sequence")
    assert top is not None
    assert shape(top) == ["Sequence", "do", [["First", "first", []], ["ReactiveSequence", "guard: near", [
        ["ScriptCondition", "guard: near?", []], ["Grasp", "grasp()", []]]]]]
    condition = top.find(".//ScriptCondition")
    assert condition is not None and condition.get("code") == "d < 2"


def test_the_guard_text_is_kept_in_a_comment() -> None:
    xml = to_btcpp(example_tree(), guards=GUARDS)
    assert "<!-- guard: separation: worker_robot_distance >= robot_speed * reaction_time + 0.5 m -->" in xml


def test_py_trees_decorators_and_parallels_map_to_btcpp_nodes() -> None:
    tree = py_trees.composites.Parallel("both", py_trees.common.ParallelPolicy.SuccessOnAll(), children=[
        py_trees.decorators.Inverter("not", leaf("a")),
        py_trees.decorators.Timeout("quick", leaf("b"), duration=1.5),
        py_trees.decorators.Retry("again", leaf("c"), num_failures=3)])
    top = parse(to_btcpp(tree)).find("./BehaviorTree/Parallel")
    assert top is not None and top.get("success_count") == "-1" and top.get("failure_count") == "1"
    assert [(c.tag, dict(c.attrib)) for c in top] == [
        ("Inverter", {"name": "not"}), ("Timeout", {"name": "quick", "msec": "1500"}),
        ("RetryUntilSuccessful", {"name": "again", "num_attempts": "3"})]


# -------------------------------------------------------------------- a round trip through py_trees' parser


class _Leaf(PortsMixin, py_trees.behaviour.Behaviour, register=False):
    INPUT_PORTS: dict[str, Any] = {}
    OUTPUT_PORTS: dict[str, Any] = {}

    def __init__(self, name: str, behaviour_class_name: str = "", **kwargs: Any) -> None:
        super().__init__(name=name)
        self.attributes = kwargs

    def update(self) -> py_trees.common.Status:
        return py_trees.common.Status.SUCCESS


class _ReactiveComposite(PortsMixin, register=False):
    """A composite as py_trees' parser builds it from a reactive node: without memory, its attributes kept."""

    INPUT_PORTS: dict[str, Any] = {}
    OUTPUT_PORTS: dict[str, Any] = {}

    def __init__(self, name: str, children: list[Any], behaviour_class_name: str = "", **kwargs: Any) -> None:
        super().__init__(name=name, memory=False, children=children)  # type: ignore[call-arg]
        self.attributes = kwargs


class _Reactive(_ReactiveComposite, py_trees.composites.Sequence, register=False):
    pass


class _ReactiveFallback(_ReactiveComposite, py_trees.composites.Selector, register=False):
    pass


def test_py_trees_reads_the_exported_xml_back(tmp_path: Path) -> None:
    """py_trees 2.6 ships a parser of BehaviorTree XML (py_trees.parsers.behaviour_tree_xml); with our node types
    registered it rebuilds the same tree, minus the guard decorators that became pre-conditions."""
    from py_trees.parsers.behaviour_tree_xml import parse_behaviour_tree_xml

    original = example_tree()
    path = tmp_path / "tree.xml"
    path.write_text(to_btcpp(original, guards=GUARDS, variables=VARIABLES), encoding="utf-8")
    registry = {tag: _Leaf for tag in ("Perceive", "Decide", "Decided", "Grasp", "Position", "Wait")}
    registry.update(ReactiveSequence=_Reactive, ReactiveFallback=_ReactiveFallback)
    rebuilt = parse_behaviour_tree_xml(str(path), node_registry=registry)

    def names(node: py_trees.behaviour.Behaviour) -> list[Any]:
        """Name, reactive or not, children; a guard decorator stands for its child."""
        if isinstance(node, GuardDecorator):
            return names(node.children[0])
        selector = isinstance(node, py_trees.composites.Selector)
        name = node.name.rsplit(".", 1)[-1]  # the parser prefixes its parents' names: "act.position"
        return [name, selector, getattr(node, "memory", None), [names(c) for c in node.children]]

    assert names(rebuilt) == names(original)
    position = next(n for n in rebuilt.iterate() if n.name.endswith(".position"))
    assert position.attributes == {"_while": "worker_robot_distance >= robot_speed * 0.1 + 0.5"}  # type: ignore
    skill = next(n for n in rebuilt.iterate() if n.name.endswith(".position()"))
    assert skill.attributes == {"slot": "2", "speed": "0.25"}  # type: ignore[attr-defined]


# ------------------------------------------------------------------------------ the compiled policy, wrc export


@pytest.fixture(scope="module")
def policy_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("export")
    model, _ = learn_model(read_recording(write_demo(folder / "demo.jsonl")))
    save_policy(Policy([model]), folder / "policy.yaml")
    (folder / "guards.yaml").write_text(GUARDS_TEXT, encoding="utf-8")
    return folder / "policy.yaml"


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="wrc")
    add_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_wrc_export_writes_the_compiled_tree_to_standard_output(policy_file: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    guards = policy_file.with_name("guards.yaml")
    assert run(["export", str(policy_file), "--guards", str(guards), "--format", "btcpp"]) == 0
    doc = parse(capsys.readouterr().out)
    tree = doc.find("BehaviorTree")
    assert tree is not None and tree.get("ID") == doc.get("main_tree_to_execute")
    declared = {e.get("ID") for e in doc.findall("./TreeNodesModel/*")}
    assert {"Grasp", "Position", "Release", "Reposition"} <= declared
    guarded = {e.get("name"): e.get("_while") for e in doc.iter() if e.get("_while")}
    assert len(guarded) == 3  # position, reposition: separation; release: nailed
    assert sorted(set(guarded.values())) == ["nails_on_held_panel >= 2 && !holding__worker__panel",
                                             "worker_robot_distance >= robot_speed * 0.1 + 0.5"]


def test_wrc_export_to_a_file_and_bad_inputs(policy_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "tree.xml"
    assert run(["export", str(policy_file), "--no-guards", "-o", str(out)]) == 0
    assert parse(out.read_text(encoding="utf-8")).tag == "root"
    with pytest.raises(FileNotFoundError, match="missing.yaml: no such policy file"):
        run(["export", str(tmp_path / "missing.yaml")])
    with pytest.raises(FileNotFoundError, match="no-guards.yaml: no such guard file"):
        run(["export", str(policy_file), "--guards", str(tmp_path / "no-guards.yaml")])
    with pytest.raises(SystemExit):  # refused while the options are read (docs/cli.md, "Writing outputs")
        run(["export", str(policy_file), "--no-guards", "-o", str(tmp_path / "nowhere" / "tree.xml")])
