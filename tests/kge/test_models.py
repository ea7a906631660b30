"""Every registered model trains, grows, learns a continual session and survives a checkpoint;
the model files and the registry agree; each model's score is its paper's."""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path

import pytest
import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.errors import UserError
from bt_robot.kge import ContinualLearner, KGEConfig
from bt_robot.kge.models import DEFAULT, MODEL_NAMES, REGISTRY, model_class, resolver
from bt_robot.kge.models.base import Model
from bt_robot.kge.training import _fast_path

COVERED = ("analogy", "complex", "distmult", "rescal")  # what the test below runs; the meta-test checks it


@pytest.mark.parametrize("name", COVERED)
def test_every_model_trains_grows_continues_and_round_trips(name: str, tmp_path: Path) -> None:
    learner = ContinualLearner(tiny_config(model=name, epochs=30, patience=30, replay_size=20))
    assert isinstance(learner.model, REGISTRY[name]) and learner.strategy.spec == "replay+distill"
    a, b = grid_graph("a"), grid_graph("b")
    first = learner.learn_session(a, a)
    assert first.loss[-1] < 0.5 * first.loss[0]  # it learns
    assert first.valid_mrr[-1] > 0.5  # its training triples rank well above chance (1/24 entities)
    # growth: earlier rows (and their optimiser state) are kept bit for bit, new ones appended
    ent, rel = learner.model.ent.detach().clone(), learner.model.rel.detach().clone()
    assert learner.add_entities(["new.o"]) == ["new.o"] and learner.add_relations(["NewRel"]) == ["NewRel"]
    assert torch.equal(learner.model.ent[: ent.shape[0]].detach(), ent)
    assert torch.equal(learner.model.rel[: rel.shape[0]].detach(), rel)
    assert learner.model.rel.shape == (rel.shape[0] + 1, rel.shape[1])
    learner.save(tmp_path / "m")
    back = ContinualLearner.load(tmp_path / "m")
    assert type(back.model) is type(learner.model)
    assert back.predict_tails("aobj1.o", "InRoom", k=3) == learner.predict_tails("aobj1.o", "InRoom", k=3)
    # a continual session (replay + distillation from the previous model) on both: bit-identical
    r1 = learner.learn_session(b + a[:3], b)
    r2 = back.learn_session(b + a[:3], b)
    assert r1.loss == r2.loss and torch.equal(learner.model.ent, back.model.ent)
    assert r1.valid_mrr[-1] > 0.3
    assert learner.evaluate(a, a).mrr > 0.3  # the first session is not forgotten outright
    assert learner.predict_heads("broom0.r", "InRoom", k=2) == back.predict_heads("broom0.r", "InRoom", k=2)


def test_registry_covers_every_model_file_and_class() -> None:
    """A model file without its registered class, or a class not run by the test above, fails here."""
    options = resolver().options
    assert set(MODEL_NAMES) == set(REGISTRY) == options == set(COVERED)
    assert DEFAULT == KGEConfig().model == "analogy"
    for name in MODEL_NAMES:
        module = importlib.import_module(f"bt_robot.kge.models.{name}")
        defined = [c for _, c in inspect.getmembers(module, inspect.isclass)
                   if issubclass(c, Model) and c.__module__ == module.__name__]
        assert defined == [REGISTRY[name]], name  # one model per file, registered under the file's name
    assert model_class("ComplEx") is REGISTRY["complex"]
    with pytest.raises(UserError, match="expected one of analogy, complex, distmult, rescal"):
        model_class("complx")
    with pytest.raises(UserError, match="model='transe' is not valid"):
        KGEConfig(model="transe")


@pytest.mark.parametrize("name", COVERED)
def test_scores_of_both_sides_agree_with_the_triple_score(name: str) -> None:
    g = torch.Generator().manual_seed(0)
    m = model_class(name)(6, 2, 8, reciprocal=False, generator=g)
    h, r, t = torch.tensor([1, 4]), torch.tensor([0, 1]), torch.tensor([2, 3])
    with torch.no_grad():
        tails, heads = m.score_tails(h, r), m.score_heads(t, r)
        for i in range(2):
            assert float(tails[i, 3]) == pytest.approx(float(m.score_hrt(h[i:i + 1], r[i:i + 1], torch.tensor([3]))),
                                                       rel=1e-5)
            assert float(heads[i, 5]) == pytest.approx(float(m.score_hrt(torch.tensor([5]), r[i:i + 1], t[i:i + 1])),
                                                       rel=1e-5)


