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

from bt_robot.kge import fast
from bt_robot.kge.config import KGEConfig
from bt_robot.kge.evaluation import FilterIndex, evaluate
from bt_robot.kge.fast import SoftTargets
from bt_robot.kge.models.base import Model
from bt_robot.kge.models.block import BlockBilinear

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
# precomputed tables (KvsAll's dense targets, the teacher's rows in strategies.Distiller): up to this many floats
PRECOMPUTE_LIMIT = 20_000_000


@dataclass
class Examples:
    """Training queries ``(entity, query relation)`` with targets.

    Query relation ``r`` asks for tails of r, ``r + n_relations`` for heads of r (served
    by the inverse relation when the model is reciprocal).  For ``kvsall`` every query is
    unique and ``targets`` lists, via ``offsets``, all its true answers; otherwise there is
    one query per (triple, side) and ``target`` is the single answer.
    """

    ent: torch.Tensor
    rq: torch.Tensor
    target: torch.Tensor
    offsets: torch.Tensor | None = None
    counts: torch.Tensor | None = None
    dense: torch.Tensor | None = None  # kvsall on small graphs: the (queries, entities) targets
    teach: torch.Tensor | None = None  # merged distillation: each query's row of the teacher's table

    def densify(self, n_entities: int, limit: int = PRECOMPUTE_LIMIT, normalise: bool = False) -> None:
        """Precompute the multi-hot targets when they fit in ``limit`` floats; ``normalise``:
        each row divided by its number of answers, as the cross-entropy loss uses them (the
        training loop asks :func:`_kvsall_targets` for the same form: normalised iff the loss is
        cross-entropy)."""
        if self.offsets is None or self.counts is None or len(self) * n_entities > limit:
            return
        self.dense = _kvsall_targets(self, slice(None), len(self), n_entities, torch.get_default_dtype(), normalise)

    def permuted(self, perm: torch.Tensor) -> Examples:
        """The queries in ``perm``'s order (one gather per epoch; batches are then slices).
        KvsAll without dense targets keeps ``target`` and permutes ``offsets`` / ``counts``."""
        def take(x: torch.Tensor | None) -> torch.Tensor | None:
            return None if x is None else x[perm]

        if self.offsets is None:
            return Examples(self.ent[perm], self.rq[perm], self.target[perm], teach=take(self.teach))
        return Examples(self.ent[perm], self.rq[perm], self.target, take(self.offsets), take(self.counts),
                        take(self.dense), take(self.teach))

    def __len__(self) -> int:
        return int(self.ent.shape[0])


def make_examples(triples: np.ndarray, n_relations: int, kvsall: bool) -> Examples:
    """The training queries of id ``triples``, both directions (tail queries, then head queries as ``r + n_relations``)."""
    h, r, t = triples[:, 0], triples[:, 1], triples[:, 2]
    ent = np.concatenate([h, t])
    rq = np.concatenate([r, r + n_relations])
    tgt = np.concatenate([t, h])
    if not kvsall:
        return Examples(torch.as_tensor(ent), torch.as_tensor(rq), torch.as_tensor(tgt))
    pairs = np.unique(np.stack([ent, rq, tgt], 1), axis=0)  # sorted by (ent, rq)
    keys, start, counts = np.unique(pairs[:, :2], axis=0, return_index=True, return_counts=True)
    return Examples(torch.as_tensor(keys[:, 0]), torch.as_tensor(keys[:, 1]), torch.as_tensor(pairs[:, 2]),
                    torch.as_tensor(start), torch.as_tensor(counts))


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
    return fast.covers(model.reciprocal, cfg.dropout, cfg.training, cfg.loss, cfg.regulariser, cfg.reg_weight)


def _fast_path(model: Model, cfg: KGEConfig) -> bool:
    """Whether the hand-written gradient of :mod:`bt_robot.kge.fast` trains this model and
    configuration (``cfg.fast``, a model that has it, the loss it computes); else autograd."""
    return cfg.fast and model.has_fast_path and _softmax_loss(model, cfg)


