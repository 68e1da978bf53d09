"""The Rerun viewer of run-log records (executive.rerun_view): a synthetic run log saved to an .rrd and read back
with Rerun's own chunk reader; each entity path holds what the records gave it."""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

import numpy as np
import pytest

rr = pytest.importorskip("rerun")

from executive.rerun_view import (ViewerTarget, close_view, open_view, plot_group, rrd_summary,  # noqa: E402
                                  tree_graph, urdf_visuals)

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "robot_models" / "mobile_manipulator" / "robot.urdf"
POLICY = ROOT / "policies" / "panel_installation" / "policy.yaml"
GUARDS = ROOT / "policies" / "panel_installation" / "guards.yaml"
IDENTITY = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]


def _image(t: float) -> dict[str, Any]:
    pixels = np.zeros((4, 6), dtype=np.uint8)
    pixels[:, 3:] = 1  # the right half sees the wall
    return {"kind": "image", "t": t, "camera": "robot", "width": 6, "height": 4, "encoding": "mono8",
            "labels": ["", "wall"], "data": base64.b64encode(pixels.tobytes()).decode()}


def _tick(t: float, distance: float, separation: bool, statuses: dict[str, str]) -> dict[str, Any]:
    return {"kind": "tick", "t": t, "observed": ["robot", "wall"], "relations": [["contact", "floor", "wall"]],
            "static": ["s0", "s1"], "dynamic": ["s1"], "decision": "grasp", "note": "", "active": "grasp",
            "guards": {"separation": separation}, "statuses": statuses, "feedback": "grasp: moving",
            "worker": "waiting", "variables": {"worker_robot_distance": distance, "protective_distance": 0.5,
                                               "robot_speed": 0.1, "stopping_time": 0.2, "nails_on_held_panel": 0}}


def synthetic_log(with_policy: bool) -> list[dict[str, Any]]:
    header: dict[str, Any] = {"kind": "runlog", "format": "wrc-run/1", "task": "panel_installation", "tick_hz": 10}
    if with_policy:
        header.update(policy=str(POLICY), guards=str(GUARDS))
    links = {link: IDENTITY for link in urdf_visuals(URDF)}
    records: list[dict[str, Any]] = [
        header,
        {"kind": "scene", "t": 0.0, "bodies": {"wall": {"box": [0.1, 2.5, 1.3], "rgba": [0.8, 0.8, 0.7, 1]},
                                               "worker": {"capsule": [0.2, 1.3], "rgba": [0.2, 0.6, 0.3, 1]},
                                               "gun": {"cylinder": [0.05, 0.2], "rgba": [0.1, 0.3, 0.8, 1]},
                                               "robot": {"urdf": str(URDF)}},
         "camera": {"robot": {"fov": 75.0, "width": 6, "height": 4, "near": 0.05, "far": 6.0}}},
    ]
    for i in range(3):
        t = 0.1 * i
        statuses = {"perceive": "SUCCESS", "decide": "SUCCESS" if i < 2 else "RUNNING"}
        records.append(_tick(t, 2.0 - i * 0.5, i < 2, statuses))
        records.append({"kind": "poses", "t": t, "bodies": {"worker": [2.0 - i * 0.5, 0, 0.65, 0, 0, 0, 1]},
                        "links": {"robot": links if i == 0 else {"chassis": [0.1 * i, 0, 0, 0, 0, 0, 1]}},
                        "joints": {"robot": {}}, "cameras": {"robot": [0, 0, 1.5, 0, 0, 0, 1]}})
        if i != 1:
            records.append(_image(t))
    records.append({"kind": "event", "t": 0.1, "event": "skill_started", "behaviour": "grasp", "detail": ""})
    records.append({"kind": "event", "t": 0.2, "event": "skill_halted", "behaviour": "grasp",
                    "detail": "guard separation false"})
    records.append({"kind": "outcome", "t": 0.2, "success": False, "reason": "timeout"})
    return records


def _values(path: Path, entity: str, component: str) -> list[Any]:
    """The first instance of one component of one entity in each row of a saved recording, in log order."""
    from rerun.chunk import RrdReader

    out: list[Any] = []
    for chunk in RrdReader(path).stream().to_chunks():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            meta = batch.schema.field(name).metadata or {}
            if meta.get(b"rerun:component") == component.encode():
                out += [v[0] for v in batch.column(name).to_pylist() if v]
    return out


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, dict[str, int]]]:
    path = tmp_path_factory.mktemp("rerun") / "synthetic.rrd"
    view = open_view(ViewerTarget(save=str(path)), name="synthetic")
    view.add_all(synthetic_log(with_policy=False))
    close_view(view)
    return path, rrd_summary(path)


