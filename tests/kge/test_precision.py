"""``KGEConfig.matmul_precision``: float32 (the default) is the plain float32 products bit for bit;
bfloat16 rounds the fast path's three products' operands, trains to about the same MRR, and
keeps parameters, optimiser state and ranking in float32; a bad value is refused by name."""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import pytest
import torch
from kge_testdata import grid_graph, tiny_config

import bt_robot.kge.fast as fast
from bt_robot.errors import UserError
from bt_robot.kge import ContinualLearner, KGEConfig
from bt_robot.kge.config import MATMUL_PRECISIONS
from bt_robot.kge.models.analogy import Analogy
from bt_robot.kge.training import batch_loss, make_examples


def test_the_choices_are_the_fast_paths_dtypes() -> None:
    assert MATMUL_PRECISIONS == tuple(fast.MATMUL_DTYPES)
    assert KGEConfig().matmul_precision == "float32" and fast.MATMUL_DTYPES["float32"] is None
    assert fast.MATMUL_DTYPES["bfloat16"] is torch.bfloat16


@pytest.mark.parametrize("make", [lambda: KGEConfig(matmul_precision="float16"),
                                  lambda: KGEConfig.from_dict({"matmul_precision": "bf16"}),  # a run's [kge] table
                                  lambda: dataclasses.replace(KGEConfig(), matmul_precision="")])
def test_a_bad_precision_is_refused_by_name(make) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(UserError, match=r"matmul_precision=.* is not valid; expected float32 or bfloat16"):
        make()