def _multi_hot(ex: Examples, idx: torch.Tensor | slice, B: int, N: int, dtype: torch.dtype) -> torch.Tensor:
    """(B, N) 0/1 targets of KvsAll queries ``idx`` from ``target`` / ``offsets`` / ``counts``."""
    assert ex.offsets is not None and ex.counts is not None
    cnt = ex.counts[idx]
    rows = torch.repeat_interleave(torch.arange(B), cnt)
    first = torch.repeat_interleave(ex.offsets[idx], cnt)
    within = torch.arange(rows.shape[0]) - torch.repeat_interleave(torch.cumsum(cnt, 0) - cnt, cnt)
    y = torch.zeros(B, N, dtype=dtype)
    y[rows, ex.target[first + within]] = 1.0
    return y


def _kvsall_targets(ex: Examples, idx: torch.Tensor | slice, B: int, N: int, dtype: torch.dtype,
                    normalise: bool) -> torch.Tensor:
    """(B, N) targets of KvsAll queries ``idx``: 0/1, or (``normalise``) each row divided by its
    number of answers; from ``ex.dense`` when it was precomputed (by :meth:`Examples.densify`
    with the same ``normalise``), else built for the batch."""
    if ex.dense is not None and ex.dense.shape[1] == N:
        return ex.dense[idx]
    y = _multi_hot(ex, idx, B, N, dtype)
    return y / y.sum(1, keepdim=True) if normalise else y


FastInputs = tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, BlockBilinear, float,
                   float]


def _fast_inputs(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig) -> FastInputs:
    """The arguments of :func:`bt_robot.kge.fast.all_entities_ce` for the queries ``idx``."""
    assert isinstance(model, BlockBilinear)  # has_fast_path
    e, rq = ex.ent[idx], ex.rq[idx]
    N = model.n_entities
    w = cfg.reg_weight if cfg.regulariser == "n3" and cfg.reg_weight > 0 else 0.0
    y = ex.target[idx] if cfg.training == "1n" else _kvsall_targets(ex, idx, e.shape[0], N, model.ent.dtype, True)
    return model.ent, model.rel, model.rel_inv, e, rq, y, model, cfg.label_smoothing, w


def batch_loss(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig,
               g: torch.Generator, soft: SoftTargets | None = None) -> torch.Tensor:
    """The loss of the queries ``idx`` (ids, or a slice of ``ex``), with its autograd graph.

    This is the reference: ordinary torch operators, for every configuration.  With
    ``cfg.fast`` and a configuration :mod:`bt_robot.kge.fast` covers, the same loss comes from
    its hand-written gradient (an autograd node whose backward is written by hand).  ``soft``:
    merged distillation (covered configurations only), see
    :func:`bt_robot.kge.fast.all_entities_ce`."""
    if _fast_path(model, cfg):
        return fast.AllEntitiesCE.apply(*_fast_inputs(model, ex, idx, cfg), soft)
    e, rq = ex.ent[idx], ex.rq[idx]
    B = e.shape[0]
    N = model.n_entities
    q, ee, rr = query_vectors(model, e, rq, cfg.dropout, g)
    tail_emb: torch.Tensor | None = None
    if cfg.training == "negative":
        tgt = ex.target[idx]
        k = cfg.neg_samples
        neg = torch.randint(0, N, (B, k), generator=g)
        cand = torch.cat([tgt.view(-1, 1), neg], 1)
        ce = F.embedding(cand, model.ent)
        scores = (q.unsqueeze(1) * ce).sum(-1)
        tail_emb = F.embedding(tgt, model.ent)
        if cfg.loss == "ce":
            loss = F.cross_entropy(scores, torch.zeros(B, dtype=torch.long))
        else:
            y = torch.zeros_like(scores)
            y[:, 0] = 1.0
            loss = F.binary_cross_entropy_with_logits(scores, y, reduction="sum") / B
    else:
        scores = q @ model.ent.T
        if cfg.training == "1n":
            tgt = ex.target[idx]
            tail_emb = F.embedding(tgt, model.ent)
            if cfg.loss == "ce":
                loss = F.cross_entropy(scores, tgt, label_smoothing=cfg.label_smoothing)
            else:
                y = torch.zeros_like(scores)
                y[torch.arange(B), tgt] = 1.0
                y = y * (1 - cfg.label_smoothing) + cfg.label_smoothing / N
                loss = F.binary_cross_entropy_with_logits(scores, y, reduction="sum") / B
        else:
            y = _kvsall_targets(ex, idx, B, N, model.ent.dtype, cfg.loss == "ce")
            if cfg.loss == "ce":
                loss = F.cross_entropy(scores, y, label_smoothing=cfg.label_smoothing)
            else:
                y = y * (1 - cfg.label_smoothing) + cfg.label_smoothing / N
                loss = F.binary_cross_entropy_with_logits(scores, y, reduction="sum") / B
        if soft is not None:  # merged distillation: + w_row * KL(p_teacher || softmax), see fast.all_entities_ce
            loss = loss + (soft[2] - (soft[0] * torch.log_softmax(scores, 1)).sum()) / B
    if cfg.regulariser != "none" and cfg.reg_weight > 0:
        xs = model.penalty_rows(ee, rr, tail_emb)
        if cfg.regulariser == "n3":
            loss = loss + cfg.reg_weight * model.n3(*xs) / B
        else:
            loss = loss + cfg.reg_weight * sum((x ** 2).sum() for x in xs) / B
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