@pytest.mark.parametrize(("entity", "component", "rows"), [
    ("/world/wall", "Boxes3D:half_sizes", 1),
    ("/world/worker", "Capsules3D:radii", 1),
    ("/world/worker", "Transform3D:translation", 3),
    ("/world/gun", "Cylinders3D:radii", 1),
    ("/world/robot/chassis", "Transform3D:translation", 3),
    ("/world/robot/chassis/visual_0", "Boxes3D:half_sizes", 1),
    ("/world/cameras/robot", "Pinhole:image_from_camera", 1),
    ("/world/cameras/robot", "Transform3D:translation", 3),
    ("/world/cameras/robot", "AnnotationContext:context", 1),
    ("/world/cameras/robot/image", "SegmentationImage:buffer", 2),
    ("/world/separation/robot", "Cylinders3D:radii", 3),
    ("/tree/robot", "GraphNodes:colors", 2),
    ("/plots/separation/robot/worker_robot_distance", "Scalars:scalars", 3),
    ("/plots/separation/robot/protective_distance", "Scalars:scalars", 3),
    ("/plots/speed/robot/robot_speed", "Scalars:scalars", 3),
    ("/plots/stopping/robot/stopping_time", "Scalars:scalars", 3),
    ("/plots/nails/robot/nails_on_held_panel", "Scalars:scalars", 3),
    ("/plots/guards/robot/separation", "Scalars:scalars", 3),
    ("/decisions/robot", "TextLog:text", 1),
    ("/events/robot", "TextLog:text", 2),
    ("/status/robot", "TextDocument:text", 1),
    ("/outcome", "TextLog:text", 1),
])
def test_each_entity_path_holds_its_records(saved: tuple[Path, dict[str, dict[str, int]]], entity: str,
                                            component: str, rows: int) -> None:
    assert saved[1].get(entity, {}).get(component) == rows, saved[1].get(entity)


def test_values_read_back(saved: tuple[Path, dict[str, dict[str, int]]]) -> None:
    path = saved[0]
    assert _values(path, "/plots/separation/robot/worker_robot_distance", "Scalars:scalars") == [2.0, 1.5, 1.0]
    assert _values(path, "/world/worker", "Transform3D:translation")[-1] == pytest.approx([1.0, 0.0, 0.65])
    events = _values(path, "/events/robot", "TextLog:text")
    assert events == ["skill_started grasp", "skill_halted grasp: guard separation false"]
    image = _values(path, "/world/cameras/robot/image", "SegmentationImage:buffer")[0]
    assert sorted(set(image)) == [0, 1] and len(image) == 24  # nothing and the wall's class, 6 x 4 pixels
    colours = _values(path, "/world/separation/robot", "Cylinders3D:colors")
    assert colours[0] != colours[-1]  # the separation guard went false: the shape turned red


def test_the_tree_comes_from_the_header_policy(tmp_path: Path) -> None:
    path = tmp_path / "tree.rrd"
    view = open_view(ViewerTarget(save=str(path)))
    view.add_all(synthetic_log(with_policy=True))
    close_view(view)
    assert not view.warnings
    summary = rrd_summary(path)
    assert summary["/tree/robot"]["GraphEdges:edges"] == 1  # static, once
    graph = view.robots["robot"].tree
    assert graph is not None and len(graph.edges) == len(graph.keys) - 1  # a tree: one parent per node but the root
    assert "perceive" in graph.keys and "decide" in graph.keys


def test_tree_layout_puts_parents_over_their_children() -> None:
    py_trees = pytest.importorskip("py_trees")
    root = py_trees.composites.Sequence("root", memory=False)
    root.add_children([py_trees.behaviours.Success("a"), py_trees.behaviours.Success("b")])
    graph = tree_graph(root)
    assert graph.keys == ["root", "a", "b"]
    assert graph.edges == [("root", "a"), ("root", "b")]
    (rx, ry), (ax, ay), (bx, by) = graph.positions
    assert rx == (ax + bx) / 2 and ry < ay == by


