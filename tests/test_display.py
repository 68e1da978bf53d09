"""Pictures of the tree, the ESEC graph and a run: each comes out in the format its extension names, with and
without Graphviz; bad inputs fail with a message."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from executive import display, esec_picture, timeline
from executive.commands.viz import add_parsers
from executive.esec import ESECModel
from executive.learning import learn_model
from executive.node_description import NodeDescription, NodeKind
from executive.policy import Policy, save_policy
from executive.recording import read_recording
from executive.runlog import read_runlog
from tests.demo_builder import write_demo
from tests.test_runlog import RUNLOG_TEXT, write_team_log

PNG = b"\x89PNG\r\n\x1a\n"
NO_GRAPHVIZ = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
GUARDS_TEXT = """\
version: 1
parameters:
  reaction_time: 100 ms
  margin: 50 cm
guards:
  separation:
    expr: worker_robot_distance >= robot_speed * reaction_time + margin
  nailed:
    expr: nails_on_held_panel >= 2 and not holds(worker, panel)
attach:
  behaviours:
    position: [separation]
    reposition: [separation]
    release: [nailed]
"""


# ------------------------------------------------------------------------------ a tree of the compiler's shape


class GuardDecorator(py_trees.decorators.Decorator):
    def __init__(self, child: py_trees.behaviour.Behaviour, name: str, expression: str) -> None:
        super().__init__(name=name, child=child)
        self.expression = expression

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.GUARD, expression=self.expression)

    def update(self) -> Status:
        return self.decorated.status


class SkillLeaf(py_trees.behaviour.Behaviour):
    def __init__(self, name: str, skill: str, goal: dict[str, Any]) -> None:
        super().__init__(name)
        self.skill = skill
        self.goal = goal

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.SKILL, skill=self.skill, goal=self.goal, calls=((self.skill, self.goal),))

    def update(self) -> Status:
        return Status.RUNNING


class Decided(py_trees.behaviour.Behaviour):
    def __init__(self, behaviour: str) -> None:
        super().__init__(f"decided: {behaviour}")
        self.behaviour = behaviour

    def describe(self) -> NodeDescription:
        return NodeDescription(NodeKind.CONDITION, behaviour=self.behaviour)

    def update(self) -> Status:
        return Status.SUCCESS


def leaf(name: str) -> py_trees.behaviour.Behaviour:
    return py_trees.behaviours.Success(name)


def example_tree() -> py_trees.behaviour.Behaviour:
    """perceive, decide, then a selector: grasp | guarded position | wait."""
    grasp = py_trees.composites.Sequence("grasp", memory=False, children=[
        Decided("grasp"), SkillLeaf("grasp()", "grasp", {})])
    position = py_trees.composites.Sequence("position", memory=False, children=[
        Decided("position"),
        GuardDecorator(SkillLeaf("position()", "position", {"slot": 2, "speed": 0.25}), "guard: separation",
                       "worker_robot_distance >= robot_speed * reaction_time + 0.5 m")])
    act = py_trees.composites.Selector("act", memory=False, children=[grasp, position, leaf("wait")])
    return py_trees.composites.Sequence("wrc executive", memory=False, children=[
        leaf("perceive"), leaf("decide"), act])


STATUSES = {"wrc executive": "RUNNING", "perceive": "SUCCESS", "decide": "SUCCESS", "act": "RUNNING",
            "grasp": "FAILURE", "decided: grasp": "FAILURE", "position": "RUNNING", "decided: position": "SUCCESS",
            "guard: separation": "RUNNING", "position()": "RUNNING"}


def is_svg(path: Path) -> bool:
    text = path.read_text(encoding="utf-8")
    return "<svg" in text and text.rstrip().endswith("</svg>")


def pixels(path: Path) -> np.ndarray:
    """The PNG's pixels decoded, (height, width, 3) integers 0..255; fails on a file that is not a PNG."""
    assert path.read_bytes().startswith(PNG)
    image = matplotlib.image.imread(path, format="png")
    return np.round(image[:, :, :3] * 255).astype(int)


