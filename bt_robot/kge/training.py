"""One training run with early stopping: examples, losses, regularisers, the epoch loop.

Everything random draws from the caller's ``torch.Generator`` (shuffling, dropout, negative
samples), never from torch's global generator, so runs are reproducible and a training in
a worker thread does not disturb, nor get disturbed by, other threads.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import torch
import torch.nn.functional as F

from bt_robot.kge import fast, sparse
from bt_robot.kge.config import KGEConfig
from bt_robot.kge.evaluation import FilterIndex, ValidRanker
from bt_robot.kge.examples import PRECOMPUTE_LIMIT, Examples, make_examples
from bt_robot.kge.fast import SoftTargets
from bt_robot.kge.models.base import Model, Work
from bt_robot.kge.objectives import Objective, objective
from bt_robot.kge.optimisers import TableOptimiser

__all__ = ["PRECOMPUTE_LIMIT", "Examples", "Penalty", "TrainResult", "batch_loss", "make_examples",
           "query_vectors", "train"]

log = logging.getLogger(__name__)
Penalty = Callable[[Model], torch.Tensor | None]


class InBatch(Protocol):
    """A penalty trained inside the training batch (merged distillation): soft targets per query."""

    def merge(self, model: Model, triples: np.ndarray) -> bool:
        """Take over for the session's ``triples``; False: nothing to merge (the penalty stays separate)."""

    def rows(self, e: torch.Tensor, rq: torch.Tensor, n_relations: int) -> torch.Tensor:
        """Each query's row of the soft-target table."""

    def soft(self, rows: torch.Tensor) -> SoftTargets:
        """The ``soft`` argument of the loss for table ``rows``."""


class HandPenalty(Protocol):
    """A penalty whose gradient is written by hand (so the fast path needs no autograd graph)."""

    hand_gradient: bool

    def value_and_grads(self, model: Model) -> tuple[torch.Tensor | None, tuple[torch.Tensor, ...] | None]:
        """The value and its gradient w.r.t. the first rows of ``ent``, ``rel``, ``rel_inv``; (None, None): nothing."""
def _dropout(x: torch.Tensor, p: float, g: torch.Generator) -> torch.Tensor:
    if p <= 0.0:
        return x
    keep = torch.rand(x.shape, generator=g) >= p
    return x * keep / (1.0 - p)


