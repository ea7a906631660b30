"""Vocabularies grow; earlier rows and optimiser state stay bit-identical."""

from __future__ import annotations

import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.kge import ContinualLearner


def test_growth_keeps_rows_and_optimiser_state() -> None:
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=3))
    learner.learn_session(grid_graph("a"))
    ent = learner.model.ent.detach().clone()
    rel = learner.model.rel.detach().clone()
    st = learner.optimiser.state_dict()["state"]
    sums = [st[i]["sum"].clone() for i in range(3)]
    names = learner.entities
    n_e, n_r = len(names), len(learner.relations)
    assert learner.add_entities(["new.o", learner.entities[0]]) == ["new.o"]
    assert learner.add_relations(["NewRel"]) == ["NewRel"]
    assert learner.model.ent.shape[0] == n_e + 1 and learner.model.rel.shape[0] == n_r + 1
    assert torch.equal(learner.model.ent[:n_e].detach(), ent)
    assert torch.equal(learner.model.rel[:n_r].detach(), rel)
    st2 = learner.optimiser.state_dict()["state"]
    assert torch.equal(st2[0]["sum"][:n_e], sums[0]) and torch.equal(st2[1]["sum"][:n_r], sums[1])
    assert float(st2[0]["sum"][n_e:].abs().sum()) == 0.0
    assert learner.entities[:n_e] == names and learner.entities[-1] == "new.o"
    # a second session with new entities trains without rebuilding: ids of old names do not change
    old_ids = dict(learner.ent_vocab.index)
    learner.learn_session(grid_graph("b"))
    assert all(learner.ent_vocab.index[k] == v for k, v in old_ids.items())
    assert learner.session == 2