def area(image: np.ndarray, colour: str) -> int:
    """How many pixels are exactly ``colour`` (``#rrggbb``): a filled box of that colour is thousands."""
    rgb = [int(colour[i: i + 2], 16) for i in (1, 3, 5)]
    return int(np.all(image == rgb, axis=-1).sum())


# ---------------------------------------------------------------------------------------------- the tree


@pytest.mark.parametrize("renderer", ["matplotlib", pytest.param("graphviz", marks=NO_GRAPHVIZ)])
def test_the_tree_as_png_and_svg(tmp_path: Path, renderer: str) -> None:
    png = display.render_tree(example_tree(), tmp_path / "tree.png", title="example", renderer=renderer)
    assert png.renderer == renderer
    assert png.path.read_bytes().startswith(PNG) and png.path.stat().st_size > 5000
    image = pixels(png.path)
    if renderer == "matplotlib":  # the layout's size (11.4 x 6.6 in) at 110 dpi
        assert image.shape == (725, 1256, 3)
    for kind in ("sequence", "selector", "guard", "skill", "condition", "action"):  # a filled box of each kind
        assert area(image, display.KIND_COLOURS[kind]) > 500, kind
    assert area(image, display.STATUS_COLOURS["RUNNING"]) == 0  # no statuses given
    svg = display.render_tree(example_tree(), tmp_path / "tree.svg", renderer=renderer)
    assert is_svg(svg.path)
    text = svg.path.read_text(encoding="utf-8")
    for label in ("wrc executive", "decided: grasp", "guard: separation", "position()", "slot = 2", "wait"):
        assert label in text, label


def test_the_tree_png_changes_with_its_input(tmp_path: Path) -> None:
    plain = pixels(display.render_tree(example_tree(), tmp_path / "plain.png", renderer="matplotlib").path)
    status = pixels(display.render_tree(example_tree(), tmp_path / "status.png", statuses=STATUSES,
                                        renderer="matplotlib").path)
    small = pixels(display.render_tree(py_trees.composites.Selector("act", memory=False, children=[leaf("wait")]),
                                       tmp_path / "small.png", renderer="matplotlib").path)
    assert plain.shape == (664, 1256, 3) and status.shape == (764, 1290, 3)  # status lines make boxes taller
    assert small.shape[1] < plain.shape[1] and small.shape[0] < plain.shape[0]
    for name in ("RUNNING", "SUCCESS", "FAILURE", "INVALID"):  # every node filled by its status, not its kind
        assert area(status, display.STATUS_COLOURS[name]) > 5000, name
        assert area(plain, display.STATUS_COLOURS[name]) < 100, name
    for kind in ("sequence", "selector", "guard", "skill"):
        assert area(status, display.KIND_COLOURS[kind]) == 0 < area(plain, display.KIND_COLOURS[kind]), kind
    assert area(small, display.KIND_COLOURS["guard"]) < 1000 < area(small, display.KIND_COLOURS["selector"])  # swatch


def test_auto_uses_graphviz_only_when_installed(tmp_path: Path) -> None:
    rendered = display.render_tree(example_tree(), tmp_path / "tree.png")
    assert rendered.renderer == ("graphviz" if shutil.which("dot") else "matplotlib")


def test_the_tree_as_dot_shows_behaviours_guards_and_goals(tmp_path: Path) -> None:
    rendered = display.render_tree(example_tree(), tmp_path / "tree.dot")
    text = rendered.path.read_text(encoding="utf-8")
    assert rendered.renderer == "dot-source" and text.startswith("digraph tree {")
    assert "guard: separation\\nworker_robot_distance >=" in text
    assert "worker_robot_distance >= robot_speed * reaction_time + 0.5 m" in text.replace("\\n", " ")
    assert "shape=hexagon" in text and "shape=octagon" in text  # the guard, the selector
    assert "position()\\nskill: position\\nslot = 2\\nspeed = 0.25" in text
    assert text.count(" -> ") == 11  # every edge of the 12 nodes


