"""Run-time flicker smoothing, render by render: a change counts once it has lasted the window; flicker never does."""
from __future__ import annotations

import pytest

from executive.observability import Observability
from executive.observation import Observation
from executive.smoothing import RelationSmoother
from executive.world import Category, Entity, Vocabulary

VOCAB = Vocabulary.build([Entity("robot", Category.AGENT, "robot"), Entity("worker", Category.AGENT, "worker"),
                          Entity("panel_0", Category.MOVABLE, "panel"), Entity("wall", Category.STATIC, "wall")],
                         {"contact": "spatial", "attached": "kinematic"})
SEES = Observability.everything(["contact", "attached"])
HOLD = ("contact", "panel_0", "worker")
WALL = ("contact", "panel_0", "wall")


def obs(t: float, *relations: tuple[str, str, str], view: tuple[str, ...] = ("robot", "worker", "panel_0", "wall")
        ) -> Observation:
    return Observation.build(t, relations, VOCAB, SEES, view)


def run(frames: list[tuple[float, tuple]], window: float = 0.25) -> list[frozenset]:
    smooth = RelationSmoother(window)
    return [smooth(obs(t, *rels)).graph.relations for t, rels in frames]


def test_a_change_counts_once_it_has_lasted_the_window() -> None:
    out = run([(0.0, ()), (0.1, (HOLD,)), (0.2, (HOLD, WALL)), (0.3, (HOLD, WALL)), (0.4, (HOLD, WALL)),
               (0.5, (HOLD, WALL))])
    assert out[0] == set()
    assert out[1] == set() and out[2] == set() and out[3] == set()
    assert out[4] == {HOLD}  # 0.3 s after it appeared; the wall contact only 0.2 s
    assert out[5] == {HOLD, WALL}


def test_the_first_render_is_taken_as_it_is() -> None:
    assert run([(0.0, (HOLD, WALL))]) == [{HOLD, WALL}]  # nothing was known: no change to debounce


def test_an_entity_coming_into_view_brings_its_relations_at_once() -> None:
    smooth = RelationSmoother(0.25)
    for t in (0.0, 0.1, 0.2, 0.3):
        smooth(obs(t, WALL, view=("robot", "panel_0", "wall")))  # the worker out of view
    out = smooth(obs(0.4, WALL, HOLD))  # it walks into view touching the panel
    assert out.graph.relations == {WALL, HOLD} and "worker" in out.graph.entities
    # ... while a relation among entities already in view is still debounced
    out = smooth(obs(0.5, HOLD))
    assert out.graph.relations == {WALL, HOLD}


@pytest.mark.parametrize("flicker", [
    [(HOLD,), (), (HOLD,), (HOLD,)],             # a missed relation for one render
    [(HOLD,), (HOLD, WALL), (HOLD,), (HOLD,)],   # a false contact for one render
    [(HOLD,), (), (), (HOLD,)],                  # missed for two renders (0.2 s < 0.25 s)
])
def test_flicker_never_shows(flicker: list[tuple]) -> None:
    frames = [(t / 10, (HOLD,)) for t in range(4)] + [(0.4 + i / 10, rels) for i, rels in enumerate(flicker)]
    out = run(frames)
    assert all(o == {HOLD} for o in out[3:])


def test_an_entity_stays_while_a_smoothed_relation_holds_it() -> None:
    smooth = RelationSmoother(0.25)
    for t in (0.0, 0.1, 0.2, 0.3):
        smooth(obs(t, HOLD))
    out = smooth(obs(0.4, view=("robot",)))  # the worker and the panel left the view a moment ago
    assert out.graph.relations == {HOLD} and {"worker", "panel_0"} <= out.graph.entities
    assert out.types["panel_0"] == "panel" and out.categories["worker"] is Category.AGENT
    for t in (0.5, 0.6, 0.7):
        out = smooth(obs(t, view=("robot",)))
    assert out.graph.relations == set()


def test_no_window_passes_observations_through() -> None:
    o = obs(0.0, HOLD)
    assert RelationSmoother(0.0)(o) is o
