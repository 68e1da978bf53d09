"""The MCAP export of a run log (executive.mcap_export, ``wrc export-run``): written from synthetic run logs of one
and of two robots, read back with the ROS 2 decoder, every message of every channel decoded; a run log without pose
records; bad input named in one line, and nothing on disk changed."""

from __future__ import annotations

import base64
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("mcap_ros2")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from executive.cli import main  # noqa: E402
from executive.mcap_export import McapExportError, export_mcap, message_definition  # noqa: E402

HEADER = {"kind": "runlog", "format": "wrc-run/1", "task": "panel_installation", "subject": 4, "seed": 21,
          "tick_hz": 30.0}
SCENE = {"kind": "scene", "t": 0.0, "bodies": {"wall": {"box": [0.05, 2.0, 1.5], "rgba": [0.8, 0.8, 0.8, 1]},
                                               "panel_0": {"box": [0.6, 0.3, 0.01], "rgba": [0.2, 0.4, 0.9, 1]},
                                               "worker/0": {"capsule": [0.2, 1.0], "rgba": [1, 0.5, 0, 1]},
                                               "worker/1": {"capsule": [0.1, 0.0]},
                                               "nail_0": {"cylinder": [0.002, 0.05]},
                                               "robot": {"urdf": "robot_models/mobile_manipulator/robot.urdf"}},
         "camera": {"robot": {"fov": 60, "width": 3, "height": 2, "near": 0.1, "far": 5.0}}}
STILL = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
# 2 x 3 label image: value 1 is the panel, 0 nothing
PIXELS = bytes([0, 1, 1, 0, 0, 1])


def _poses(t: float, robots: Sequence[str]) -> dict[str, Any]:
    """A poses record: the wall still, the panel 0.1 m higher each 0.1 s (a quaternion not of unit length), each
    robot's base still and tool moving, one joint each, a still camera."""
    return {"kind": "poses", "t": t, "bodies": {"wall": STILL, "panel_0": [0.5, 0.0, t, 0.0, 0.0, 0.0, 2.0]},
            "links": {r: {"base_link": [0.0, 0.0, 0.0, 0, 0, 0, 1], "tool0": [0.3, 0.0, 1.0 + t, 0, 0, 0, 1]}
                      for r in robots},
            "joints": {r: {"shoulder": 0.5 + t, "elbow": -t} for r in robots},
            "cameras": {r: [0.0, 0.0, 1.5, 0, 0, 0, 1] for r in robots}}


def _image(t: float, robot: str) -> dict[str, Any]:
    return {"kind": "image", "t": t, "camera": robot, "width": 3, "height": 2, "encoding": "mono8",
            "labels": ["", "panel_0"], "data": base64.b64encode(PIXELS).decode()}


def _ticks(agent: str | None) -> list[dict[str, Any]]:
    """Three ticks: wait, then grasp running (the node grasp() RUNNING), then the guard false."""
    extra = {"agent": agent} if agent else {}
    statuses = [{"act": "RUNNING", "grasp()": "INVALID", "wait": "RUNNING"},
                {"act": "RUNNING", "grasp()": "RUNNING", "wait": "INVALID"},
                {"act": "RUNNING", "grasp()": "RUNNING", "wait": "INVALID"}]
    return [{"kind": "tick", "t": round(i / 30, 4), "observed": ["floor", "panel_0", "robot"],
             "relations": [["contact", "floor", "robot"]], "static": ["s0", "s1"], "dynamic": ["s1"],
             "decision": "wait" if i == 0 else "grasp", "note": "the worker acts here" if i == 0 else "",
             "active": None if i == 0 else "grasp", "guards": {"separation": i < 2},
             "variables": {"worker_robot_distance": 1.5 - i * 0.25, "slot": 0}, "statuses": statuses[i],
             "feedback": "grasp(): reaching" if i else "", "worker": "carrying the panel", **extra}
            for i in range(3)]


