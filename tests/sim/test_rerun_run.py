"""One short panel episode with its poses logged and teed live to the Rerun viewer (sim.bodylog,
executive.rerun_view): the run log's scene, poses and image records, and the saved .rrd read back with Rerun's own
chunk reader, live and replayed alike. The window site's records from a reset world, without running it."""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rerun")

from executive.runlog import read_runlog  # noqa: E402
from executive.rerun_view import ViewerTarget, close_view, open_view, rrd_summary  # noqa: E402
from sim.panel_installation.run import compile_for, run_episode, shipped  # noqa: E402
from sim.panel_installation.worker import Subject  # noqa: E402

SECONDS = 2.0


@pytest.fixture(scope="module")
def episode(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[dict[str, Any]], Path, Path]:
    folder = tmp_path_factory.mktemp("rerun_run")
    log, live, replay = folder / "run.jsonl", folder / "live.rrd", folder / "replay.rrd"
    compiled = compile_for(shipped("policy.yaml"), shipped("guards.yaml"), None)
    view = open_view(ViewerTarget(save=str(live)))
    try:
        run_episode(compiled, subject=Subject.draw(0, 1), seed=1, max_time=SECONDS, log_path=log, log_poses=True,
                    log_sink=view.add, policy=str(shipped("policy.yaml")), guards=str(shipped("guards.yaml")))
    finally:
        close_view(view)
    records = [json.loads(line) for line in log.read_text().splitlines()]
    read = read_runlog(log)
    assert read.scene == records[1] and len(read.poses) == len(read.ticks) and read.images
    again = open_view(ViewerTarget(save=str(replay)))
    again.add_all(records)
    close_view(again)
    return records, live, replay


def _kinds(records: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    return [r for r in records if r["kind"] == kind]


def test_the_run_log_holds_scene_poses_and_images(episode: tuple[list[dict[str, Any]], Path, Path]) -> None:
    records = episode[0]
    assert [r["kind"] for r in records[:2]] == ["runlog", "scene"]
    scene = records[1]
    assert scene["bodies"]["robot"]["urdf"].endswith("robot.urdf")
    assert scene["bodies"]["wall"]["box"] == [0.1, 2.5, 1.3]  # half extents of the 5.0 x 2.6 m wall, 0.2 m thick
    assert scene["bodies"]["worker"]["capsule"][0] > 0
    assert scene["camera"]["robot"] == {"fov": 75.0, "width": 64, "height": 48, "near": 0.05, "far": 6.0}
    ticks, poses, images = (_kinds(records, k) for k in ("tick", "poses", "image"))
    assert len(poses) == len(ticks) and [p["t"] for p in poses] == [t["t"] for t in ticks]
    first = poses[0]
    assert set(first["bodies"]) >= {"wall", "worker", "panel_0", "robot"}
    assert {"chassis", "tool0"} <= set(first["links"]["robot"]) and first["joints"]["robot"]
    assert len(first["cameras"]["robot"]) == 7
    # The camera's 10 Hz, rendered on the 30 Hz ticks: every third or fourth tick.
    assert SECONDS * 30 / 4 <= len(images) <= SECONDS * 10 + 1
    image = images[0]
    pixels = base64.b64decode(image["data"])
    assert len(pixels) == 64 * 48 and image["labels"][0] == "" and max(pixels) < len(image["labels"])
    assert "wall" in image["labels"]


def test_live_and_replayed_recordings_hold_the_same(episode: tuple[list[dict[str, Any]], Path, Path]) -> None:
    records, live, replay = episode
    summary = rrd_summary(live)
    assert summary == rrd_summary(replay)
    ticks = len(_kinds(records, "tick"))
    assert summary["/plots/separation/robot/worker_robot_distance"]["Scalars:scalars"] == ticks
    assert summary["/world/cameras/robot/image"]["SegmentationImage:buffer"] == len(_kinds(records, "image"))
    moved = sum(1 for p in _kinds(records, "poses") if "worker" in p["bodies"])
    assert summary["/world/worker"]["Transform3D:translation"] == moved
    assert summary["/world/robot/chassis/visual_0"]["Boxes3D:half_sizes"] == 1
    assert summary["/tree/robot"]["GraphEdges:edges"] == 1


def test_the_window_site_logs_both_robots_and_only_what_moved() -> None:
    from sim.bodylog import BodyLog
    from sim.window_installation.world import WindowWorld

    with WindowWorld("window_installation") as w:
        w.reset(5)
        robots = {agent: (robot.body_id, w.models[agent].urdf_path) for agent, robot in w.robots.items()}
        bodies = BodyLog(w.physics.client, {w.wall_id: "wall", w.window_id: "window"}, robots)
        scene = bodies.scene()
        assert {"ugv", "arm", "window"} <= set(scene["bodies"]) and scene["camera"] == {}
        assert [name for name in scene["bodies"] if name.startswith("wall/")]  # the wall: one box per part
        first = bodies.poses(w.time)
        assert set(first["links"]) == {"ugv", "arm"} and "lbr_iiwa_link_7" in first["links"]["arm"]
        again = bodies.poses(w.time)  # nothing moved in between
        assert again["bodies"] == {} and again["links"] == {"ugv": {}, "arm": {}}
