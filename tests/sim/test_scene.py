"""The built scene: its ground truth, nails, the task file checks."""

from __future__ import annotations

from pathlib import Path

import pybullet as p
import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.subject import Subject
from sim.panel_installation.task import TaskError, load_task


def test_built_scene_has_exactly_the_expected_relations(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    assert episode.ground_truth().relations == {
        ("contact", "floor", "table"), ("contact", "floor", "wall"), ("contact", "floor", "worker"),
        ("contact", "nail_gun", "table"), ("contact", "panel_0", "table"),
    }


def test_stacked_panels_touch_each_other() -> None:
    with Episode("panel_installation", panels=3) as ep:
        ep.reset(Subject.draw(0, 0).plain(), seed=0)
        rels = ep.ground_truth().relations
        assert ("contact", "panel_0", "panel_1") in rels and ("contact", "panel_1", "panel_2") in rels
        assert ("contact", "panel_2", "table") in rels and ("contact", "panel_0", "table") not in rels


def test_a_fired_nail_fixes_panel_and_wall(episode: Episode) -> None:
    episode.reset(Subject.draw(0, 0).plain(), seed=0)
    scene, c = episode.scene, episode.physics.client
    body = scene.panel_ids[0]
    pos, orn = scene.slot_pose(0)
    p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)
    nail = scene.fire_nail(0, "tl")
    assert nail == "nail_0"
    rels = episode.semantics.relations()
    assert ("fixed", "nail_0", "panel_0") in rels and ("fixed", "nail_0", "wall") in rels
    # driven through the panel into the wall, the nail touches both (physically, from closest points)
    assert ("contact", "nail_0", "panel_0") in rels and ("contact", "nail_0", "wall") in rels
    assert not any(r[1] == "nail_1" or r[2] == "nail_1" for r in rels)  # unfired nails have no relation
    scene.physics.step(240)  # one second: the nailed panel stays put
    assert scene.panel_error(0, 0)[0] < 0.002
    assert ("contact", "panel_0", "wall") in episode.semantics.relations()
    episode.scene.clear()


def test_a_bad_task_file_names_file_and_key(tmp_path: Path) -> None:
    text = Path(load_task().path).read_text().replace("front_x: 3.0", "front_x: three")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(TaskError, match=r"bad\.yaml:\d+: key 'wall\.front_x' must be a number"):
        load_task(bad)
    with pytest.raises(TaskError, match="unknown task 'nope'; known: panel_installation"):
        load_task("nope")
