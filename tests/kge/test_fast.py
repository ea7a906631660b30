"""The fast path (kge/fast.py) against its reference, the plain autograd path (KGEConfig.fast=False):
trained both ways, the same losses, parameters and filtered MRR; the kernel shim falls back once."""

from __future__ import annotations

import logging

import pytest
import torch
from kge_testdata import grid_graph, tiny_config

import bt_robot.kge.fast as fast
from bt_robot.kge import ContinualLearner


def _train_both_ways(monkeypatch: pytest.MonkeyPatch, sessions: int, **kw: object) -> list[dict]:
    """Per way (fast, reference): the losses of every session, the parameters, the MRR, and how
    many batches the hand-written loss computed."""
    calls = {"hand": 0}
    real = fast.all_entities_ce

    def counted(*a, **k):  # type: ignore[no-untyped-def]
        calls["hand"] += 1
        return real(*a, **k)

    monkeypatch.setattr(fast, "all_entities_ce", counted)
    graphs = [grid_graph(p, n=10) for p in "abc"[:sessions]]
    out = []
    for way in (True, False):
        calls["hand"] = 0
        learner = ContinualLearner(tiny_config(fast=way, **kw))
        losses = []
        for i, g in enumerate(graphs):
            # later sessions repeat some earlier triples, so distillation has earlier queries to hold
            res = learner.learn_session(g + (graphs[i - 1][:6] if i else []), g[:5])
            losses.append(res.loss)
        every = [t for g in graphs for t in g]
        out.append({"loss": losses, "params": [p.detach().clone() for p in learner.model.parameters()],
                    "mrr": learner.evaluate(every, every).mrr, "hand": calls["hand"]})
    return out


@pytest.mark.parametrize("kw", [{}, {"training": "kvsall"}, {"label_smoothing": 0.1, "reg_weight": 0.05},
                                {"regulariser": "none"}, {"model": "rescal"},
                                {"model": "rescal", "training": "kvsall", "label_smoothing": 0.1},
                                {"model": "complex", "training": "kvsall"},
                                {"model": "complex", "training": "kvsall", "label_smoothing": 0.1}],
                         ids=["1n", "kvsall", "smoothing", "no-n3", "rescal-1n", "rescal-kvsall", "complex-kvsall",
                              "complex-kvsall-smoothing"])
def test_one_session_the_same_both_ways(monkeypatch: pytest.MonkeyPatch, kw: dict) -> None:
    a, b = _train_both_ways(monkeypatch, 1, epochs=6, patience=50, **kw)
    assert a["hand"] > 0 and b["hand"] == 0  # each way took its own path
    assert len(a["loss"][0]) == len(b["loss"][0]) == 6
    assert a["loss"] == [pytest.approx(x, rel=1e-5) for x in b["loss"]]
    for x, y in zip(a["params"], b["params"]):
        assert torch.allclose(x, y, rtol=1e-4, atol=1e-6)
    assert a["mrr"] == b["mrr"] and a["mrr"] > 0.1


@pytest.mark.parametrize("strategy, kw", [
    ("replay+distill", {}),  # the default: distillation merged into the training batch
    ("replay+distill", {"model": "rescal"}),
    ("replay+distill", {"distill_mode": "batch"}),
    ("replay+l2", {}), ("replay+ewc", {}), ("finetune", {}),
])
def test_continual_sessions_the_same_both_ways(monkeypatch: pytest.MonkeyPatch, strategy: str, kw: dict) -> None:
    # session_lr_reset=0: a full reset lets Adagrad turn a rounding-level gradient (~1e-10) of a
    # row the first session fitted into a step of ~lr / 2, so the ways would differ by more than rounding
    a, b = _train_both_ways(monkeypatch, 3, strategy=strategy, epochs=5, patience=50, warm_patience=50,
                            replay_per_epoch=8, session_lr_reset=0.0, cl_weight=0.5, **kw)
    assert a["hand"] > 0 and b["hand"] == 0
    assert [len(x) for x in a["loss"]] == [len(x) for x in b["loss"]] == [5, 5, 5]
    for la, lb in zip(a["loss"], b["loss"]):
        assert la == pytest.approx(lb, rel=1e-4)
    for x, y in zip(a["params"], b["params"]):
        assert torch.allclose(x, y, rtol=1e-3, atol=1e-5)
    assert a["mrr"] == b["mrr"] and a["mrr"] > 0.1


def test_without_private_kernels_training_falls_back_to_torch_optim_and_says_so_once(
        monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    """No torch._fused_adagrad_: torch.optim's fused Adagrad instead (the same kernel inside: the
    same parameters, bit for bit), and one log line however many trainings."""
    from bt_robot.kge import optimisers

    assert optimisers.KERNELS  # torch 2.13 has them
    out = []
    real_step = torch.optim.Adagrad.step
    for kernels in (True, False):
        monkeypatch.setattr(optimisers, "KERNELS", kernels)
        monkeypatch.setattr(optimisers, "_said_fallback", False)
        steps = {"n": 0}
        monkeypatch.setattr(torch.optim.Adagrad, "step",
                            lambda self, *a, **k: steps.__setitem__("n", steps["n"] + 1) or real_step(self, *a, **k))
        caplog.clear()
        with caplog.at_level(logging.INFO, logger="bt_robot.kge.optimisers"):
            for _ in range(2):
                learner = ContinualLearner(tiny_config(epochs=3, patience=50))
                learner.learn_session(grid_graph("a"))
        said = [r for r in caplog.records if r.name == "bt_robot.kge.optimisers"]
        out.append((steps["n"], len(said), learner.model.ent.detach().clone(), type(learner.optimiser)))
    (steps_k, said_k, ent_k, kind_k), (steps_none, said_none, ent_none, kind_none) = out
    assert steps_k == 0 and said_k == 0 and kind_k is optimisers.Adagrad  # no batch goes through torch.optim
    assert steps_none > 0 and said_none == 1 and "torch.optim" in caplog.records[-1].getMessage()
    assert kind_none is optimisers.TorchFallback
    assert torch.equal(ent_k, ent_none)


@pytest.mark.parametrize("name", ["analogy", "complex", "distmult"])
def test_the_n3_plan_is_n3_parts_bit_for_bit(name: str) -> None:
    """The fast path's N3 written into its plan's buffers (sqrt into its own buffer, copied to
    both halves of coef) gives n3_parts' value and coef exactly, with and without tails."""
    from bt_robot.kge.models import model_class

    g = torch.Generator().manual_seed(4)
    for dim, B in ((200, 64), (200, 128), (7, 5)):
        m = model_class(name)(209, 15, dim, generator=g)
        e, rq = torch.randint(0, 209, (B,), generator=g), torch.randint(0, 30, (B,), generator=g)
        for tail in (None, torch.randint(0, 209, (B,), generator=g)):
            with torch.no_grad():
                _, value, part = m.fast_queries(m.ent, m.rel, m.rel_inv, e, rq, tail, 0.05, {})
                plan = part[3]
                want, coef = m.n3_parts(plan.x.clone())
                assert value is not None and torch.equal(value, want)
                assert torch.equal(plan.rows, coef)