def train(model: Model, optimiser: torch.optim.Optimizer, triples: np.ndarray, cfg: KGEConfig,
          g: torch.Generator, valid: np.ndarray | None = None, filt: FilterIndex | None = None,
          penalty: Penalty | None = None, progress: Callable[[str], None] | None = None,
          should_stop: Callable[[], bool] | None = None, label: str = "",
          relation_names: list[str] | None = None, replay: np.ndarray | None = None) -> TrainResult:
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
    kvsall = cfg.training == "kvsall"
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

    def examples(trip: np.ndarray) -> Examples:
        ex = make_examples(trip, model.n_relations, kvsall)
        ex.densify(model.n_entities, normalise=cfg.loss == "ce")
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
    names = relation_names or [str(i) for i in range(model.n_relations)]
    best: list[torch.Tensor] | None = None
    bad = 0
    best_loss = float("inf")
    has_valid = valid is not None and valid.shape[0] > 0
    # the fast path (cfg.fast, a covered loss) without a penalty, or with a penalty whose
    # gradient is written by hand too, needs no autograd graph: its gradients go straight to
    # the optimiser's kernel (bit for bit what backward() + step() compute)
    hand: HandPenalty | None = penalty if getattr(penalty, "hand_gradient", False) else None  # type: ignore[assignment]
    direct = (fast.direct_adagrad(optimiser, [model.ent, model.rel, model.rel_inv])
              if (penalty is None or hand is not None) and _fast_path(model, cfg) else None)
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
        for lo in range(0, n, cfg.batch_size):
            hi = min(lo + cfg.batch_size, n)
            soft = in_batch.soft(ep.teach[lo:hi]) if ep.teach is not None else None  # type: ignore[union-attr]
            if direct is not None:
                loss, saved = fast.all_entities_ce(*_fast_inputs(model, ep, slice(lo, hi), cfg), soft)
                grads = list(fast.all_entities_ce_grads(saved))
                if hand is not None:
                    kl, d_grads = hand.value_and_grads(model)
                    if kl is not None and d_grads is not None:
                        for full, part in zip(grads, d_grads):
                            full[: part.shape[0]].add_(part)
                        loss = loss + kl
                direct(grads)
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
            assert valid is not None
            m = evaluate(model, valid, filt, names)
            res.valid_mrr.append(m.mrr)
            res.valid_hits10.append(m.hits10)
            msg += f"  valid MRR {m.mrr:.4f}  Hits@10 {m.hits10:.4f}"
            if best is None or m.mrr > res.best_valid_mrr:
                res.best_valid_mrr, res.best_epoch, bad = m.mrr, epoch, 0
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
