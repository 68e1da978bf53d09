"""The ray-cast camera model sees what the segmentation render sees: occlusion by colliding and non-colliding bodies."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.subject import Subject

FAR_AWAY = [0.0, -8.0, 0.3]
"""Where a body is put to take it out of the camera's view."""

# Each case puts bodies on the camera's axis at view depths (m) (a missing body goes far out of view) and states
# which of the entities of interest are seen. The gun is a colliding body; the worker's capsule and hands are not
# (PyBullet's own ray test cannot see them, the render does).
CASES = [
    ("gun_alone", {"gun": 0.6}, {"nail_gun": True, "panel_0": False, "worker": False}),
    ("panel_hides_gun", {"gun": 0.9, "panel": 0.4}, {"nail_gun": False, "panel_0": True, "worker": False}),
    ("worker_hides_gun", {"gun": 1.6, "worker": 0.9}, {"nail_gun": False, "panel_0": False, "worker": True}),
    ("gun_before_worker", {"gun": 0.5, "worker": 1.5}, {"nail_gun": True, "panel_0": False, "worker": True}),
    ("hand_hides_gun", {"gun": 0.9, "hand": 0.25}, {"nail_gun": False, "panel_0": False, "worker": True}),
    ("gun_behind_camera", {"gun": -0.5}, {"nail_gun": False, "panel_0": False, "worker": False}),
]


def _place(episode: Episode, where: dict[str, float]) -> None:
    eye, forward, _ = episode.perception.camera_frame()
    scene, worker, c = episode.scene, episode.worker, episode.physics.client
    bodies = {"gun": scene.gun_id, "panel": scene.panel_ids[0], "worker": worker.body_id,
              "hand": worker.hand_ids["right"]}
    for name, body in bodies.items():
        at = (eye + where[name] * forward).tolist() if name in where else FAR_AWAY
        if name not in where and name == "hand":
            at = [0.0, -8.0, 2.5]
        p.resetBasePositionAndOrientation(body, at, [0, 0, 0, 1], physicsClientId=c)
    p.resetBasePositionAndOrientation(worker.hand_ids["left"], [0.0, -8.0, 3.0], [0, 0, 0, 1], physicsClientId=c)


@pytest.mark.parametrize(("where", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_raycast_sees_what_the_render_sees(episode: Episode, where: dict[str, float],
                                           expected: dict[str, bool]) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    _place(episode, where)
    perception = episode.perception
    rays = perception.raycast_visible()
    perception.mode = "segmentation"
    render = perception.visible_entities()
    assert {e: e in rays for e in expected} == expected
    assert {e: e in render for e in expected} == expected


def test_raycast_mode_is_the_ray_model(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    _place(episode, {"gun": 0.6})
    perception = episode.perception
    perception.mode = "raycast"
    try:
        assert perception.visible_entities() == perception.raycast_visible()
        assert "nail_gun" in perception.visible_entities()
    finally:
        perception.mode = "segmentation"


@pytest.mark.parametrize(("hidden", "seen"), [(False, True), (True, False)], ids=["bare", "hidden_by_the_gun"])
def test_raycast_judges_a_nail_head_as_the_render(episode: Episode, hidden: bool, seen: bool) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    scene, perception, c = episode.scene, episode.perception, episode.physics.client
    eye, forward, _ = perception.camera_frame()
    # the panel square across the view at 1 m, its room-side face towards the camera, one nail fired into it
    panel_at = eye + 1.0 * forward
    orn = p.getQuaternionFromEuler([0.0, -float(np.arcsin(forward[2])), float(np.arctan2(forward[1], forward[0]))])
    p.resetBasePositionAndOrientation(scene.panel_ids[0], panel_at.tolist(), orn, physicsClientId=c)
    p.resetBasePositionAndOrientation(scene.gun_id, FAR_AWAY, [0, 0, 0, 1], physicsClientId=c)
    nail = scene.fire_nail(0, "tl")
    head = np.asarray(scene.nail_head(nail))
    if hidden:
        p.resetBasePositionAndOrientation(scene.gun_id, (eye + 0.5 * (head - eye)).tolist(), [0, 0, 0, 1],
                                          physicsClientId=c)
    try:
        rays = perception.raycast_visible()
        perception.mode = "segmentation"
        render = perception.visible_entities()
        assert (nail in rays, nail in render) == (seen, seen)
    finally:
        scene.clear()
