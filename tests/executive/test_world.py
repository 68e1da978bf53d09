import pytest

from executive.world import Category, Entity, RelationKind, SemanticGraph, Vocabulary, WorldModelError


@pytest.fixture
def vocab() -> Vocabulary:
    return Vocabulary.build(
        [Entity("worker", Category.AGENT, "worker"), Entity("panel", Category.MOVABLE, "panel"),
         Entity("wall", Category.STATIC, "wall")],
        {"contact": "spatial", "holding": "kinematic"},
    )


def test_spatial_relations_are_unordered(vocab: Vocabulary) -> None:
    assert vocab.relation("contact", "worker", "panel") == vocab.relation("contact", "panel", "worker")


def test_kinematic_relations_keep_the_holder_first(vocab: Vocabulary) -> None:
    assert vocab.relation("holding", "worker", "panel") == ("holding", "worker", "panel")
    assert vocab.relation("holding", "panel", "worker") != vocab.relation("holding", "worker", "panel")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("touching", "worker", "panel"), "relation type 'touching' is not declared"),
        (("contact", "worker", "ghost"), "entity 'ghost'"),
        (("contact", "worker", "worker"), "to itself"),
    ],
)
def test_bad_relations_name_the_value(vocab: Vocabulary, args: tuple[str, str, str], message: str) -> None:
    with pytest.raises(WorldModelError, match=message):
        vocab.relation(*args)


def test_same_state_means_same_relations_between_same_entities(vocab: Vocabulary) -> None:
    a = SemanticGraph.of([vocab.relation("contact", "panel", "worker"), vocab.relation("holding", "worker", "panel")])
    b = SemanticGraph.of([vocab.relation("holding", "worker", "panel"), vocab.relation("contact", "worker", "panel")])
    assert a.key() == b.key() and hash(a.key()) == hash(b.key())
    c = SemanticGraph.of([vocab.relation("contact", "panel", "worker")])
    assert a.key() != c.key()


def test_difference_is_the_symmetric_difference_of_edges(vocab: Vocabulary) -> None:
    contact = vocab.relation("contact", "panel", "worker")
    holding = vocab.relation("holding", "worker", "panel")
    wall = vocab.relation("contact", "panel", "wall")
    g1 = SemanticGraph.of([contact, holding])
    g2 = SemanticGraph.of([contact, wall])
    assert g1.difference(g2) == {holding, wall}
    assert g2.difference(g1) == g1.difference(g2)


def test_multigraph_view_keeps_several_relations_per_pair(vocab: Vocabulary) -> None:
    g = SemanticGraph.of([vocab.relation("contact", "panel", "worker"), vocab.relation("holding", "worker", "panel")])
    nx_graph = g.to_networkx(vocab)
    assert nx_graph.number_of_edges("worker", "panel") == 2
    assert nx_graph.nodes["worker"]["type"] == "worker"
    assert nx_graph.edges["worker", "panel", "holding"]["holder"] == "worker"
    assert nx_graph.edges["worker", "panel", "contact"]["kind"] == RelationKind.SPATIAL.value


def test_observation_may_list_entities_without_relations() -> None:
    g = SemanticGraph.of([], ["wall"])
    assert g.entities == {"wall"} and len(g) == 0
