"""The API the robot calls: predictions with kinds and known marks, threads, cancelling."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from kge_testdata import grid_graph, tiny_config

from bt_robot.kge import ContinualLearner, Prediction, TriplesFactory


def test_predict_range_kind_and_known() -> None:
    g = grid_graph("a")
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=10))
    learner.learn_session(g, g[:6])
    preds = learner.predict_tails("aobj0.o", "InRoom", k=10)
    assert preds and all(isinstance(p, Prediction) for p in preds)
    assert {p.entity for p in preds} == {"aroom0.r", "aroom1.r", "aroom2.r"}  # only rooms
    assert all(0.0 <= p.score <= 1.0 for p in preds)
    assert [p.score for p in preds] == sorted((p.score for p in preds), reverse=True)
    assert {p.entity for p in preds if p.known} == {"aroom0.r"}
    heads = learner.predict_heads("aroom0.r", "InRoom", k=3, known=set())
    assert len(heads) == 3 and all(p.entity.endswith(".o") and not p.known for p in heads)
    only = learner.predict_tails("aobj0.o", "InRoom", candidates=["amat0.m"])
    assert [p.entity for p in only] == ["amat0.m"]


def test_tail_probabilities_sum_to_one_and_follow_the_ranking() -> None:
    g = grid_graph("a")
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=10))
    learner.learn_session(g, g[:6])
    probs = learner.tail_probabilities("aobj0.o", "InRoom")
    assert set(probs) == {"aroom0.r", "aroom1.r", "aroom2.r"}
    assert abs(sum(probs.values()) - 1.0) < 1e-5
    ranked = [p.entity for p in learner.predict_tails("aobj0.o", "InRoom", k=3)]
    assert sorted(probs, key=probs.get, reverse=True) == ranked
    assert max(probs, key=probs.get) == "aroom0.r"  # its known tail takes the largest share
    assert learner.tail_probabilities("aobj0.o", "InRoom", candidates=[]) == {}
    heads = learner.head_probabilities("aroom0.r", "InRoom")
    assert heads and all(h.endswith(".o") for h in heads) and abs(sum(heads.values()) - 1.0) < 1e-5
    by_rank = [p.entity for p in learner.predict_heads("aroom0.r", "InRoom", k=len(heads))]
    assert sorted(heads, key=heads.get, reverse=True) == by_rank



def test_empty_candidates_on_both_prediction_paths() -> None:
    """No candidates: no predictions and no probabilities; predictions still check the anchor and
    relation names first, probabilities return before looking at them."""
    from bt_robot.errors import UnknownNameError

    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=2))
    learner.learn_session(grid_graph("a"))
    assert learner.predict_tails("aobj0.o", "InRoom", candidates=[]) == []
    assert learner.predict_heads("aroom0.r", "InRoom", candidates=[]) == []
    with pytest.raises(UnknownNameError):
        learner.predict_tails("ghost.o", "InRoom", candidates=[])
    assert learner.tail_probabilities("ghost.o", "InRoom", candidates=[]) == {}
    with pytest.raises(UnknownNameError):
        learner.tail_probabilities("ghost.o", "InRoom", candidates=["aroom0.r"])

def test_learn_in_thread_and_cancel() -> None:
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=500, patience=500))
    calls = {"n": 0}

    def stop() -> bool:
        calls["n"] += 1
        return calls["n"] > 3

    out = []
    th = threading.Thread(target=lambda: out.append(learner.learn_session(grid_graph("a"), should_stop=stop)))
    th.start()
    th.join(60)
    assert out and out[0].epochs_run == 3 and out[0].stopped == "cancelled"
    assert learner.session == 1


def test_triples_factory() -> None:
    tf = TriplesFactory.from_labeled([("a", "r", "b"), ("b", "r", "c")])
    assert tf.num_triples == 2 and tf.entities.names == ["a", "b", "c"]
    assert tf.labeled() == [("a", "r", "b"), ("b", "r", "c")]
    assert tf.mapped.tolist() == [[0, 0, 1], [1, 0, 2]]


def test_no_validation_stops_on_loss_plateau() -> None:
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=400, patience=3))
    res = learner.learn_session(grid_graph("a"))
    assert res.epochs_run < 400 and "training loss" in res.stopped


def test_package_exports_match_lazy_table() -> None:
    import bt_robot.kge as kge

    assert kge.__all__ == sorted(kge._WHERE)
    assert all(getattr(kge, name) is not None for name in kge.__all__)


def test_filter_ids_keeps_the_triples_whose_names_are_known_in_order() -> None:
    """The filter's id rows: a triple with an unknown head, relation or tail is left out, the rest
    keep their order (and repeats); none at all gives an empty (0, 3) array."""
    learner = ContinualLearner(tiny_config(epochs=1))
    learner.learn_session([("a.o", "R", "b.o"), ("b.o", "S", "c.o")])
    e, r = learner.ent_vocab.index, learner.rel_vocab.index
    triples = [("c.o", "R", "a.o"), ("x.o", "R", "a.o"), ("a.o", "T", "b.o"), ("b.o", "S", "zz"),
               ("a.o", "S", "c.o"), ("c.o", "R", "a.o")]
    got = learner._filter_ids(triples)
    want = [[e["c.o"], r["R"], e["a.o"]], [e["a.o"], r["S"], e["c.o"]], [e["c.o"], r["R"], e["a.o"]]]
    assert got.dtype == np.int64 and got.tolist() == want
    assert learner._filter_ids([("x.o", "R", "a.o")]).shape == (0, 3) and learner._filter_ids(None).shape == (0, 3)
