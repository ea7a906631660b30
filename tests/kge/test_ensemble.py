"""An ensemble (``[kge] ensemble``): members from their own seeds, fed the same names and sessions;
ranking and predictions by the mean of their scores; saved and loaded whole."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.errors import UserError
from bt_robot.kge import ContinualLearner, KGEConfig
from bt_robot.kge.config import MEMBERS_DIR
from bt_robot.kge.learner import ENSEMBLE_SEED_STEP


def _trained(k: int, seed: int = 0) -> ContinualLearner:
    learner = ContinualLearner(tiny_config(ensemble=k, seed=seed, epochs=6))
    learner.add_relations(["InRoom", "Near", "HasMat"])
    learner.learn_session(grid_graph("a"))
    return learner


def test_one_member_is_the_single_model_and_each_member_is_the_single_model_of_its_seed():
    one, three = _trained(1), _trained(3)
    assert one.others == [] and len(three.others) == 2
    assert torch.equal(one.model.ent, three.model.ent)  # member 0 is the ensemble-less learner, bit for bit
    for i, member in enumerate(three.others, 1):
        alone = _trained(1, seed=i * ENSEMBLE_SEED_STEP)
        assert member.config.ensemble == 1 and member.config.seed == i * ENSEMBLE_SEED_STEP
        assert torch.equal(member.model.ent, alone.model.ent) and member.session == 1
        assert member.entities == three.entities and member.relations == three.relations
    assert not torch.equal(three.others[0].model.ent, three.model.ent)


def test_the_ensemble_ranks_and_predicts_by_its_members_mean_score():
    ens = _trained(3)
    h, r = ens.entities.index("aobj1.o"), ens.relations.index("InRoom")
    with torch.no_grad():
        mean = torch.stack([m.model.score_tails(torch.tensor([h]), torch.tensor([r]))[0]
                            for m in [ens, *ens.others]]).mean(0)
    cands = [e for e in ens.entities if e.endswith(".r")]
    probs = ens.tail_probabilities("aobj1.o", "InRoom", candidates=cands)
    want = torch.softmax(mean[[ens.entities.index(c) for c in cands]], 0).tolist()
    assert np.allclose([probs[c] for c in cands], want, atol=1e-6)
    best = max(cands, key=lambda c: float(mean[ens.entities.index(c)]))
    assert ens.predict_tails("aobj1.o", "InRoom", k=1, candidates=cands)[0].entity == best
    # evaluation: the filtered rank of each test triple under the mean score, by hand
    train = grid_graph("a")
    test = [("aobj1.o", "InRoom", "aroom1.r"), ("aobj2.o", "HasMat", "amat0.m")]
    known = set(train) | set(test)
    members = [ens, *ens.others]
    recip = []
    for hh, rr, tt in test:
        hi, ri, ti = ens.entities.index(hh), ens.relations.index(rr), ens.entities.index(tt)
        with torch.no_grad():
            tails = torch.stack([m.model.score_tails(torch.tensor([hi]), torch.tensor([ri]))[0] for m in members]).mean(0)
            heads = torch.stack([m.model.score_heads(torch.tensor([ti]), torch.tensor([ri]))[0] for m in members]).mean(0)
        for scores, target, other in ((tails, ti, lambda e: (hh, rr, e)), (heads, hi, lambda e: (e, rr, tt))):
            rivals = [float(scores[j]) for j, e in enumerate(ens.entities) if j != target and other(e) not in known]
            recip.append(1.0 / (1 + sum(v > float(scores[target]) for v in rivals)))
    m = ens.evaluate(test, train)
    assert m.n == 4 and math.isclose(m.mrr, sum(recip) / 4, rel_tol=1e-6)


def test_names_sessions_and_forgetting_reach_every_member():
    ens = _trained(3)
    ens.add_entities(["newthing.o"], like={"newthing.o": [("aobj1.o", 1.0)]})
    for member in ens.others:
        assert "newthing.o" in member.entities
        row, like = member.entities.index("newthing.o"), member.entities.index("aobj1.o")
        assert torch.allclose(member.model.ent[row], member.model.ent[like])  # each starts near its own neighbour
    ens.learn_session(grid_graph("b"))
    assert ens.session == 2 and all(m.session == 2 for m in ens.others)
    t = grid_graph("b")[0]
    control = _trained(3)
    control.learn_session(grid_graph("b"))
    assert ens.forget([t]) > 0
    assert all(m.forget([t]) == 0 for m in ens.others)  # the members forgot it too: nothing left to drop
    assert all(m.forget([t]) > 0 for m in control.others)  # where only they are asked, they have it to drop


def test_a_saved_ensemble_loads_whole_and_goes_on_bit_for_bit(tmp_path: Path):
    ens = _trained(3)
    ens.save(tmp_path / "m")
    assert (tmp_path / "m" / MEMBERS_DIR / "1" / "state.pt").is_file() and (tmp_path / "m" / MEMBERS_DIR / "2").is_dir()
    back = ContinualLearner.load(tmp_path / "m")
    assert len(back.others) == 2 and back.config.ensemble == 3
    assert back.tail_probabilities("aobj1.o", "InRoom") == ens.tail_probabilities("aobj1.o", "InRoom")
    r1, r2 = ens.learn_session(grid_graph("b")), back.learn_session(grid_graph("b"))
    assert r1.loss == r2.loss
    for a, b in zip([ens, *ens.others], [back, *back.others]):
        assert torch.equal(a.model.ent, b.model.ent)


def test_a_saved_ensemble_missing_a_member_is_refused_by_name(tmp_path: Path):
    ens = _trained(2)
    ens.save(tmp_path / "m")
    import shutil

    shutil.rmtree(tmp_path / "m" / MEMBERS_DIR / "1")
    with pytest.raises(UserError, match=r"ensemble of 2 members, but member 1 .* is missing"):
        ContinualLearner.load(tmp_path / "m")


def test_an_ensemble_of_none_is_refused():
    with pytest.raises(UserError, match="ensemble=0"):
        KGEConfig(ensemble=0)
