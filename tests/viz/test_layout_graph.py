import numpy as np

from bt_robot.live import GraphFact
from bt_robot.viz.colors import KIND_COLORS, NEW_COLOR, SOURCE_COLORS, edge_colors, kind_color, relation_color
from bt_robot.viz.graph_model import build_arrays, choose_labels, facts_about, graph_counts, graph_structure
from bt_robot.viz.layout import ForceLayout

FACTS = [
    GraphFact("mug.o", "ObjInRoom", "kitchen.r", "prior", 0),
    GraphFact("mug.o", "HasMat", "ceramic.m", "human-confirmed", 1, True),
    GraphFact("book.o", "ObjOnLoc", "shelf.l", "human-corrected", 1),
    GraphFact("book.o", "ObjInRoom", "kitchen.r", "predicted", 1),
    GraphFact("shelf.l", "LocInRoom", "living_room.r", "prior", 0),
]


def test_layout_pulls_connected_nodes_closer_than_unconnected():
    # two cliques joined by nothing: after layout, intra-clique distances are smaller
    a = [f"a{i}.o" for i in range(6)]
    b = [f"b{i}.o" for i in range(6)]
    edges = [(x, y) for grp in (a, b) for i, x in enumerate(grp) for y in grp[i + 1 :]]
    lay = ForceLayout(seed=1)
    lay.set_graph(a + b, edges)
    lay.run(400)
    keys, pos = lay.positions()
    p = {k: pos[i] for i, k in enumerate(keys)}
    intra = np.mean([np.linalg.norm(p[x] - p[y]) for x, y in edges])
    inter = np.mean([np.linalg.norm(p[x] - p[y]) for x in a for y in b])
    assert intra < 0.6 * inter
    assert np.all(np.isfinite(pos))


def test_layout_keeps_old_positions_and_places_new_node_near_neighbour():
    lay = ForceLayout(seed=2)
    keys = [f"n{i}.o" for i in range(20)]
    edges = [(keys[i], keys[i + 1]) for i in range(19)]
    lay.set_graph(keys, edges)
    lay.run(300)
    before = dict(zip(*lay.positions()))
    raw_before = {k: lay._pos[lay._index[k]].copy() for k in keys}
    lay.set_graph(keys + ["new.o"], edges + [("n5.o", "new.o")])
    for k in keys:
        assert np.allclose(lay._pos[lay._index[k]], raw_before[k])
    new = lay._pos[lay._index["new.o"]]
    d_nb = np.linalg.norm(new - lay._pos[lay._index["n5.o"]])
    spread = np.ptp(np.array(list(before.values())), axis=0).max()
    assert d_nb < 0.5 * spread


def test_layout_of_thousands_of_facts_is_finite():
    rng = np.random.default_rng(0)
    keys = [f"e{i}.o" for i in range(2500)]
    edges = [(keys[a], keys[b]) for a, b in rng.integers(0, 2500, size=(4000, 2)) if a != b]
    lay = ForceLayout(max_pairs=500)
    lay.set_graph(keys, edges)
    lay.step(3)
    _, pos = lay.positions()
    assert pos.shape == (2500, 2) and np.all(np.isfinite(pos))


def test_colours_by_kind_relation_and_source():
    assert kind_color("mug.o") == KIND_COLORS["o"] and kind_color("kitchen.r") == KIND_COLORS["r"]
    assert kind_color("mystery") != KIND_COLORS["o"]
    rels = ["ObjInRoom", "ObjOnLoc", "ObjInLoc", "LocInRoom", "HasMat", "ObjCanBe"]
    assert len({relation_color(r) for r in rels}) == len(rels)
    assert relation_color("SomethingNew") == relation_color("SomethingNew")
    head_p, tail_p = edge_colors("ObjInRoom", "prior", False)
    head_c, tail_c = edge_colors("ObjInRoom", "human-confirmed", False)
    assert tail_p == SOURCE_COLORS["prior"] and tail_c == SOURCE_COLORS["human-confirmed"]
    assert sum(head_p) < sum(head_c)  # prior facts dimmer than confirmed
    assert edge_colors("ObjInRoom", "human-corrected", True)[1] == NEW_COLOR


