"""save / load is an exact round trip: same predictions, same continued training."""

from __future__ import annotations

from pathlib import Path

import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.kge import ContinualLearner


def test_round_trip(tmp_path: Path) -> None:
    learner = ContinualLearner(tiny_config(strategy="replay+ewc", epochs=4, replay_size=10))
    learner.learn_session(grid_graph("a"))
    learner.save(tmp_path / "m")
    back = ContinualLearner.load(tmp_path / "m")
    assert back.entities == learner.entities and back.relations == learner.relations and back.session == 1
    assert learner.predict_tails("aobj1.o", "InRoom", k=3) == back.predict_tails("aobj1.o", "InRoom", k=3)
    assert torch.equal(back.strategy.regulariser("ewc").fisher["ent"], learner.strategy.regulariser("ewc").fisher["ent"])
    # continuing both gives bit-identical models (optimiser, buffer, RNG restored)
    r1 = learner.learn_session(grid_graph("b"))
    r2 = back.learn_session(grid_graph("b"))
    assert r1.loss == r2.loss
    assert torch.equal(learner.model.ent, back.model.ent)
    assert learner.predict_heads("broom0.r", "InRoom", k=4) == back.predict_heads("broom0.r", "InRoom", k=4)