def test_statuses_colour_the_nodes(tmp_path: Path) -> None:
    dot = display.tree_dot(example_tree(), STATUSES)
    running, failure, invalid = (display.STATUS_COLOURS[s] for s in ("RUNNING", "FAILURE", "INVALID"))
    position_line = next(line for line in dot.splitlines() if 'label="position()' in line)
    assert f'fillcolor="{running}"' in position_line and "[RUNNING]" in position_line
    grasp_line = next(line for line in dot.splitlines() if 'label="→ grasp' in line)
    assert f'fillcolor="{failure}"' in grasp_line
    wait_line = next(line for line in dot.splitlines() if 'label="wait' in line)
    assert f'fillcolor="{invalid}"' in wait_line  # not in the statuses: not ticked
    svg = display.render_tree(example_tree(), tmp_path / "status.svg", statuses=STATUSES, renderer="matplotlib")
    text = svg.path.read_text(encoding="utf-8")
    assert running in text and failure in text


def test_nodes_of_one_name_take_their_statuses_by_path() -> None:
    # A behaviour named like a fixed node ("decide") logs under its path, as the runtime keys it
    # (executive.statuses.node_keys); each node gets its own status.
    tree = py_trees.composites.Selector("root", memory=False, children=[
        py_trees.composites.Sequence("decide", memory=False, children=[leaf("grasp")]), leaf("decide")])
    view = display.tree_view(tree, {"root": "RUNNING", "root/decide[0]": "FAILURE", "root/decide[1]": "SUCCESS",
                                    "grasp": "FAILURE"})
    assert [(c.name, c.status) for c in view.children] == [("decide", "FAILURE"), ("decide", "SUCCESS")]
    assert (view.status, view.children[0].children[0].status) == ("RUNNING", "FAILURE")
    assert display.tree_view(tree, {"decide": "SUCCESS"}).children[1].status == "INVALID"  # a name is no key here


def test_guard_expressions_are_wrapped_and_unparenthesised() -> None:
    tree = py_trees.composites.Selector("s", memory=False, children=[
        GuardDecorator(leaf("x"), "guard: a and b", "(a_long_variable_name >= 2 m) and (another_one < 3 s)")])
    view = display.tree_view(tree)
    guard = view.children[0]
    assert guard.kind == "guard"
    assert " ".join(guard.detail) == "(a_long_variable_name >= 2 m) and (another_one < 3 s)"
    single = display.tree_view(GuardDecorator(leaf("x"), "g", "(d >= 2 m)"))
    assert single.detail == ["d >= 2 m"]


def test_node_kinds() -> None:
    view = display.tree_view(example_tree())
    kinds = {n.name: n.kind for n in view.walk()}
    assert kinds == {"wrc executive": "sequence", "perceive": "action", "decide": "action", "act": "selector",
                     "grasp": "sequence", "decided: grasp": "condition", "grasp()": "skill",
                     "position": "sequence", "decided: position": "condition", "guard: separation": "guard",
                     "position()": "skill", "wait": "action"}


# ---------------------------------------------------------------------------------------- the ESEC graph


@pytest.fixture(scope="module")
def panel_model(tmp_path_factory: pytest.TempPathFactory) -> ESECModel:
    path = write_demo(tmp_path_factory.mktemp("demo") / "demo.jsonl")
    model, _ = learn_model(read_recording(path))
    return model


@pytest.fixture()
def files(tmp_path: Path, panel_model: ESECModel) -> dict[str, Path]:
    policy = tmp_path / "policy.yaml"
    save_policy(Policy([panel_model]), policy)
    guards = tmp_path / "guards.yaml"
    guards.write_text(GUARDS_TEXT, encoding="utf-8")
    runlog = tmp_path / "run.jsonl"
    runlog.write_text(RUNLOG_TEXT, encoding="utf-8")
    return {"policy": policy, "guards": guards, "runlog": runlog}


