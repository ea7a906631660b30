"""The hand-written gradient of the fast path equals autograd on the plain formula."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from bt_robot.kge.examples import kvsall_targets, make_examples
from bt_robot.kge.fast import all_entities_ce as _all_entities_ce
from bt_robot.kge.fast import all_entities_ce_grads as _all_entities_ce_grads
from bt_robot.kge.models.analogy import Analogy


def _reference(model: Analogy, e: torch.Tensor, rq: torch.Tensor, y: torch.Tensor, ls: float, w: float) -> torch.Tensor:
    """The loss written with ordinary autograd operators (what ``batch_loss``'s slow path computes)."""
    ee, rr = F.embedding(e, model.ent), F.embedding(rq, model.all_relations())
    scores = model.tail_query(ee, rr) @ model.ent.T
    loss = F.cross_entropy(scores, y, label_smoothing=ls)
    rows = [ee, rr] + ([F.embedding(y, model.ent)] if y.dim() == 1 else [])
    return loss + w * model.n3(torch.cat(rows, 0)) / e.shape[0]


@pytest.mark.parametrize("kvsall", [False, True])
@pytest.mark.parametrize("ls, w", [(0.0, 0.0), (0.1, 0.0), (0.0, 0.05), (0.2, 0.05)])
def test_hand_gradient_matches_autograd(kvsall: bool, ls: float, w: float) -> None:
    g = torch.Generator().manual_seed(0)
    model = Analogy(9, 3, 10, reciprocal=True, generator=g)
    rng = np.random.default_rng(0)
    triples = np.unique(np.stack([rng.integers(0, 9, 40), rng.integers(0, 3, 40), rng.integers(0, 9, 40)], 1), axis=0)
    ex = make_examples(triples, 3, kvsall)
    idx = slice(0, len(ex))
    y = kvsall_targets(ex, idx, len(ex), 9, model.ent.dtype, True) if kvsall else ex.target
    value, saved = _all_entities_ce(model.ent, model.rel, model.rel_inv, ex.ent, ex.rq, y, model, ls, w)
    grads = _all_entities_ce_grads(saved)
    model.zero_grad(set_to_none=True)
    ref = _reference(model, ex.ent, ex.rq, y, ls, w)
    ref.backward()
    assert value.item() == pytest.approx(ref.item(), rel=1e-5)
    for mine, p in zip(grads, (model.ent, model.rel, model.rel_inv)):
        assert p.grad is not None and float(p.grad.abs().max()) > 0
        assert torch.allclose(mine, p.grad, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("training", ["1n", "kvsall"])
def test_direct_adagrad_is_bit_identical_to_step(training: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without a penalty the gradients go straight to the fused Adagrad kernel; a penalty that
    adds nothing takes the autograd ``backward()`` + ``step()`` route: the same parameters."""
    from bt_robot.kge.config import KGEConfig
    from bt_robot.kge.learner import _make_optimiser
    from bt_robot.kge.optimisers import Adagrad
    from bt_robot.kge.training import train

    steps = {"direct": 0, "step": 0}
    real_direct, real_step = Adagrad.step_with, Adagrad.step
    monkeypatch.setattr(Adagrad, "step_with",
                        lambda self, g: steps.__setitem__("direct", steps["direct"] + 1) or real_direct(self, g))
    monkeypatch.setattr(Adagrad, "step", lambda self: steps.__setitem__("step", steps["step"] + 1) or real_step(self))
    cfg = KGEConfig(dim=10, epochs=3, batch_size=16, training=training, label_smoothing=0.1)
    rng = np.random.default_rng(1)
    triples = np.unique(np.stack([rng.integers(0, 12, 60), rng.integers(0, 3, 60), rng.integers(0, 12, 60)], 1), axis=0)
    out, routes = [], []
    for penalty in (None, lambda m: None):
        model = Analogy(12, 3, cfg.dim, reciprocal=True, generator=torch.Generator().manual_seed(0))
        opt = _make_optimiser(cfg, model.parameters())
        steps.update(direct=0, step=0)
        train(model, opt, triples, cfg, torch.Generator().manual_seed(2), penalty=penalty)
        routes.append(dict(steps))
        out.append([p.detach().clone() for p in model.parameters()])
    # each run took its own route for every batch (else the comparison would be of a path with itself)
    assert routes[0]["direct"] > 0 and routes[0]["step"] == 0
    assert routes[1]["direct"] == 0 and routes[1]["step"] == routes[0]["direct"]
    assert all(torch.equal(a, b) for a, b in zip(*out))
    assert not torch.equal(out[0][0], Analogy(12, 3, cfg.dim, generator=torch.Generator().manual_seed(0)).ent)


def _teacher_anchor(model: Analogy, n_e: int, n_r: int) -> dict[str, torch.Tensor]:
    """A previous-session model: the first rows of ``model``, moved a little."""
    g = torch.Generator().manual_seed(5)
    return {"ent": model.ent.detach()[:n_e] + 0.05 * torch.randn(n_e, model.dim, generator=g),
            "rel": model.rel.detach()[:n_r] + 0.05 * torch.randn(n_r, model.dim, generator=g),
            "rel_inv": model.rel_inv.detach()[:n_r] + 0.05 * torch.randn(n_r, model.dim, generator=g)}


@pytest.mark.parametrize("pool", [False, True])
@pytest.mark.parametrize("over_all", [False, True])
def test_hand_distill_gradient_matches_autograd(pool: bool, over_all: bool) -> None:
    """Distillation's hand-written gradient (a soft-target cross-entropy) equals autograd's on
    the KL, on random or pool queries, over the earlier or all entities; rows added after the
    teacher get none, except entity rows when the softmax is over all entities."""
    from bt_robot.kge.strategies import Distiller

    model = Analogy(12, 4, 10, reciprocal=True, generator=torch.Generator().manual_seed(0))
    anchor = _teacher_anchor(model, 9, 3)
    rng = np.random.default_rng(3)
    trip = np.stack([rng.integers(0, 9, 20), rng.integers(0, 3, 20), rng.integers(0, 9, 20)], 1) if pool else None

    def make() -> Distiller:
        return Distiller(anchor, 0.3, torch.Generator().manual_seed(1), n=64, pool=trip, over_all=over_all)

    value, grads = make().value_and_grads(model)
    model.zero_grad(set_to_none=True)
    ref = make().loss(model)
    ref.backward()
    assert value is not None and grads is not None
    assert value.item() == pytest.approx(ref.item(), rel=1e-4, abs=1e-7) and ref.item() > 0
    for mine, p, n in zip(grads, (model.ent, model.rel, model.rel_inv), (12 if over_all else 9, 3, 3)):
        assert p.grad is not None and mine.shape[0] == n and float(mine.abs().max()) > 0
        assert torch.allclose(mine, p.grad[:n], rtol=1e-4, atol=1e-7)
        assert n == p.shape[0] or float(p.grad[n:].abs().max()) == 0.0


def test_distill_every_skips_calls_on_both_paths() -> None:
    from bt_robot.kge.strategies import Distiller

    model = Analogy(12, 4, 10, reciprocal=True, generator=torch.Generator().manual_seed(0))
    d = Distiller(_teacher_anchor(model, 9, 3), 0.3, torch.Generator().manual_seed(1), every=3)
    assert [d.value_and_grads(model)[0] is not None for _ in range(6)] == [True, False, False, True, False, False]
    assert [float(d.loss(model).detach()) > 0 for _ in range(3)] == [True, False, False]


@pytest.mark.parametrize("reciprocal", [True, False])
def test_pool_teacher_rows_once_when_merge_is_not_taken(monkeypatch: pytest.MonkeyPatch, reciprocal: bool) -> None:
    """A merged Distiller whose merge() is not taken (off the fast path) computes the teacher's
    rows of the pool once, on its first draw, and draws exactly what a batch-mode one draws
    (the same queries, the same rows bit for bit, the generator left in the same state)."""
    from bt_robot.kge.strategies import Distiller

    model = Analogy(12, 4, 10, reciprocal=True, generator=torch.Generator().manual_seed(0))
    anchor = _teacher_anchor(model, 9, 3)
    if not reciprocal:  # a non-reciprocal teacher
        anchor["rel_inv"] = anchor["rel_inv"][:0]
    rng = np.random.default_rng(3)
    pool = np.stack([rng.integers(0, 9, 20), rng.integers(0, 3, 20), rng.integers(0, 9, 20)], 1)
    calls = {"n": 0}
    real = Distiller._teacher_probs
    monkeypatch.setattr(Distiller, "_teacher_probs",
                        lambda self, e, rq: calls.__setitem__("n", calls["n"] + 1) or real(self, e, rq))
    draws = []
    for merged in (True, False):
        g = torch.Generator().manual_seed(1)
        d = Distiller(anchor, 0.3, g, n=16, pool=pool, over_all=True, merged=merged)
        assert calls["n"] == 0 and d.pool_p is None  # nothing computed before the first draw
        draws.append(([d.draw() for _ in range(4)], g.get_state()))
        assert calls["n"] == 1 and d.pool_p is not None
        calls["n"] = 0
    (a, ga), (b, gb) = draws
    assert torch.equal(ga, gb)
    for x, y in zip(a, b):
        assert all(torch.equal(u, v) for u, v in zip(x, y))
    # the rows are those the teacher gives each drawn query on its own (to float rounding: a batch
    # of the whole pool and a batch of 16 queries may take other matmul kernels on some CPUs)
    e, rq, pt = a[0]
    torch.testing.assert_close(pt, real(d, e, rq), rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("queries, over, every", [("random", "earlier", 1), ("buffer", "all", 2)])
def test_replay_distill_same_trajectory_on_both_paths(monkeypatch: pytest.MonkeyPatch, tmp_path, queries: str,
                                                      over: str, every: int) -> None:
    """replay+distill trains the same on the direct path (hand-written distill gradient, fused
    Adagrad kernel) as on the autograd path (the penalty's graph, backward() + step())."""
    from kge_testdata import grid_graph, tiny_config

    from bt_robot.kge import ContinualLearner
    from bt_robot.kge.strategies import Distiller

    # session_lr_reset=0: after a full reset, Adagrad turns a rounding-level gradient of a row the
    # first session fitted (~1e-10) into a step of ~lr / 2, so the paths would differ by rounding
    learner = ContinualLearner(tiny_config(strategy="replay+distill", epochs=3, batch_size=8, cl_weight=0.5, distill_mode="batch",
                                           session_lr_reset=0.0, distill_queries=queries, distill_over=over,
                                           distill_every=every))
    learner.learn_session(grid_graph("a"))
    learner.save(tmp_path)
    calls = {"hand": 0, "autograd": 0}
    hand, auto = Distiller.value_and_grads, Distiller.loss
    monkeypatch.setattr(Distiller, "value_and_grads", lambda self, m: calls.__setitem__("hand", calls["hand"] + 1) or hand(self, m))
    monkeypatch.setattr(Distiller, "loss", lambda self, m: calls.__setitem__("autograd", calls["autograd"] + 1) or auto(self, m))
    out = []
    for wrap in (False, True):
        other = ContinualLearner.load(tmp_path)
        if wrap:  # a plain function: train() cannot see it is distillation alone, so it uses autograd
            penalty_fn = other.strategy.penalty_fn
            other.strategy.penalty_fn = lambda f=penalty_fn: (lambda p: (lambda m: p(m)))(f())  # type: ignore[method-assign]
        res = other.learn_session(grid_graph("b"))
        out.append((res.loss, [p.detach().clone() for p in other.model.parameters()]))
    assert calls["hand"] > 0 and calls["hand"] == calls["autograd"]
    (loss_a, params_a), (loss_b, params_b) = out
    assert loss_a == pytest.approx(loss_b, rel=1e-4)
    for a, b in zip(params_a, params_b):
        assert torch.allclose(a, b, rtol=1e-4, atol=1e-5)
    assert not torch.allclose(params_a[0][: learner.model.n_entities], learner.model.ent, atol=1e-3)


@pytest.mark.parametrize("kvsall", [False, True])
def test_merged_distill_gradient_matches_autograd(kvsall: bool) -> None:
    """Distillation merged into the training batch: the batch's cross-entropy (+ N3) plus
    ``w * KL(p_teacher || softmax)`` on each row whose query existed before the session (new
    entity and relation rows: no teacher row), value and gradient against autograd."""
    from bt_robot.kge.strategies import Distiller

    model = Analogy(12, 4, 10, reciprocal=True, generator=torch.Generator().manual_seed(0))
    anchor = _teacher_anchor(model, 9, 3)
    rng = np.random.default_rng(4)
    triples = np.unique(np.stack([rng.integers(0, 12, 50), rng.integers(0, 4, 50), rng.integers(0, 12, 50)], 1), axis=0)
    w = 0.7
    d = Distiller(anchor, w, torch.Generator().manual_seed(1), over_all=True, merged=True)
    assert d.merge(model, triples) and d.active
    ex = make_examples(triples, 4, kvsall)
    rows = d.rows(ex.ent, ex.rq, 4)
    has = rows < d.table.shape[0] - 1
    assert 0 < int(has.sum()) < len(ex)  # some queries are earlier ones, some are not
    y = kvsall_targets(ex, slice(0, len(ex)), len(ex), 12, model.ent.dtype, True) if kvsall else ex.target
    value, saved = _all_entities_ce(model.ent, model.rel, model.rel_inv, ex.ent, ex.rq, y, model, 0.0, 0.05,
                                    d.soft(rows))
    grads = _all_entities_ce_grads(saved)
    model.zero_grad(set_to_none=True)
    ref = _reference(model, ex.ent, ex.rq, y, 0.0, 0.05)
    # the teacher's softmax rows, over all 12 entities with the 3 new ones at 0
    inv = ex.rq >= 4
    r = torch.where(inv, ex.rq - 4, ex.rq)
    with torch.no_grad():
        tq = torch.cat([anchor["rel"], anchor["rel_inv"]])[r.clamp_max(2) + 3 * inv.long()]
        pt = torch.softmax(d.teacher.tail_query(anchor["ent"][ex.ent.clamp_max(8)], tq) @ anchor["ent"].T, 1)
        pt = torch.cat([pt, pt.new_zeros(len(ex), 3)], 1)
    ee, rr = F.embedding(ex.ent, model.ent), F.embedding(ex.rq, model.all_relations())
    logq = torch.log_softmax(model.tail_query(ee, rr) @ model.ent.T, 1)
    kl = (pt * (pt.clamp_min(1e-12).log() - logq)).sum(1)
    ref = ref + w * (kl * has).sum() / len(ex)
    ref.backward()
    assert value.item() == pytest.approx(ref.item(), rel=1e-5)
    for mine, p in zip(grads, (model.ent, model.rel, model.rel_inv)):
        assert p.grad is not None and torch.allclose(mine, p.grad, rtol=1e-4, atol=1e-6)
    assert d.value_and_grads(model) == (None, None) and float(d.loss(model)) == 0.0  # no separate batch


def test_bounded_replay_epochs_train_new_plus_sampled_buffer_examples(monkeypatch: pytest.MonkeyPatch) -> None:
    """The buffer's examples are built once; each epoch trains the new triples' queries and
    both queries of ``replay_per_epoch`` distinct buffer triples, a fresh seeded sample."""
    from bt_robot.kge.config import KGEConfig
    from bt_robot.kge.learner import _make_optimiser
    from bt_robot.kge.training import Examples, train

    rng = np.random.default_rng(2)
    trip = np.unique(np.stack([rng.integers(0, 15, 90), rng.integers(0, 3, 90), rng.integers(0, 15, 90)], 1), axis=0)
    new, replay = trip[:20], trip[20:]
    cfg = KGEConfig(dim=8, epochs=3, batch_size=16, replay_per_epoch=10)
    seen: list[set] = []
    real = Examples.permuted

    def spy(self: Examples, perm: torch.Tensor) -> Examples:
        out = real(self, perm)
        seen.append(set(zip(out.ent.tolist(), out.rq.tolist(), out.target.tolist())))
        return out

    monkeypatch.setattr(Examples, "permuted", spy)
    params = []
    for _ in range(2):
        model = Analogy(15, 3, cfg.dim, reciprocal=True, generator=torch.Generator().manual_seed(0))
        train(model, _make_optimiser(cfg, model.parameters()), new, cfg, torch.Generator().manual_seed(3), replay=replay)
        params.append(model.ent.detach().clone())
    assert torch.equal(*params) and len(seen) == 6
    sides = lambda t: {(h, r, tl) for h, r, tl in t} | {(tl, r + 3, h) for h, r, tl in t}  # noqa: E731
    new_q, buf = sides(new.tolist()), [sides([x]) for x in replay.tolist()]
    for epoch in seen[:3]:
        assert new_q <= epoch and len(epoch) == 2 * (20 + 10)
        assert sum(b <= epoch for b in buf) == 10
    assert seen[0] != seen[1]


def test_default_replay_distill_distils_in_the_training_batch(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the defaults (merged), a warm session's batches carry the teacher's rows and no
    separate distillation batch is drawn."""
    from kge_testdata import grid_graph, tiny_config

    from bt_robot.kge import ContinualLearner
    from bt_robot.kge.strategies import Distiller

    calls = {"soft": 0, "draw": 0}
    soft, draw = Distiller.soft, Distiller.draw
    monkeypatch.setattr(Distiller, "soft", lambda self, r: calls.__setitem__("soft", calls["soft"] + 1) or soft(self, r))
    monkeypatch.setattr(Distiller, "draw", lambda self: calls.__setitem__("draw", calls["draw"] + 1) or draw(self))
    learner = ContinualLearner(tiny_config(strategy="replay+distill", epochs=3, replay_per_epoch=5))
    assert learner.config.distill_mode == "merged"
    learner.learn_session(grid_graph("a"))
    assert calls == {"soft": 0, "draw": 0}
    learner.learn_session(grid_graph("b") + grid_graph("a")[:4])
    assert calls["soft"] > 0 and calls["draw"] == 0


@pytest.mark.parametrize("model", ["analogy", "complex"])
@pytest.mark.parametrize("strategy", ["finetune", "replay+distill"])
def test_kvsall_smoothing_precomputed_equals_smoothing_per_batch(monkeypatch: pytest.MonkeyPatch, model: str,
                                                                  strategy: str) -> None:
    """KvsAll with label smoothing on the direct fast path smooths the precomputed dense targets
    once; without them (no densify) each batch's targets are built and smoothed in the loss: the
    same losses, validation MRRs and parameters, bit for bit (two sessions: distillation's soft
    targets ride on the smoothed rows in the second)."""
    from kge_testdata import grid_graph, tiny_config

    from bt_robot.kge import ContinualLearner
    from bt_robot.kge.examples import Examples

    def run() -> tuple[list, list]:
        learner = ContinualLearner(tiny_config(model=model, training="kvsall", label_smoothing=0.15, epochs=6,
                                               patience=50, warm_patience=50, strategy=strategy))
        trace = []
        for i, part in enumerate(("a", "b")):
            g = grid_graph(part, n=10)
            res = learner.learn_session(g + (grid_graph("a", n=10)[:6] if i else []), g[:5])
            trace += [res.loss, res.valid_mrr]
        return trace, [p.detach().clone() for p in learner.model.parameters()]

    dense_seen = {"n": 0}
    real = Examples.densify

    def counted(self: Examples, *a: object, **k: object) -> None:
        real(self, *a, **k)  # type: ignore[arg-type]
        dense_seen["n"] += self.dense is not None

    monkeypatch.setattr(Examples, "densify", counted)
    pre = run()
    assert dense_seen["n"] > 0
    monkeypatch.setattr(Examples, "densify", lambda self, *a, **k: None)
    per_batch = run()
    assert pre[0] == per_batch[0] and len(pre[0][0]) == 6
    assert all(torch.equal(a, b) for a, b in zip(pre[1], per_batch[1]))