def test_a_runs_kge_table_is_checked_before_the_run(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from bt_robot.cli import main

    cfg = tmp_path / "run.toml"
    cfg.write_text('[kge]\nmatmul_precision = "fp16"\n')
    assert main(["run", "--no-render", "--config", str(cfg), "--run-dir", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "matmul_precision='fp16' is not valid; expected float32 or bfloat16" in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_the_train_command_takes_the_choices() -> None:
    from bt_robot.commands.train import add_config_arguments, config_from_args

    ap = argparse.ArgumentParser(allow_abbrev=False, exit_on_error=False)
    add_config_arguments(ap)
    assert config_from_args(ap.parse_args([])).matmul_precision == "float32"
    assert config_from_args(ap.parse_args(["--matmul-precision", "bfloat16"])).matmul_precision == "bfloat16"
    with pytest.raises(argparse.ArgumentError):
        ap.parse_args(["--matmul-precision", "float16"])


def _batch(low: torch.dtype | None, work: dict | None, seed: int = 0):  # type: ignore[no-untyped-def]
    """A 1-N batch of a random ANALOGY model: (model, inputs, value, gradients)."""
    g = torch.Generator().manual_seed(seed)
    model = Analogy(300, 7, 24, True, 0.3, g)
    e, rq, y = torch.randint(0, 300, (40,), generator=g), torch.randint(0, 14, (40,), generator=g), \
        torch.randint(0, 300, (40,), generator=g)
    value, saved = fast.all_entities_ce(model.ent, model.rel, model.rel_inv, e, rq, y, model, 0.0, 0.0,
                                        None, work, low)
    grads = [x.clone() for x in fast.all_entities_ce_grads(saved)]
    return model, (e, rq, y), float(value), grads


@pytest.mark.parametrize("work", [None, {}], ids=["fresh", "work"])
def test_float32_is_the_plain_float32_products(work: dict | None) -> None:
    """The default computes ``log_softmax(q @ ent.T)``, ``ds @ ent`` and ``ds.T @ q`` in float32:
    the same bits as those expressions written plainly (no rounding to bfloat16 anywhere)."""
    model, (e, rq, y), value, (d_ent, _, _) = _batch(None, work)
    with torch.no_grad():
        q = model.tail_query(model.ent[e], model.all_relations()[rq])
        logp = torch.log_softmax(q @ model.ent.t(), 1)
        ds = logp.exp()
        ds[torch.arange(40), y] -= 1.0
        ds /= 40
    assert value == pytest.approx(-logp[torch.arange(40), y].mean().item(), rel=1e-6)
    want = torch.mm(ds.t(), q)
    want.index_add_(0, e, model.head_query(torch.mm(ds, model.ent), model.all_relations()[rq]))
    assert d_ent.dtype == torch.float32
    assert torch.allclose(d_ent, want, rtol=1e-5, atol=1e-8)
    # bit for bit against the same call on a fresh model with the setting spelled out
    _, _, value2, grads2 = _batch(fast.MATMUL_DTYPES[KGEConfig(matmul_precision="float32").matmul_precision], work)
    assert value == value2 and torch.equal(d_ent, grads2[0])


@pytest.mark.parametrize("work", [None, {}], ids=["fresh", "work"])
def test_bfloat16_is_close_to_float32_but_not_equal(work: dict | None) -> None:
    _, _, v32, g32 = _batch(None, None)
    _, _, v16, g16 = _batch(torch.bfloat16, work)
    assert v16 == pytest.approx(v32, rel=5e-3) and v16 != v32
    for a, b in zip(g32, g16):
        assert b.dtype == torch.float32
        cos = torch.nn.functional.cosine_similarity(a.flatten(), b.flatten(), 0).item()
        assert cos > 0.999, cos
    assert not torch.equal(g32[0], g16[0])  # the products did use bfloat16 operands


def test_the_autograd_node_takes_the_precision_too() -> None:
    """``batch_loss`` (the fast loss as an autograd node, when a penalty needs the graph) honours it."""
    graph = grid_graph("a", n=10)
    ents = sorted({x for h, _, t in graph for x in (h, t)})
    rels = sorted({r for _, r, _ in graph})
    trip = np.array([[ents.index(h), rels.index(r), ents.index(t)] for h, r, t in graph])
    ex = make_examples(trip, len(rels), False)
    out = {}
    for p in MATMUL_PRECISIONS:
        g = torch.Generator().manual_seed(0)
        model = Analogy(len(ents), len(rels), 16, True, 0.3, g)
        loss = batch_loss(model, ex, slice(None), tiny_config(dim=16, matmul_precision=p), g)
        loss.backward()
        out[p] = (loss.item(), model.ent.grad.clone())
    assert out["bfloat16"][0] == pytest.approx(out["float32"][0], rel=5e-3)
    assert not torch.equal(out["bfloat16"][1], out["float32"][1])
    assert torch.allclose(out["bfloat16"][1], out["float32"][1], rtol=0.05, atol=2e-3)


@pytest.mark.parametrize("training", ["1n", "kvsall"])
def test_bfloat16_trains_to_the_float32_mrr(training: str) -> None:
    """THOR_U (209 entities), seed 0, early stop on validation: test MRR within 0.03 of float32's
    (seeds 10-14 differ by at most 0.013, docs/kge.md "Mixed precision")."""
    from bt_robot.kge import load_tsv
    from bt_robot.paths import THOR_U_DIR

    tr, va, te, al = (load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test", "all"))
    names = sorted({x for h, _, t in al for x in (h, t)})
    res = {}
    for p in MATMUL_PRECISIONS:
        learner = ContinualLearner(KGEConfig(training=training, threads=1, strategy="finetune", matmul_precision=p))
        learner.add_entities(names)
        r = learner.learn_session(tr, va, al)
        assert learner.model.ent.dtype == torch.float32  # parameters stay float32
        assert all(s.dtype == torch.float32 for st in learner.optimiser.state.values() for s in st.values()
                   if isinstance(s, torch.Tensor) and s.is_floating_point())
        res[p] = (r.loss, learner.evaluate(te, al).mrr)
    loss16, mrr16 = res["bfloat16"]
    loss32, mrr32 = res["float32"]
    assert loss16[-1] < 0.7 * loss16[0] and loss32[-1] < 0.7 * loss32[0]  # it trains (4.5 -> 2.6 at 1-N)
    assert loss16[:3] != loss32[:3]  # ... on rounded products
    assert loss16[:3] == [pytest.approx(x, rel=0.01) for x in loss32[:3]]
    assert mrr32 > 0.65 and abs(mrr16 - mrr32) < 0.03, (mrr16, mrr32)