@pytest.mark.parametrize("renderer", ["matplotlib", pytest.param("graphviz", marks=NO_GRAPHVIZ)])
def test_the_esec_graph_as_png_and_svg(tmp_path: Path, panel_model: ESECModel, renderer: str) -> None:
    png = esec_picture.render_esec(panel_model, tmp_path / "esec.png", renderer=renderer)
    assert png.renderer == renderer and png.path.read_bytes().startswith(PNG)
    image = pixels(png.path)
    if renderer == "matplotlib":  # 17 states in 3 snaking rows of 6
        assert image.shape == (1249, 2206, 3)
    assert area(image, "#d4e6f7") > 10000 and area(image, "#f5f5f5") > 10000  # robot's states, the others'
    assert area(image, esec_picture.ROBOT_COLOUR) > 500 and area(image, esec_picture.WORKER_COLOUR) > 500  # arrows
    svg = esec_picture.render_esec(panel_model, tmp_path / "esec.svg", renderer=renderer)
    assert is_svg(svg.path)
    text = svg.path.read_text(encoding="utf-8")
    assert "17 states, 16 transitions, 4 by the robot" in text
    for label in ("s0", "s16", "grasp", "position", "release", "reposition"):
        assert label in text, label


def test_the_esec_graph_as_dot_highlights_robot_transitions(tmp_path: Path, panel_model: ESECModel) -> None:
    text = esec_picture.render_esec(panel_model, tmp_path / "esec.dot").path.read_text(encoding="utf-8")
    assert text.startswith("digraph esec {") and "layout=neato" in text
    robot_edges = [line for line in text.splitlines() if "->" in line and esec_picture.ROBOT_COLOUR in line]
    other_edges = [line for line in text.splitlines() if "->" in line and "style=dashed" in line]
    assert len(robot_edges) == len(panel_model.robot_transitions) == 4
    assert len(other_edges) == len(panel_model.transitions) - 4
    assert any('label="grasp"' in line for line in robot_edges)
    assert "in every state: contact(floor, robot)" in text or "in every state: contact(" in text


def test_relations_are_summarised() -> None:
    rels = [("fixed", f"nail_{i}", "panel_0") for i in range(4)] + [("contact", "panel_0", "robot"),
                                                                   ("fixed", "nail_7", "panel_0")]
    assert esec_picture.relation_summary(rels) == ["contact(panel_0, robot)", "fixed({nail_0..3, nail_7}, panel_0)"]
    assert esec_picture.relation_summary([("fixed", "nail_0", "wall"), ("fixed", "nail_1", "wall")]) == [
        "fixed(nail_0..1, wall)"]


# ----------------------------------------------------------------------------------------- the timeline


def test_the_run_timeline(tmp_path: Path, files: dict[str, Path]) -> None:
    log = read_runlog(files["runlog"])
    png = timeline.render_run(log, tmp_path / "run.png")
    assert png.path.read_bytes().startswith(PNG) and png.path.stat().st_size > 10000
    image = pixels(png.path)
    assert image.shape == (640, 1430, 3)  # 13 in wide; 5 lanes and the three legends high, at 110 dpi
    assert area(image, display.STATUS_COLOURS["SUCCESS"]) > 10000  # the guard's lane: true ...
    assert area(image, display.STATUS_COLOURS["FAILURE"]) > 2000  # ... and false from t = 2 to 2.5 s
    safe = tmp_path / "safe.jsonl"
    safe.write_text(files["runlog"].read_text(encoding="utf-8").replace('{"separation": false}',
                                                                        '{"separation": true}'), encoding="utf-8")
    never_false = pixels(timeline.render_run(read_runlog(safe), tmp_path / "safe.png").path)
    assert never_false.shape == image.shape and (never_false != image).any(axis=-1).sum() > 1000
    assert area(never_false, display.STATUS_COLOURS["FAILURE"]) == 0
    svg = timeline.render_run(log, tmp_path / "run.svg").path.read_text(encoding="utf-8")
    assert "guard separation false (halted)" in svg  # the cause of the wait, in the legend
    assert "the worker acts here" in svg and "success in 3.5 s: panel installed" in svg