@pytest.mark.parametrize(("name", "group"), [("worker_robot_distance", "separation"),
                                              ("protective_distance", "separation"),
                                              ("stopping_distance", "stopping"), ("stopping_time_ahead", "stopping"),
                                              ("robot_speed", "speed"), ("nails_on_held_panel", "nails"),
                                              ("slot", "other")])
def test_plot_groups(name: str, group: str) -> None:
    assert plot_group(name) == group


def test_urdf_visuals_of_the_mobile_manipulator() -> None:
    visuals = urdf_visuals(URDF)
    assert [v.kind for v in visuals["chassis"]] == ["box", "box"]
    assert all(v.kind == "cylinder" for v in visuals["forearm_link"])


def test_wrc_viz_run_replays_a_run_log_into_an_rrd(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from executive.cli import main

    log, rrd = tmp_path / "run.jsonl", tmp_path / "run.rrd"
    log.write_text("".join(json.dumps(r) + "\n" for r in synthetic_log(with_policy=False)))
    assert main(["viz", "run", str(log), "--rerun", str(rrd), "--rerun-summary"]) == 0
    out = capsys.readouterr().out
    assert f"rerun recording {rrd}" in out
    assert "/world/cameras/robot/image: SegmentationImage:buffer 2, SegmentationImage:format 2" in out
    assert rrd_summary(rrd)["/plots/guards/robot/separation"]["Scalars:scalars"] == 3


def test_wrc_viz_run_needs_a_picture_or_a_viewer(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from executive.cli import main

    log = tmp_path / "run.jsonl"
    log.write_text('{"kind": "runlog", "format": "wrc-run/1"}\n')
    assert main(["viz", "run", str(log)]) == 2
    assert "give -o PICTURE, --rerun [FILE.rrd] or --rerun-connect ADDR" in capsys.readouterr().err


def synthetic_recording() -> list[dict[str, Any]]:
    """A demonstration recording (wrc-demo/1) as ``RecordingWriter`` writes it, with the poses a live feed adds."""
    frame = {"kind": "frame", "relations": [["contact", "floor", "wall"]], "observed": ["robot", "wall"]}
    return [
        {"kind": "header", "format": "wrc-demo/1", "task": "panel_installation", "robot": "robot",
         "entities": [{"id": "robot", "category": "agent", "type": "robot"}], "relations": {"contact": "spatial"},
         "variables": {"worker_robot_distance": "m"}, "subject": {"index": 2}, "seed": 3},
        {"kind": "scene", "t": 0.0, "bodies": {"wall": {"box": [0.1, 2.5, 1.3], "rgba": [0.8, 0.8, 0.7, 1]}}},
        {**frame, "t": 0.0, "variables": {"worker_robot_distance": 2.0}},
        {"kind": "poses", "t": 0.0, "bodies": {"wall": IDENTITY}},
        {"kind": "behaviour", "t": 0.1, "name": "grasp", "params": {"object": "panel_0"}},
        {**frame, "t": 0.1, "variables": {"worker_robot_distance": 1.5}},
        {"kind": "skill_failure", "t": 0.15, "skill": "grasp", "message": "lost the panel"},
        {"kind": "safety", "t": 0.18, "event": "hold", "skill": "grasp", "detail": "separation"},
        {"kind": "outcome", "t": 0.2, "success": True, "reason": "success"},
    ]


@pytest.mark.parametrize(("entity", "component", "rows"), [
    ("/run", "TextDocument:text", 1),
    ("/world/wall", "Transform3D:translation", 1),
    ("/plots/separation/robot/worker_robot_distance", "Scalars:scalars", 2),
    ("/events/robot", "TextLog:text", 3),
    ("/status/robot", "TextDocument:text", 1),
    ("/outcome", "TextLog:text", 1),
])
def test_a_recording_is_viewed_as_the_run_log_that_says_the_same(tmp_path: Path, entity: str, component: str,
                                                                   rows: int) -> None:
    path = tmp_path / "recording.rrd"
    view = open_view(ViewerTarget(save=str(path)), name="recording")
    for record in synthetic_recording():
        view.add_recording(record)
    close_view(view)
    summary = rrd_summary(path)
    assert summary.get(entity, {}).get(component) == rows, summary.get(entity)
    if entity == "/events/robot":
        assert _values(path, entity, "TextLog:text") == [
            "skill_started grasp: {'object': 'panel_0'}", "skill_failed grasp: lost the panel",
            "safety_hold grasp: separation"]
