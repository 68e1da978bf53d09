"""The ray-cast camera model sees what the segmentation render sees: occlusion by colliding and non-colliding bodies."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest

from sim.panel_installation.episode import Episode
from sim.panel_installation.raycast import RayCaster
from sim.panel_installation.subject import Subject
from sim.panel_installation.task import Camera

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


@pytest.fixture(scope="module")
def bare() -> Iterator[int]:
    """A physics client with nothing in it but what a test builds (removed after each test)."""
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


def _cube_mesh(client: int, half: float) -> int:
    """A cube as a convex mesh (a shape the closed forms do not cover: PyBullet's ray test finds it)."""
    vertices = [[sx * half, sy * half, sz * half] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    shape = p.createCollisionShape(p.GEOM_MESH, vertices=vertices, physicsClientId=client)
    return p.createMultiBody(0, shape, -1, physicsClientId=client)


# A camera at the origin looking along +x; a sphere (closed form) and a mesh cube (ray test) on the axis at the
# given distances, or absent; the entity the centre pixel's ray meets first and at what view depth.
FIRST_HITS = [
    ("sphere_alone", 2.0, None, "ball", 1.9),
    ("cube_alone", None, 1.0, "cube", 0.9),
    ("cube_hides_sphere", 2.0, 1.0, "cube", 0.9),
    ("sphere_hides_cube", 1.0, 2.0, "ball", 0.9),
    ("nothing", None, None, None, 6.0),
]


@pytest.mark.parametrize(("ball_at", "cube_at", "first", "depth"), [c[1:] for c in FIRST_HITS],
                         ids=[c[0] for c in FIRST_HITS])
def test_first_hits_of_closed_forms_and_the_ray_test(bare: int, ball_at: float | None, cube_at: float | None,
                                                     first: str | None, depth: float) -> None:
    camera = Camera(width=5, height=5, fov=20.0, near=0.05, far=6.0, offset=(0.0, 0.0, 0.0), pitch=0.0,
                    mode="raycast")
    caster = RayCaster(bare, camera)
    bodies: dict[int, str] = {}
    if ball_at is not None:
        ball = p.createMultiBody(0, -1, p.createVisualShape(p.GEOM_SPHERE, radius=0.1, physicsClientId=bare),
                                 basePosition=[ball_at, 0, 0], physicsClientId=bare)
        bodies[ball] = "ball"
    if cube_at is not None:
        cube = _cube_mesh(bare, 0.1)
        p.resetBasePositionAndOrientation(cube, [cube_at, 0, 0], [0, 0, 0, 1], physicsClientId=bare)
        bodies[cube] = "cube"
    frame = (np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    try:
        hits, depths = caster.first_hits(frame, caster.directions(frame, np.array([2]), np.array([2])), bodies)
        assert hits == [first]
        assert depths[0] == pytest.approx(depth, abs=2e-3)  # a mesh collides 1 mm proud (its collision margin)
    finally:
        for body in bodies:
            p.removeBody(body, physicsClientId=bare)