@pytest.mark.parametrize("team, lanes", [
    (False, {"robot": ("robot", "decision", "waiting", "guard: separation")}),
    (True, {"ugv": ("ugv", "ugv decision", "ugv waiting", "ugv guard: separation"),
            "arm": ("arm", "arm decision", "arm waiting", "arm guard: gap")}),
], ids=["one robot", "two robots"])
def test_the_timeline_has_a_lane_per_robot(tmp_path: Path, files: dict[str, Path], team: bool,
                                           lanes: dict[str, tuple[str, ...]]) -> None:
    log = read_runlog(write_team_log(tmp_path / "team.jsonl") if team else files["runlog"])
    drawn = timeline.run_lanes(log)
    assert {lane.name: lane.rows for lane in drawn} == lanes
    assert [len(lane.log.ticks) for lane in drawn] == [7] * len(lanes)
    svg = timeline.render_run(log, tmp_path / "run.svg").path.read_text(encoding="utf-8")
    for rows in lanes.values():
        for row in rows:
            assert row in svg, row
    assert ("carrying the panel" in svg) != team  # the worker's lane; a team log without a worker has none
    if team:
        assert "guard separation false (halted)" in svg and "guard gap false (halted)" in svg
        assert "why the robots waited" in svg and "robots ugv, arm" in svg
        height = pixels(timeline.render_run(log, tmp_path / "run.png").path).shape[0]
        assert height > 640  # eight rows against the single robot's five


def test_a_timeline_is_not_dot(tmp_path: Path, files: dict[str, Path]) -> None:
    with pytest.raises(ValueError, match=r"run.dot: expected a file name ending in .png, .svg, found '.dot'"):
        timeline.render_run(read_runlog(files["runlog"]), tmp_path / "run.dot")


# ----------------------------------------------------------------------------------------- bad inputs


def test_an_unknown_extension_or_directory(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"tree.jpg: expected a file name ending in .png, .svg, .dot, found '.jpg'"):
        display.render_tree(example_tree(), tmp_path / "tree.jpg")
    with pytest.raises(ValueError, match="found no extension"):
        display.render_tree(example_tree(), tmp_path / "tree")
    with pytest.raises(FileNotFoundError, match="no directory"):
        display.render_tree(example_tree(), tmp_path / "missing" / "tree.png")


@pytest.mark.skipif(shutil.which("dot") is not None, reason="Graphviz is installed")
def test_asking_for_graphviz_without_it(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="Graphviz's 'dot' is not installed"):
        display.render_tree(example_tree(), tmp_path / "tree.png", renderer="graphviz")