def test_build_arrays_one_segment_per_fact_with_source_colours():
    keys, edges = graph_structure(FACTS)
    assert keys == sorted(keys) and len(edges) == len(FACTS)
    pos = np.arange(len(keys) * 2, dtype=float).reshape(-1, 2)
    g = build_arrays(FACTS, keys, pos, origin=(10, 0, 0.5), spacing=2.0)
    assert g.segments.shape == (5, 2, 3) and g.segment_colors.shape == (5, 2, 3)
    assert g.positions.shape == (len(keys), 3) and g.node_colors.shape == (len(keys), 3)
    i_mug = keys.index("mug.o")
    assert np.allclose(g.positions[i_mug], [10 + 2 * pos[i_mug, 0], 2 * pos[i_mug, 1], 0.5])
    assert np.allclose(g.segments[0, 0], g.positions[i_mug])
    assert tuple(g.segment_colors[1, 1]) == NEW_COLOR  # the new fact's tail end is gold
    assert tuple(g.segment_colors[2, 1]) == SOURCE_COLORS["human-corrected"]
    assert set(np.asarray(g.new_nodes).tolist()) == {keys.index("mug.o"), keys.index("ceramic.m")}
    assert g.node_scales[keys.index("kitchen.r")] > g.node_scales[keys.index("ceramic.m")]


def test_build_arrays_skips_facts_not_yet_laid_out():
    keys = ["mug.o", "kitchen.r"]
    g = build_arrays(FACTS, keys, np.zeros((2, 2)))
    assert g.segments.shape == (1, 2, 3)


def test_labels_rooms_new_and_selected_first():
    labels = choose_labels(FACTS, max_labels=4, selected="book.o")
    assert labels[0] == "book.o"
    assert {"kitchen.r", "living_room.r"} <= set(labels)
    assert len(labels) == 4


def test_facts_about_and_counts():
    about = facts_about(FACTS, "kitchen.r")
    assert {f.head for f in about} == {"mug.o", "book.o"}
    c = graph_counts(FACTS)
    assert c["facts"] == 5 and c["prior"] == 2 and c["new"] == 1 and c["entities"] == 6


def test_labels_do_not_crowd():
    keys = ["a.r", "b.r", "c.r"]
    facts = [GraphFact("a.r", "LocInRoom", "b.r", "prior", 0), GraphFact("b.r", "LocInRoom", "c.r", "prior", 0)]
    pos = np.array([[0.0, 0.0], [0.1, 0.0], [5.0, 0.0]])
    g = build_arrays(facts, keys, pos, label_spacing=1.0)
    assert len(g.label_keys) == 2 and "c.r" in g.label_keys
    assert len(build_arrays(facts, keys, pos, label_spacing=0.0).label_keys) == 3


def test_focused_graph_keeps_the_people_facts_and_a_few_neighbours_per_node():
    from bt_robot.viz.graph_model import drawn_facts

    hub = [GraphFact(f"thing{i}.o", "ObjInRoom", "kitchen.r", "prior", 0) for i in range(40)]
    far = GraphFact("sofa.l", "LocInRoom", "living_room.r", "prior", 0)
    told = GraphFact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, belief=0.9, person="Ann")
    doubted = GraphFact("mug.o", "HasMat", "glass.m", "human-confirmed", 1, belief=0.2, person="Ben", status="doubted")
    mug_prior = GraphFact("mug.o", "ObjOnLoc", "shelf.l", "prior", 0)
    facts = hub + [far, told, doubted, mug_prior]
    drawn = drawn_facts(facts, per_node=6)
    assert told in drawn and doubted in drawn and mug_prior in drawn and far not in drawn
    assert sum(1 for f in drawn if f in hub) == 6  # the room's 40 prior facts do not all come along
    assert drawn_facts(facts, show_prior=True) == facts
    assert drawn_facts([far]) == []  # nobody has answered: nothing is drawn until the toggle


def test_doubted_answers_are_dashes_not_held_edges_and_carry_their_label():
    from bt_robot.viz.colors import STATUS_COLORS
    from bt_robot.viz.graph_model import DASHES, fact_label_text

    doubted = GraphFact("mug.o", "HasMat", "glass.m", "human-confirmed", 1, belief=0.31, person="Ben", status="doubted")
    facts = FACTS + [doubted]
    keys, _ = graph_structure(facts)
    g = build_arrays(facts, keys, np.random.default_rng(0).normal(size=(len(keys), 2)), label_spacing=0.0)
    assert len(g.segments) == len(FACTS) and len(g.dashed) == DASHES
    assert tuple(g.dashed_colors[-1, 1]) != tuple(g.dashed_colors[0, 0])  # runs from the relation's colour
    assert np.allclose(g.dashed_colors[-1, 1], STATUS_COLORS["doubted"], atol=40)  # ... to violet at the tail
    assert "? 0.31 · Ben" in [text for _, text, _ in g.fact_labels]
    told = GraphFact("a.o", "R", "b.o", "human-confirmed", 1, belief=0.97, person="Ann")
    assert fact_label_text(told) == "0.97 · Ann"
    assert fact_label_text(GraphFact("a.o", "R", "b.o", "prior", 0)) is None