@pytest.mark.parametrize("name", COVERED)
@pytest.mark.parametrize("reciprocal", [True, False])
def test_rank_queries_give_the_scores_of_both_sides_bit_for_bit(name: str, reciprocal: bool) -> None:
    """rank_queries @ ent.T (what ValidRanker writes into its table) is score_tails / score_heads
    exactly, at THOR_U's size and at odd sizes, on tables of widely spread magnitudes."""
    g = torch.Generator().manual_seed(2)
    for dim in ((8, 20) if name == "rescal" else (200, 7, 2, 1)):
        m = model_class(name)(60, 5, dim, reciprocal=reciprocal, generator=g)
        with torch.no_grad():
            m.ent.mul_(torch.exp(2 * torch.randn(m.ent.shape, generator=g)))
            m.rel.mul_(3.0)
        for b in (1, 5, 192):
            a, r = torch.randint(0, 60, (b,), generator=g), torch.randint(0, 5, (b,), generator=g)
            with torch.no_grad():
                for heads in (False, True):
                    want = (m.score_heads if heads else m.score_tails)(a, r)
                    assert torch.equal(m.rank_queries(a, r, heads) @ m.ent.T, want), (dim, b, heads)


def test_each_score_is_its_papers() -> None:
    g = torch.Generator().manual_seed(2)
    h, r, t = (torch.randn(3, 8, generator=g) for _ in range(3))
    cx = model_class("complex")(0, 0, 8)
    z = [torch.complex(x[:, :4], x[:, 4:]) for x in (h, r, t)]  # ComplEx: Re(<h, r, conj t>)
    assert torch.allclose((cx.tail_query(h, r) * t).sum(-1), (z[0] * z[1] * z[2].conj()).real.sum(-1), atol=1e-5)
    dm = model_class("distmult")(0, 0, 8)  # DistMult: <h, r, t>
    assert torch.allclose((dm.tail_query(h, r) * t).sum(-1), (h * r * t).sum(-1), atol=1e-5)
    rs = model_class("rescal")(0, 0, 8)  # RESCAL: h^T W t
    w = torch.randn(3, 64, generator=g)
    want = torch.einsum("bi,bij,bj->b", h, w.view(3, 8, 8), t)
    assert torch.allclose((rs.tail_query(h, w) * t).sum(-1), want, atol=1e-5)
    assert torch.allclose((h * rs.head_query(t, w)).sum(-1), want, atol=1e-5)


def test_a_model_without_a_fast_path_trains_by_autograd(monkeypatch: pytest.MonkeyPatch) -> None:
    cfg = tiny_config(model="rescal")
    assert all(_fast_path(model_class(name)(0, 0, 8), cfg) for name in COVERED)  # every model has one today
    monkeypatch.setattr(REGISTRY["rescal"], "has_fast_path", False)  # a model written without one
    assert not _fast_path(model_class("rescal")(0, 0, 8), cfg)
    learner = ContinualLearner(cfg)
    res = learner.learn_session(grid_graph("a"))
    assert res.loss[-1] < res.loss[0]
    assert learner.model.rel.grad is not None  # backward() ran (the fast path sets no .grad)


@pytest.mark.parametrize("reciprocal", [True, False])
def test_rescal_scores_without_a_graph_are_the_batched_forms(reciprocal: bool) -> None:
    """Evaluation scores RESCAL by one matrix product per relation; the same scores (to float
    rounding) as the batched ``h^T W_r`` / ``W_r t`` of every row; with a graph, the batched form."""
    m = model_class("rescal")(30, 5, 8, reciprocal=reciprocal, generator=torch.Generator().manual_seed(0))
    g = torch.Generator().manual_seed(1)
    x, r = torch.randint(0, 30, (70,), generator=g), torch.randint(0, 5, (70,), generator=g)
    with torch.no_grad():
        for grouped, batched in ((m.score_tails, Model.score_tails), (m.score_heads, Model.score_heads)):
            a, b = grouped(x, r), batched(m, x, r)
            assert a.shape == (70, 30) and torch.allclose(a, b, rtol=1e-5, atol=1e-6)
    m.score_heads(x, r).sum().backward()  # grad enabled: the autograd form, its gradient reaches the table
    assert (m.rel_inv if reciprocal else m.rel).grad is not None