def _events(agent: str | None) -> list[dict[str, Any]]:
    extra = {"agent": agent} if agent else {}
    return [{"kind": "event", "t": 0.0333, "event": "skill_started", "behaviour": "grasp", "detail": "", **extra},
            {"kind": "event", "t": 0.0667, "event": "gave_up", "behaviour": "grasp", "detail": "three failures",
             "attempts": 3, **extra}]


OUTCOME = {"kind": "outcome", "t": 0.2, "success": True, "reason": "success", "panels": [{"panel": "panel_0"}]}


def _write(path: Path, records: Sequence[dict[str, Any]]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return path


def _changes(t: float) -> dict[str, Any]:
    """A poses record of what changed since 0.1 s: the panel and the shoulder only (the rest is as it was)."""
    whole = _poses(t, ["robot"])
    return {"kind": "poses", "t": t, "bodies": {"panel_0": whole["bodies"]["panel_0"]},
            "links": {"robot": {}}, "joints": {"robot": {"shoulder": 0.5 + t}}, "cameras": {}}


def one_robot_records(poses: bool = True) -> list[dict[str, Any]]:
    scene = [SCENE, _poses(0.0, ["robot"]), _poses(0.1, ["robot"]), _changes(0.2), _image(0.1, "robot")] \
        if poses else []
    return [HEADER, *scene, *_ticks(None), *_events(None), OUTCOME]  # times go back only from one kind to another


def two_robot_records() -> list[dict[str, Any]]:
    header = {**HEADER, "task": "window_installation", "agents": ["ugv", "arm"]}
    ticks = [tick for pair in zip(_ticks("ugv"), _ticks("arm")) for tick in pair]
    return [header, *(_poses(t, ["ugv", "arm"]) for t in (0.0, 0.1)), _image(0.1, "arm"), *ticks, *_events("arm"),
            OUTCOME]


def decode(path: Path) -> dict[str, list[tuple[str, int, Any]]]:
    """Topic -> [(schema name, log time, decoded message)] of every message of the file."""
    found: dict[str, list[tuple[str, int, Any]]] = {}
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            found.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
    return found


def metadata(path: Path) -> dict[str, dict[str, str]]:
    with open(path, "rb") as handle:
        return {m.name: dict(m.metadata) for m in make_reader(handle).iter_metadata()}


def channels(found: dict[str, list[tuple[str, int, Any]]]) -> dict[str, tuple[str, int]]:
    return {topic: (items[0][0], len(items)) for topic, items in found.items()}


@pytest.fixture(scope="module")
def one(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, list[tuple[str, int, Any]]]]:
    folder = tmp_path_factory.mktemp("one")
    out = folder / "run.mcap"
    export_mcap(_write(folder / "run.jsonl", one_robot_records()), out)
    return out, decode(out)


