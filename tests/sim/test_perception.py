"""The robot's camera: what is out of view or hidden is not seen."""

from __future__ import annotations

import numpy as np
import pybullet as p

from sim.episode import Episode
from sim.worker import Subject


def _in_front(episode: Episode, distance: float) -> np.ndarray:
    eye, forward, _ = episode.perception.camera_frame()
    return eye + distance * forward


def test_camera_misses_out_of_view_and_occluded_entities(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    perception, scene, c = episode.perception, episode.scene, episode.physics.client
    perception.mode = "segmentation"
    seen = perception.visible_entities()
    assert "table" not in seen and "nail_gun" not in seen  # behind the robot's camera
    gun_at = _in_front(episode, 0.6)
    p.resetBasePositionAndOrientation(scene.gun_id, gun_at.tolist(), [0, 0, 0, 1], physicsClientId=c)
    assert "nail_gun" in perception.visible_entities()
    panel_at = _in_front(episode, 0.3)  # a panel square across the line of sight hides the gun
    p.resetBasePositionAndOrientation(scene.panel_ids[0], panel_at.tolist(), [0, 0, 0, 1], physicsClientId=c)
    seen = perception.visible_entities()
    assert "panel_0" in seen and "nail_gun" not in seen
    perception.mode = "frustum"  # the cheap test has no occlusion
    assert {"panel_0", "nail_gun"} <= perception.visible_entities()
    perception.mode = "segmentation"


def test_observation_keeps_only_perceivable_relations(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    obs = episode.observe()
    assert "robot" in obs.entities
    assert all(r[0] == "contact" and r[1] in obs.entities and r[2] in obs.entities for r in obs.relations)
    assert ("contact", "nail_gun", "table") not in obs.relations
