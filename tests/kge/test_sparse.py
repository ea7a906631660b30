"""Negative sampling's row-wise step (kge/sparse.py) gives the dense path's parameters bit for bit."""

from __future__ import annotations

import pytest
import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.kge import ContinualLearner
from bt_robot.kge.optimisers import Adagrad


@pytest.mark.parametrize("extra", [{}, {"reciprocal": False}, {"dropout": 0.2}, {"regulariser": "l2", "loss": "bce"},
                                   {"model": "rescal", "reg_weight": 0.0}],
                         ids=["default", "no-reciprocal", "dropout", "l2-bce", "rescal"])
def test_row_wise_steps_equal_dense_steps(extra: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    calls = {"rows": 0, "dense": 0}
    real_rows, real_step = Adagrad.step_rows, Adagrad.step
    monkeypatch.setattr(Adagrad, "step_rows", lambda self, r: calls.__setitem__("rows", calls["rows"] + 1) or real_rows(self, r))
    monkeypatch.setattr(Adagrad, "step", lambda self: calls.__setitem__("dense", calls["dense"] + 1) or real_step(self))
    out, routes = [], []
    for sparse in (True, False):
        calls.update(rows=0, dense=0)
        # fast=False: the row-wise step on autograd's gradient (the hand-written one is compared below)
        learner = ContinualLearner(tiny_config(training="negative", neg_samples=5, epochs=6, patience=6,
                                               strategy="finetune", sparse=sparse, fast=False, **extra))
        res = learner.learn_session(grid_graph("a", 20), grid_graph("a", 20)[::3])
        routes.append(dict(calls))
        out.append((res.loss, [p.detach().clone() for p in learner.model.parameters()],
                    learner.optimiser.state_dict()["state"]))
    assert routes[0]["rows"] > 0 and routes[0]["dense"] == 0 and routes[1]["rows"] == 0 and routes[1]["dense"] > 0
    (loss_s, params_s, state_s), (loss_d, params_d, state_d) = out
    assert loss_s == loss_d
    assert all(torch.equal(a, b) for a, b in zip(params_s, params_d))
    assert all(torch.equal(state_s[i]["sum"], state_d[i]["sum"]) for i in state_d)


def test_a_session_with_a_continual_penalty_keeps_the_dense_step(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = {"rows": 0}
    real_rows = Adagrad.step_rows
    monkeypatch.setattr(Adagrad, "step_rows", lambda self, r: calls.__setitem__("rows", calls["rows"] + 1) or real_rows(self, r))
    learner = ContinualLearner(tiny_config(training="negative", epochs=2, strategy="finetune+l2"))
    learner.learn_session(grid_graph("a"))
    first = calls["rows"]
    learner.learn_session(grid_graph("b"))  # an L2 penalty over whole tables: every row steps
    assert first > 0 and calls["rows"] == first


@pytest.mark.parametrize("extra", [{}, {"loss": "bce"}, {"regulariser": "none"}, {"model": "rescal"},
                                   {"model": "analogy", "reg_weight": 0.05}],
                         ids=["complex-ce-n3", "bce", "no-n3", "rescal", "analogy"])
def test_the_hand_written_row_wise_gradient_trains_as_autograds(extra: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    """sparse.rows_by_hand (fast=True) against the row-wise step on autograd's gradient (fast=False):
    the same draws, losses and parameters to float rounding, the same filtered MRR."""
    from bt_robot.kge import sparse

    calls = {"hand": 0}
    real = sparse.rows_by_hand
    monkeypatch.setattr(sparse, "rows_by_hand", lambda *a: calls.__setitem__("hand", calls["hand"] + 1) or real(*a))
    out = []
    for fast in (True, False):
        calls["hand"] = 0
        cfg = tiny_config(training="negative", neg_samples=5, epochs=6, patience=6, strategy="finetune", fast=fast,
                          **{"model": "complex", **extra})
        learner = ContinualLearner(cfg)
        g = grid_graph("a", 20)
        res = learner.learn_session(g, g[::3])
        out.append((res.loss, [p.detach().clone() for p in learner.model.parameters()], learner.evaluate(g, g).mrr,
                    calls["hand"]))
    (la, pa, ma, ha), (lb, pb, mb, hb) = out
    assert ha > 0 and hb == 0  # each way took its own path
    assert la == [pytest.approx(x, rel=1e-5) for x in lb]
    assert all(torch.allclose(a, b, rtol=1e-4, atol=1e-6) for a, b in zip(pa, pb))
    assert ma == pytest.approx(mb, abs=1e-3) and ma > 0.1