def test_the_output_has_a_new_file_s_permissions(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    plain = one[0].with_name("plain.txt")
    plain.write_text("")
    assert one[0].stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_one_robot_channels(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    # the wall, the base link and the camera never move: /tf_static once; the panel and the tool on /tf
    assert channels(one[1]) == {
        "/tf_static": ("tf2_msgs/msg/TFMessage", 1), "/tf": ("tf2_msgs/msg/TFMessage", 3),
        "/joint_states": ("sensor_msgs/msg/JointState", 3),
        "/camera/image": ("sensor_msgs/msg/Image", 1), "/camera/labels": ("wrc_msgs/msg/ImageLabels", 1),
        "/camera/camera_info": ("sensor_msgs/msg/CameraInfo", 1), "/scene": ("visualization_msgs/msg/MarkerArray", 1),
        "/tree": ("wrc_msgs/msg/BehaviourTree", 3), "/decision": ("wrc_msgs/msg/Decision", 3),
        "/observation": ("wrc_msgs/msg/Observation", 3), "/variables": ("wrc_msgs/msg/MonitoredVariables", 3),
        "/events": ("wrc_msgs/msg/Event", 2), "/outcome": ("wrc_msgs/msg/Outcome", 1),
        "/rosout": ("rcl_interfaces/msg/Log", 3)}


def test_one_robot_poses(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    found = one[1]
    static = {tf.child_frame_id: tf for tf in found["/tf_static"][0][2].transforms}
    assert sorted(static) == ["robot/base_link", "robot/camera", "wall"]
    assert static["wall"].header.frame_id == "world" and static["wall"].transform.translation.x == 1.0
    _, log_time, tf = found["/tf"][1]
    assert log_time == 100_000_000
    moving = {t.child_frame_id: t for t in tf.transforms}
    assert sorted(moving) == ["panel_0", "robot/tool0"]
    panel = moving["panel_0"]
    assert (panel.header.stamp.sec, panel.header.stamp.nanosec) == (0, 100_000_000)
    assert (panel.transform.translation.x, panel.transform.translation.z) == (0.5, 0.1)
    assert panel.transform.rotation.w == 1.0  # normalised from 2.0
    # at 0.2 s only the panel and the shoulder changed: the tool and the elbow are as at 0.1 s
    last = {t.child_frame_id: t.transform.translation.z for t in found["/tf"][2][2].transforms}
    assert last == {"panel_0": 0.2, "robot/tool0": 1.1}
    joints = found["/joint_states"][2][2]
    assert list(joints.name) == ["shoulder", "elbow"] and list(joints.position) == [0.7, -0.1]


def test_one_robot_camera(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    image = one[1]["/camera/image"][0][2]
    labels = one[1]["/camera/labels"][0][2]
    assert (image.width, image.height, image.step, image.encoding) == (3, 2, 3, "mono8")
    assert bytes(image.data) == PIXELS
    assert image.header.frame_id == labels.header.frame_id == "robot/camera"
    assert list(labels.labels) == ["", "panel_0"]
    info = one[1]["/camera/camera_info"][0][2]  # fov 60 degrees over 2 pixels: f = 1 / tan(30 degrees)
    assert (info.width, info.height, info.header.frame_id) == (3, 2, "robot/camera")
    assert list(info.k) == pytest.approx([3 ** 0.5, 0, 1.5, 0, 3 ** 0.5, 1.0, 0, 0, 1])


def test_one_robot_scene_markers(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    # in each body's frame: a box twice its half extents, a capsule as a cylinder and its end spheres (a sphere when
    # its length is 0), a cylinder; the robot (a URDF) has none
    markers = one[1]["/scene"][0][2].markers
    drawn = [(m.header.frame_id, m.type, (m.scale.x, m.scale.y, m.scale.z), m.pose.position.z, m.frame_locked)
             for m in markers]
    assert drawn == [  # doubling is exact in floating point
        ("wall", 1, (0.1, 4.0, 3.0), 0.0, True), ("panel_0", 1, (1.2, 0.6, 0.02), 0.0, True),
        ("worker/0", 3, (0.4, 0.4, 1.0), 0.0, True), ("worker/0", 2, (0.4, 0.4, 0.4), 0.5, True),
        ("worker/0", 2, (0.4, 0.4, 0.4), -0.5, True), ("worker/1", 2, (0.2, 0.2, 0.2), 0.0, True),
        ("nail_0", 3, (0.004, 0.004, 0.05), 0.0, True)]
    assert (markers[0].color.r, markers[0].color.a) == pytest.approx((0.8, 1.0))
    assert [m.id for m in markers if m.header.frame_id == "worker/0"] == [0, 1, 2]


def test_one_robot_tree_decision_variables(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    found = one[1]
    trees = [msg for _, _, msg in found["/tree"]]
    # tick 0: grasp() INVALID (not active); tick 1: RUNNING, the statuses changed; tick 2: the same as tick 1
    status = [{b.name: (b.status, b.is_active) for b in tree.behaviours}["grasp()"] for tree in trees]
    assert status == [(1, False), (2, True), (2, True)]
    assert [tree.changed for tree in trees] == [True, True, False]
    assert (trees[1].active, trees[1].feedback) == ("grasp", "grasp(): reaching")
    decisions = [msg for _, _, msg in found["/decision"]]
    assert [(d.decision, d.note, d.active) for d in decisions[:2]] == [("wait", "the worker acts here", ""),
                                                                     ("grasp", "", "grasp")]
    assert (list(decisions[0].static_candidates), list(decisions[0].dynamic_candidates)) == (["s0", "s1"], ["s1"])
    observation = found["/observation"][0][2]
    assert [(r.type, r.a, r.b) for r in observation.relations] == [("contact", "floor", "robot")]
    assert observation.worker == "carrying the panel"
    last = found["/variables"][2][2]
    assert {v.name: v.value for v in last.variables} == {"worker_robot_distance": 1.0, "slot": 0.0}
    assert {g.name: g.value for g in last.guards} == {"separation": False}


def test_one_robot_events_outcome_metadata(one: tuple[Path, dict[str, list[tuple[str, int, Any]]]]) -> None:
    gave_up = one[1]["/events"][1][2]
    assert (gave_up.event, gave_up.behaviour, gave_up.detail) == ("gave_up", "grasp", "three failures")
    assert {f.key: f.value for f in gave_up.fields} == {"attempts": "3"}
    logged = [(m.level, m.name, m.msg) for _, _, m in one[1]["/rosout"]]
    assert logged == [(20, "executive", "skill_started grasp"), (40, "executive", "gave_up grasp: three failures"),
                      (20, "outcome", "success: success")]
    outcome = one[1]["/outcome"][0][2]
    assert (outcome.success, outcome.reason) == (True, "success")
    assert {f.key: json.loads(f.value) for f in outcome.fields} == {"panels": [{"panel": "panel_0"}]}
    meta = metadata(one[0])
    assert meta["runlog"]["task"] == "panel_installation" and meta["runlog"]["seed"] == "21"
    assert json.loads(meta["scene"]["bodies"])["wall"]["box"] == [0.05, 2.0, 1.5]


def test_two_robots_per_agent_topics(tmp_path: Path) -> None:
    out = tmp_path / "team.mcap"
    exported = export_mcap(_write(tmp_path / "team.jsonl", two_robot_records()), out)
    found = decode(out)
    per_agent = {f"/{a}/{name}": (schema, 3) for a in ("ugv", "arm") for name, schema in (
        ("tree", "wrc_msgs/msg/BehaviourTree"), ("decision", "wrc_msgs/msg/Decision"),
        ("observation", "wrc_msgs/msg/Observation"), ("variables", "wrc_msgs/msg/MonitoredVariables"))}
    assert channels(found) == {
        "/tf_static": ("tf2_msgs/msg/TFMessage", 1), "/tf": ("tf2_msgs/msg/TFMessage", 2),
        "/ugv/joint_states": ("sensor_msgs/msg/JointState", 2), "/arm/joint_states": ("sensor_msgs/msg/JointState", 2),
        "/arm/camera/image": ("sensor_msgs/msg/Image", 1), "/arm/camera/labels": ("wrc_msgs/msg/ImageLabels", 1),
        **per_agent, "/arm/events": ("wrc_msgs/msg/Event", 2), "/outcome": ("wrc_msgs/msg/Outcome", 1),
        "/rosout": ("rcl_interfaces/msg/Log", 3)}
    assert {(c.topic, c.schema, c.messages) for c in exported.channels} == {
        (topic, schema, n) for topic, (schema, n) in channels(found).items()}
    assert [m.name for _, _, m in found["/rosout"]] == ["arm", "arm", "outcome"]
    frames = {t.child_frame_id for t in found["/tf"][0][2].transforms}
    assert frames == {"panel_0", "ugv/tool0", "arm/tool0"}
    assert found["/arm/camera/image"][0][2].header.frame_id == "arm/camera"


def test_without_poses(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # a run log as wrc run writes it without pose logging: no tf, no joints, no camera; the rest as ever
    out = tmp_path / "plain.mcap"
    assert main(["export-run", str(_write(tmp_path / "plain.jsonl", one_robot_records(poses=False))),
                 "--format", "mcap", "-o", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {out}: 7 channels, 18 messages")
    assert sorted(channels(decode(out))) == ["/decision", "/events", "/observation", "/outcome", "/rosout", "/tree",
                                             "/variables"]
    assert "scene" not in metadata(out)


def _bad_pose(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    records[2]["bodies"]["panel_0"] = [0.5, 0.0]
    return records


def _bad_image(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    records[5]["data"] = base64.b64encode(b"\x00\x01").decode()
    return records


def _bad_label(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    records[5]["data"] = base64.b64encode(bytes([0, 1, 2, 0, 0, 1])).decode()
    return records


def _bad_shape(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    records[1]["bodies"] = {**records[1]["bodies"], "wall": {"box": [0.05, 2.0]}}
    return records


def _bad_tick(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    records[7]["statuses"]["act"] = "BUSY"
    return records


@pytest.mark.parametrize("spoil, message", [
    (_bad_pose, r"run\.jsonl:3: bodies\.panel_0: expected \[x, y, z, qx, qy, qz, qw\] .*, found \[0\.5, 0\.0\]$"),
    (_bad_image, r"run\.jsonl:6: data: expected 6 bytes \(3 x 2 mono8\), found 2$"),
    (_bad_label, r"run\.jsonl:6: data: a pixel value 2 has no label; expected values below 2 .*$"),
    (_bad_shape, r"run\.jsonl:2: bodies\.wall\.box: expected \[hx, hy, hz\] \(numbers >= 0, metres\), "
                 r"found \[0\.05, 2\.0\]$"),
    (_bad_tick, r"run\.jsonl:8: statuses\.act: expected one of RUNNING, SUCCESS, FAILURE, INVALID, found \"BUSY\"$"),
])
def test_bad_run_log_leaves_the_output(tmp_path: Path, spoil: Any, message: str) -> None:
    runlog = _write(tmp_path / "run.jsonl", spoil(one_robot_records()))
    out = tmp_path / "run.mcap"
    out.write_bytes(b"the previous export")
    with pytest.raises(McapExportError, match=message) as caught:
        export_mcap(runlog, out)
    assert "\n" not in str(caught.value)
    assert out.read_bytes() == b"the previous export"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl", "run.mcap"]


def test_an_interrupted_run_log_is_exported_with_a_warning(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    runlog = _write(tmp_path / "cut.jsonl", one_robot_records(poses=False))
    with open(runlog, "a", encoding="utf-8") as handle:
        handle.write('{"kind": "tick", "t": 0.1, "deci')
    assert main(["export-run", str(runlog), "-o", str(tmp_path / "cut.mcap")]) == 0
    captured = capsys.readouterr()
    assert "warning: " in captured.err and "interrupted" in captured.err
    assert len(decode(tmp_path / "cut.mcap")["/tree"]) == 3


def test_malformed_line_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    runlog = tmp_path / "run.jsonl"
    runlog.write_text(json.dumps(HEADER) + "\n{not json\n" + json.dumps(_ticks(None)[0]) + "\n", encoding="utf-8")
    assert main(["export-run", str(runlog), "-o", str(tmp_path / "run.mcap")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{runlog}:2:" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl"]


@pytest.mark.parametrize("output, message", [
    ("missing/run.mcap", r"missing/run\.mcap: output: no folder .*missing; expected an existing folder$"),
    ("run.bag", r"run\.bag: output: expected a file name ending in \.mcap, found '\.bag'$"),
])
def test_bad_output(tmp_path: Path, output: str, message: str) -> None:
    runlog = _write(tmp_path / "run.jsonl", one_robot_records())
    with pytest.raises(McapExportError, match=message):
        export_mcap(runlog, tmp_path / output)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.jsonl"]


def test_definitions_are_concatenated_with_their_dependencies() -> None:
    text = message_definition("tf2_msgs/msg/TFMessage")
    assert text.startswith("geometry_msgs/TransformStamped[] transforms\n")
    sections = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert sections == ["MSG: geometry_msgs/TransformStamped", "MSG: std_msgs/Header", "MSG: geometry_msgs/Transform",
                        "MSG: builtin_interfaces/Time", "MSG: geometry_msgs/Vector3", "MSG: geometry_msgs/Quaternion"]
    with pytest.raises(FileNotFoundError, match="no definition of the message wrc_msgs/Nothing shipped"):
        message_definition("wrc_msgs/msg/Nothing")
