"""The robot's camera: what is out of view or hidden is not seen."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p

from executive.recording import read_recording
from sim.panel_installation.episode import Episode
from sim.panel_installation.subject import Subject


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


def _nails_on_panel(relations: object, panel: str = "panel_0") -> set[str]:
    return {a for r, a, b in relations if r == "contact" and b == panel and a.startswith("nail_")  # type: ignore[attr-defined]
            and a[5:].isdigit()}


def test_the_camera_sees_the_nails_of_the_held_panel(default_recording: Path) -> None:
    """After the k-th nail, the robot sees exactly k nails in contact with the panel it holds (checked at the last
    observation before the next nail or the release; never more than k in between)."""
    frames = read_recording(default_recording).frames
    views = [f for f in frames if f.observed is not None]
    fired: list[float] = []  # times at which the ground truth gains a nail on panel_0
    for f in frames:
        if len(_nails_on_panel(f.relations)) > len(fired):
            fired.append(f.t)
    released = next(f.t for f in frames if f.t > fired[0] and ("attached", "robot", "panel_0") not in f.relations)
    assert len(fired) == 4
    ends = fired[1:] + [released]
    for k, (start, end) in enumerate(zip(fired, ends), start=1):
        held = [v for v in views if start <= v.t < end]
        assert held, f"no observation between nail {k} and the next event"
        seen = [{tuple(r) for r in v.extra["observed_relations"]} for v in held]
        counts = [len(_nails_on_panel(s)) for s in seen]
        assert max(counts) <= k and counts[-1] == k, (k, counts)
        assert all(("attached", "robot", "panel_0") in s for s in seen)
