"""A new entity can start at the weighted mean of the rows of the entities it resembles
(``ContinualLearner.add_entities(..., like=...)``), for every registered model."""

from __future__ import annotations

import pytest
import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.errors import UserError
from bt_robot.kge import ContinualLearner
from bt_robot.kge.models import MODEL_NAMES


def _trained(name: str) -> ContinualLearner:
    learner = ContinualLearner(tiny_config(model=name, epochs=20, patience=20))
    learner.learn_session(grid_graph("a"))
    return learner


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_new_row_is_the_weighted_mean_of_its_neighbours(name: str) -> None:
    learner = _trained(name)
    before = learner.model.ent.detach().clone()
    idx = learner.ent_vocab.index
    a, b = before[idx["aobj1.o"]], before[idx["aobj4.o"]]
    new = learner.add_entities(["fresh.o", "plain.o"], like={"fresh.o": [("aobj1.o", 3.0), ("aobj4.o", 1.0)]})
    assert new == ["fresh.o", "plain.o"]
    ent = learner.model.ent.detach()
    assert torch.equal(ent[: before.shape[0]], before)  # earlier rows untouched
    assert torch.allclose(ent[idx["fresh.o"]], 0.75 * a + 0.25 * b, atol=1e-6)  # the whole row, every block
    # a name without neighbours starts at random, as before
    assert not torch.allclose(ent[idx["plain.o"]], 0.75 * a + 0.25 * b, atol=1e-3)
    # so its scores follow its neighbours': it ranks the rooms as aobj1.o and aobj4.o together do
    rooms = ["aroom0.r", "aroom1.r", "aroom2.r"]
    got = learner.tail_probabilities("fresh.o", "InRoom", rooms)
    assert max(got, key=got.__getitem__) in {"aroom1.r", "aroom2.r"}  # aobj1's room or aobj4's (i % 3)
    # it trains on from there like any row
    learner.learn_session([("fresh.o", "InRoom", "aroom1.r")])
    assert torch.isfinite(learner.model.ent).all()


def test_a_known_name_keeps_its_row_and_bad_neighbours_are_refused() -> None:
    learner = _trained("analogy")
    row = learner.model.ent.detach()[learner.ent_vocab.index["aobj2.o"]].clone()
    assert learner.add_entities(["aobj2.o"], like={"aobj2.o": [("aobj1.o", 1.0)]}) == []
    assert torch.equal(learner.model.ent.detach()[learner.ent_vocab.index["aobj2.o"]], row)
    with pytest.raises(UserError, match="'ghost.o', which the embedding does not know"):
        learner.add_entities(["x.o"], like={"x.o": [("ghost.o", 1.0)]})
    with pytest.raises(UserError, match="weight 0.0; a weight must be > 0"):
        learner.add_entities(["y.o"], like={"y.o": [("aobj1.o", 0.0)]})
    with pytest.raises(UserError, match="'z.o', which is not among the names added"):
        learner.add_entities(["w.o"], like={"z.o": [("aobj1.o", 1.0)]})
    assert "x.o" not in learner.entities and "y.o" not in learner.entities  # refused before growing