def query_vectors(model: Model, e: torch.Tensor, rq: torch.Tensor, p_drop: float = 0.0,
                  g: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(q, e_emb, r_emb) with ``scores = q @ ent.T`` for queries (e, rq)."""
    R = model.n_relations
    ee = F.embedding(e, model.ent)
    ed = _dropout(ee, p_drop, g) if g is not None else ee
    if model.reciprocal:
        rr = F.embedding(rq, model.all_relations())
        return model.tail_query(ed, rr), ee, rr
    fwd = rq < R
    rr = F.embedding(torch.where(fwd, rq, rq - R), model.rel)
    q = torch.where(fwd.unsqueeze(1), model.tail_query(ed, rr), model.head_query(ed, rr))
    return q, ee, rr


def _softmax_loss(model: Model, cfg: KGEConfig) -> bool:
    """Whether this configuration's loss is the one :func:`bt_robot.kge.fast.all_entities_ce`
    computes (what merged distillation needs, on either path)."""
    return fast.covers(model.reciprocal, cfg.dropout, objective(cfg), cfg.reg_weight)


def _fast_path(model: Model, cfg: KGEConfig) -> bool:
    """Whether the hand-written gradient of :mod:`bt_robot.kge.fast` trains this model and
    configuration (``cfg.fast``, a model that has it, the loss it computes); else autograd."""
    return cfg.fast and model.has_fast_path and _softmax_loss(model, cfg)


FastInputs = tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, Model, float,
                   float]


def _fast_inputs(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig,
                 obj: Objective | None = None) -> FastInputs:
    """The arguments of :func:`bt_robot.kge.fast.all_entities_ce` for the queries ``idx``
    (``obj``: ``objective(cfg)``, when the caller holds it)."""
    training, _, penalty = obj or objective(cfg)
    y = training.fast_targets(model, ex, idx)
    return (model.ent, model.rel, model.rel_inv, ex.ent[idx], ex.rq[idx], y, model, cfg.label_smoothing,
            penalty.fast_weight(cfg.reg_weight))


def _fast_batches(model: Model, ep: Examples, bs: int, obj: Objective) -> tuple[
        tuple[torch.Tensor, ...], tuple[torch.Tensor, ...], tuple[torch.Tensor, ...] | None]:
    """An epoch's batches for the direct fast path: the query entities, query relations and
    targets of each batch of ``bs`` as views (one split each rather than slices per batch);
    targets None when they are built per batch (KvsAll without precomputed dense rows)."""
    y = None
    if not obj.training.kvsall or (ep.dense is not None and ep.dense.shape[1] == model.n_entities):
        y = obj.training.fast_targets(model, ep, slice(None)).split(bs)
    return ep.ent.split(bs), ep.rq.split(bs), y


def batch_loss(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig,
               g: torch.Generator, soft: SoftTargets | None = None) -> torch.Tensor:
    """The loss of the queries ``idx`` (ids, or a slice of ``ex``), with its autograd graph.

    This is the reference: ordinary torch operators, for every configuration.  With
    ``cfg.fast`` and a configuration :mod:`bt_robot.kge.fast` covers, the same loss comes from
    its hand-written gradient (an autograd node whose backward is written by hand).  ``soft``:
    merged distillation (covered configurations only), see
    :func:`bt_robot.kge.fast.all_entities_ce`."""
    if _fast_path(model, cfg):
        return fast.AllEntitiesCE.apply(*_fast_inputs(model, ex, idx, cfg), soft, fast.MATMUL_DTYPES[cfg.matmul_precision])
    training, loss_fn, penalty = objective(cfg)
    B = int(ex.ent[idx].shape[0])
    q, ee, rr = query_vectors(model, ex.ent[idx], ex.rq[idx], cfg.dropout, g)
    loss, scores, tail_emb = training.loss(model, q, ex, idx, loss_fn, cfg, g)
    if soft is not None:  # merged distillation: + w_row * KL(p_teacher || softmax), see fast.all_entities_ce
        assert scores is not None  # merged needs a softmax over every entity (_softmax_loss)
        loss = loss + (soft[2] - (soft[0] * torch.log_softmax(scores, 1)).sum()) / B
    if cfg.reg_weight > 0:
        loss = penalty.add(loss, model, model.penalty_rows(ee, rr, tail_emb), cfg.reg_weight, B)
    return loss


@dataclass
class TrainResult:
    """What one :func:`train` call did: epochs, losses, validation figures, why it stopped."""

    epochs_run: int = 0
    best_epoch: int = 0
    best_valid_mrr: float = float("nan")
    loss: list[float] = field(default_factory=list)
    valid_mrr: list[float] = field(default_factory=list)
    valid_hits10: list[float] = field(default_factory=list)
    seconds: float = 0.0
    n_trained: int = 0  # triples trained, summed over epochs (a machine-independent cost)
    stopped: str = "max epochs"


def train(model: Model, optimiser: TableOptimiser, triples: np.ndarray, cfg: KGEConfig,
          g: torch.Generator, valid: np.ndarray | None = None, filt: FilterIndex | None = None,
          penalty: Penalty | None = None, progress: Callable[[str], None] | None = None,
          should_stop: Callable[[], bool] | None = None, label: str = "",
          replay: np.ndarray | None = None) -> TrainResult:
    """Train until early stop (validation MRR not improving for ``patience`` checks; without
    validation triples, the training loss not improving by 1 %) or max epochs.

    ``replay`` (earlier triples) is trained with ``triples`` every epoch, or a fresh sample of
    ``cfg.replay_per_epoch`` of them when that is set.  The parameters of the best
    validation epoch are restored at the end.
    """
    res = TrainResult()
    t0 = time.perf_counter()
    if triples.shape[0] == 0:
        res.stopped = "no training triples"
        return res
    obj = objective(cfg)
    kvsall = obj.training.kvsall
    covered = _softmax_loss(model, cfg)  # the loss fast.all_entities_ce computes (either path)
    sample = replay is not None and 0 < cfg.replay_per_epoch < replay.shape[0]
    if replay is not None and replay.shape[0] and not sample:
        triples = np.concatenate([triples, replay])
    # every triple the session can train on: the new ones and, when sampled, the whole buffer
    session = np.concatenate([triples, replay]) if sample else triples
    # a penalty trained inside the batch (merged distillation; covered configurations only):
    # the teacher's rows of every earlier query of the session, once; each example carries its
    # row of that table
    in_batch: InBatch | None = getattr(penalty, "in_batch", None)
    merged = in_batch is not None and covered and in_batch.merge(model, session)
    if in_batch is not None and covered and not merged:
        log.debug("%sthe penalty stays a separate term (nothing to merge into the batch, or too large)", label)

    # the fast path (cfg.fast, a covered loss) without a penalty, or with a penalty whose
    # gradient is written by hand too, needs no autograd graph: its gradients go straight to
    # the optimiser's kernel (bit for bit what backward() + step() compute)
    hand: HandPenalty | None = penalty if getattr(penalty, "hand_gradient", False) else None  # type: ignore[assignment]
    direct = optimiser.step_with if (penalty is None or hand is not None) and _fast_path(model, cfg) else None
    # the direct path's KvsAll with label smoothing: the precomputed dense targets are smoothed
    # once (the same elementwise floats fast.all_entities_ce makes of each batch's rows), and
    # their batches go to it with ls 0; targets built per batch are smoothed there
    ls = cfg.label_smoothing
    smooth = direct is not None and kvsall and ls > 0

    def examples(trip: np.ndarray) -> Examples:
        ex = make_examples(trip, model.n_relations, kvsall)
        ex.densify(model.n_entities, normalise=obj.loss.normalised_targets)
        if smooth and ex.dense is not None and ex.dense.shape[1] == model.n_entities:
            ex.dense = ex.dense * (1 - ls) + ls / model.n_entities
        if merged:
            ex.teach = in_batch.rows(ex.ent, ex.rq, model.n_relations)  # type: ignore[union-attr]
        return ex

    # 1-N with a sampled buffer: the examples of the new and of every buffer triple, built once;
    # an epoch takes its replayed triples' two query sides by index (the same examples, in the
    # same order, as make_examples on the new triples + the epoch's sample).  KvsAll with a
    # sampled buffer builds each epoch's examples in the epoch.
    by_index = sample and not kvsall
    ex: Examples | None = None if sample and kvsall else examples(session if by_index else triples)
    if by_index:
        assert replay is not None
        T, M = triples.shape[0], replay.shape[0]
        ar = torch.arange(T)
    best: list[torch.Tensor] | None = None
    bad = 0
    best_loss = float("inf")
    has_valid = valid is not None and valid.shape[0] > 0
    # the valid split's queries and filtered answers, found once for every epoch's ranking
    ranker = ValidRanker(valid, filt) if valid is not None and has_valid else None
    # negative sampling with Adagrad and no continual penalty (which reads whole tables): a
    # batch steps only the rows it used (kge/sparse.py; the same result)
    row_wise = cfg.sparse and penalty is None and obj.training.row_wise and optimiser.row_wise
    hand_rows = row_wise and sparse.by_hand(model, cfg)  # ... with its gradient by hand (kge/sparse.py)
    work: Work = {}  # the fast path's buffers, reused by every batch of this training
    n3_weight = obj.penalty.fast_weight(cfg.reg_weight)
    low = fast.MATMUL_DTYPES[cfg.matmul_precision]  # the fast path's products' operands (None: float32)
    for epoch in range(1, cfg.epochs + 1):
        if should_stop is not None and should_stop():
            res.stopped = "cancelled"
            break
        sel: torch.Tensor | None = None
        if sample:
            assert replay is not None
            pick = torch.randperm(replay.shape[0], generator=g)[: cfg.replay_per_epoch]
            if by_index:
                sel = torch.cat([ar, T + pick, T + M + ar, 2 * T + M + pick])
            else:
                ex = examples(np.concatenate([triples, replay[pick.numpy()]]))
        assert ex is not None
        n = len(ex) if sel is None else int(sel.shape[0])
        res.n_trained += triples.shape[0] + (cfg.replay_per_epoch if sample else 0)
        model.train()
        perm = torch.randperm(n, generator=g)
        ep = ex.permuted(perm if sel is None else sel[perm])  # batches are then slices (views) of ep
        total = 0.0
        batches = _fast_batches(model, ep, cfg.batch_size, obj) if direct is not None else None
        for i, lo in enumerate(range(0, n, cfg.batch_size)):
            hi = min(lo + cfg.batch_size, n)
            soft = in_batch.soft(ep.teach[lo:hi]) if ep.teach is not None else None  # type: ignore[union-attr]
            if direct is not None:
                assert batches is not None
                e, rq, y = batches[0][i], batches[1][i], batches[2][i] if batches[2] is not None else None
                ls_b = 0.0 if smooth and y is not None else ls  # the dense rows come smoothed
                if y is None:
                    y = obj.training.fast_targets(model, ep, slice(lo, hi))
                loss, saved = fast.all_entities_ce(model.ent, model.rel, model.rel_inv, e, rq, y, model,
                                                   ls_b, n3_weight, soft, work, low)
                grads = list(fast.all_entities_ce_grads(saved))
                if hand is not None:
                    kl, d_grads = hand.value_and_grads(model)
                    if kl is not None and d_grads is not None:
                        for full, part in zip(grads, d_grads):
                            full[: part.shape[0]].add_(part)
                        loss = loss + kl
                direct(grads)
                total += float(loss) * (hi - lo)
                continue
            if row_wise and hand_rows:
                loss, grads_rows = sparse.rows_by_hand(model, ep, slice(lo, hi), cfg, g)
                optimiser.step_rows(grads_rows)
                total += loss.item() * (hi - lo)
                continue
            if row_wise:
                loss, rows = sparse.rows_loss(model, ep, slice(lo, hi), cfg, g)
                loss.backward()
                optimiser.step_rows(sparse.rows_grads(rows))
                total += loss.item() * (hi - lo)
                continue
            loss = batch_loss(model, ep, slice(lo, hi), cfg, g, soft)
            if penalty is not None:
                p = penalty(model)
                if p is not None:
                    loss = loss + p
            optimiser.zero_grad(set_to_none=True)
            loss.backward()
            optimiser.step()
            total += loss.item() * (hi - lo)
        res.loss.append(total / n)
        res.epochs_run = epoch
        msg = f"{label}epoch {epoch:3d}/{cfg.epochs}: loss {res.loss[-1]:.4f}"
        if not math.isfinite(res.loss[-1]):
            res.stopped = "loss is not finite (lower lr or reg_weight)"
            log.warning("%sepoch %d: the training loss is not finite; stopping (lower lr or reg_weight)", label, epoch)
            if progress:
                progress(msg + " — stopping: " + res.stopped)
            break
        if has_valid and epoch % cfg.eval_every == 0:
            model.eval()
            assert ranker is not None
            mrr, hits10 = ranker.totals(model)  # early stopping reads the totals
            res.valid_mrr.append(mrr)
            res.valid_hits10.append(hits10)
            msg += f"  valid MRR {mrr:.4f}  Hits@10 {hits10:.4f}"
            if best is None or mrr > res.best_valid_mrr:
                res.best_valid_mrr, res.best_epoch, bad = mrr, epoch, 0
                best = [p.detach().clone() for p in model.parameters()]
            else:
                bad += 1
            msg += f"  (best {res.best_valid_mrr:.4f} @ {res.best_epoch})"
        if not has_valid:
            # no validation triples: stop when the training loss stops improving by 1 %
            if res.loss[-1] < best_loss * 0.99:
                best_loss, bad = res.loss[-1], 0
            else:
                bad += 1
        if progress:
            progress(msg)
        if bad >= cfg.patience:
            what = "valid MRR" if has_valid else "training loss (by 1 %)"
            res.stopped = f"early stop (no better {what} for {cfg.patience} checks)"
            break
    if best is not None:
        with torch.no_grad():
            for p, b in zip(model.parameters(), best):
                p.copy_(b)
    else:
        res.best_epoch = res.epochs_run
    model.eval()
    res.seconds = time.perf_counter() - t0
    return res