# ------------------------------------------------------------------------------------------- the commands


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="wrc")
    add_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_wrc_viz_tree_with_statuses_from_a_run_log(tmp_path: Path, files: dict[str, Path],
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "tree.dot"
    assert run(["viz", "tree", str(files["policy"]), "--guards", str(files["guards"]), "-o", str(out),
                "--runlog", str(files["runlog"]), "--at", "2.2"]) == 0
    text = out.read_text(encoding="utf-8")
    assert "at t = 2 s (decision position, active position)" in text
    assert "worker_robot_distance >= robot_speed * reaction_time + margin" in text.replace("\\n", " ")
    assert display.STATUS_COLOURS["FAILURE"] in text  # guard: separation was FAILURE at t = 2
    assert f"wrote {out} (dot-source)" in capsys.readouterr().out
    png = tmp_path / "tree.png"
    assert run(["viz", "tree", str(files["policy"]), "--guards", str(files["guards"]), "-o", str(png),
                "--renderer", "matplotlib"]) == 0
    assert png.read_bytes().startswith(PNG)
    guarded = pixels(png)
    unguarded_png = tmp_path / "unguarded.png"
    assert run(["viz", "tree", str(files["policy"]), "--no-guards", "-o", str(unguarded_png),
                "--renderer", "matplotlib"]) == 0
    unguarded = pixels(unguarded_png)
    assert area(guarded, display.KIND_COLOURS["guard"]) > 5000
    assert area(unguarded, display.KIND_COLOURS["guard"]) < 1000  # only the legend's swatch
    assert area(guarded, display.KIND_COLOURS["skill"]) > 5000 and area(unguarded, display.KIND_COLOURS["skill"]) > 5000
    assert guarded.shape[0] > unguarded.shape[0]  # the guards are a level of their own


def test_wrc_viz_esec_and_run(tmp_path: Path, files: dict[str, Path]) -> None:
    assert run(["viz", "esec", str(files["policy"]), "--guards", str(files["guards"]), "-o",
                str(tmp_path / "esec.svg"), "--renderer", "matplotlib"]) == 0
    assert is_svg(tmp_path / "esec.svg")
    assert "[separation]" in (tmp_path / "esec.svg").read_text(encoding="utf-8")  # the guards of a transition
    for guards, name in ((["--guards", str(files["guards"])], "guarded.png"), (["--no-guards"], "unguarded.png")):
        assert run(["viz", "esec", str(files["policy"]), *guards, "-o", str(tmp_path / name),
                    "--renderer", "matplotlib"]) == 0
    guarded, unguarded = pixels(tmp_path / "guarded.png"), pixels(tmp_path / "unguarded.png")
    assert guarded.shape == unguarded.shape == (1249, 2206, 3)
    # the robot's transitions are labelled with their guards, in the robot's colour
    assert area(guarded, esec_picture.ROBOT_COLOUR) > area(unguarded, esec_picture.ROBOT_COLOUR) + 200
    assert run(["viz", "run", str(files["runlog"]), "-o", str(tmp_path / "run.png")]) == 0
    assert (tmp_path / "run.png").read_bytes().startswith(PNG)
    drawn = timeline.render_run(read_runlog(files["runlog"]), tmp_path / "direct.png")
    assert np.array_equal(pixels(tmp_path / "run.png"), pixels(drawn.path))  # the timeline of that log


def test_wrc_viz_bad_inputs(tmp_path: Path, files: dict[str, Path]) -> None:
    with pytest.raises(FileNotFoundError, match="nope.yaml: no such policy file"):
        run(["viz", "esec", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "x.png")])
    with pytest.raises(ValueError, match="expected a file name ending in .png, .svg, .dot, found '.gif'"):
        run(["viz", "esec", str(files["policy"]), "-o", str(tmp_path / "x.gif")])
    with pytest.raises(ValueError, match="--at needs --runlog"):
        run(["viz", "tree", str(files["policy"]), "--no-guards", "-o", str(tmp_path / "x.png"), "--at", "1"])
    team = str(write_team_log(tmp_path / "team.jsonl"))
    tree = ["viz", "tree", str(files["policy"]), "--no-guards", "-o", str(tmp_path / "x.png"), "--runlog"]
    with pytest.raises(ValueError, match="team.jsonl: the run log holds the robots ugv, arm; say whose tree with "
                                         "--agent NAME"):
        run([*tree, team])
    with pytest.raises(ValueError, match="team.jsonl: no robot 'crane' in the run log; it holds ugv, arm"):
        run([*tree, team, "--agent", "crane"])
    with pytest.raises(ValueError, match=r"run.jsonl: no robot 'arm' in the run log; it is a single robot's"):
        run([*tree, str(files["runlog"]), "--agent", "arm"])
    assert run([*tree, team, "--agent", "arm"]) == 0
    bad = tmp_path / "bad.jsonl"
    bad.write_text(RUNLOG_TEXT.replace('"t": 1.5, "decision"', '"t": "later", "decision"'), encoding="utf-8")
    with pytest.raises(ValueError, match=r"bad.jsonl:7: t: expected a finite number of seconds, found \"later\""):
        run(["viz", "run", str(bad), "-o", str(tmp_path / "run.png")])


def test_a_written_picture_reads_as_its_path_and_renderer(tmp_path: Path) -> None:
    from executive.picture import Rendered

    assert str(Rendered(tmp_path / "tree.png", "matplotlib")) == f"{tmp_path / 'tree.png'} (drawn with matplotlib)"
