"""One training run with early stopping: examples, losses, regularisers, the epoch loop.

Everything random draws from the caller's ``torch.Generator`` (shuffling, dropout, negative
samples), never from torch's global generator, so runs are reproducible and a training in
a worker thread does not disturb, nor get disturbed by, other threads.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch
import torch.nn.functional as F

from bt_robot.kge.config import KGEConfig
from bt_robot.kge.evaluation import FilterIndex, evaluate
from bt_robot.kge.model import Analogy

Penalty = Callable[[Analogy], torch.Tensor | None]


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
    dense: torch.Tensor | None = None  # kvsall on small graphs: the (queries, entities) 0/1 targets

    def densify(self, n_entities: int, limit: int = 20_000_000) -> None:
        """Precompute the multi-hot targets when they fit in ``limit`` floats."""
        if self.offsets is None or self.counts is None or len(self) * n_entities > limit:
            return
        y = torch.zeros(len(self), n_entities)
        rows = torch.repeat_interleave(torch.arange(len(self)), self.counts)
        y[rows, self.target] = 1.0
        self.dense = y

    def __len__(self) -> int:
        return int(self.ent.shape[0])


def make_examples(triples: np.ndarray, n_relations: int, kvsall: bool) -> Examples:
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


def query_vectors(model: Analogy, e: torch.Tensor, rq: torch.Tensor, p_drop: float = 0.0,
                  g: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(q, e_emb, r_emb) with ``scores = q @ ent.T`` for queries (e, rq)."""
    R = model.n_relations
    ee = F.embedding(e, model.ent)
    if model.reciprocal:
        rr = F.embedding(rq, model.all_relations())
        ed = _dropout(ee, p_drop, g) if p_drop > 0 and g is not None else ee
        return model.tail_query(ed, rr), ee, rr
    fwd = rq < R
    rr = F.embedding(torch.where(fwd, rq, rq - R), model.rel)
    ed = _dropout(ee, p_drop, g) if p_drop > 0 and g is not None else ee
    q = torch.where(fwd.unsqueeze(1), model.tail_query(ed, rr), model.head_query(ed, rr))
    return q, ee, rr


def n3(model: Analogy, *xs: torch.Tensor) -> torch.Tensor:
    """Nuclear 3-norm (Lacroix et al. 2018): |x|^3 on real blocks, modulus^3 on complex ones."""
    total = xs[0].new_zeros(())
    a, c = model.n_real, model.n_c
    for x in xs:
        sq = x * x
        total = total + (sq[:, :a] * x[:, :a].abs()).sum()
        if c:
            m2 = sq[:, a:a + c] + sq[:, a + c:] + 1e-12
            total = total + (m2 * m2.sqrt()).sum()
    return total


def batch_loss(model: Analogy, ex: Examples, idx: torch.Tensor, cfg: KGEConfig, g: torch.Generator) -> torch.Tensor:
    e, rq = ex.ent[idx], ex.rq[idx]
    q, ee, rr = query_vectors(model, e, rq, cfg.dropout, g)
    B = idx.shape[0]
    N = model.n_entities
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
            assert ex.offsets is not None and ex.counts is not None
            if ex.dense is not None and ex.dense.shape[1] == N:
                y = ex.dense[idx]
            else:
                cnt = ex.counts[idx]
                rows = torch.repeat_interleave(torch.arange(B), cnt)
                first = torch.repeat_interleave(ex.offsets[idx], cnt)
                within = torch.arange(rows.shape[0]) - torch.repeat_interleave(torch.cumsum(cnt, 0) - cnt, cnt)
                y = torch.zeros_like(scores)
                y[rows, ex.target[first + within]] = 1.0
            if cfg.loss == "ce":
                loss = F.cross_entropy(scores, y / y.sum(1, keepdim=True), label_smoothing=cfg.label_smoothing)
            else:
                y = y * (1 - cfg.label_smoothing) + cfg.label_smoothing / N
                loss = F.binary_cross_entropy_with_logits(scores, y, reduction="sum") / B
    if cfg.regulariser != "none" and cfg.reg_weight > 0:
        xs = [torch.cat([ee, rr] + ([tail_emb] if tail_emb is not None else []), 0)]
        if cfg.regulariser == "n3":
            loss = loss + cfg.reg_weight * n3(model, *xs) / B
        else:
            loss = loss + cfg.reg_weight * sum((x ** 2).sum() for x in xs) / B
    return loss


@dataclass
class TrainResult:
    epochs_run: int = 0
    best_epoch: int = 0
    best_valid_mrr: float = float("nan")
    loss: list[float] = field(default_factory=list)
    valid_mrr: list[float] = field(default_factory=list)
    valid_hits10: list[float] = field(default_factory=list)
    seconds: float = 0.0
    n_trained: int = 0  # triples trained, summed over epochs (a machine-independent cost)
    stopped: str = "max epochs"


def train(model: Analogy, optimiser: torch.optim.Optimizer, triples: np.ndarray, cfg: KGEConfig,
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
    sample = replay is not None and 0 < cfg.replay_per_epoch < replay.shape[0]
    if replay is not None and replay.shape[0] and not sample:
        triples = np.concatenate([triples, replay])
    ex = make_examples(triples, model.n_relations, kvsall)
    ex.densify(model.n_entities)
    names = relation_names or [str(i) for i in range(model.n_relations)]
    best: list[torch.Tensor] | None = None
    bad = 0
    best_loss = float("inf")
    for epoch in range(1, cfg.epochs + 1):
        if should_stop is not None and should_stop():
            res.stopped = "cancelled"
            break
        if sample:
            assert replay is not None
            pick = torch.randperm(replay.shape[0], generator=g)[: cfg.replay_per_epoch].numpy()
            ex = make_examples(np.concatenate([triples, replay[pick]]), model.n_relations, kvsall)
            ex.densify(model.n_entities)
        n = len(ex)
        res.n_trained += triples.shape[0] + (cfg.replay_per_epoch if sample else 0)
        model.train()
        perm = torch.randperm(n, generator=g)
        total = 0.0
        for lo in range(0, n, cfg.batch_size):
            idx = perm[lo:lo + cfg.batch_size]
            loss = batch_loss(model, ex, idx, cfg, g)
            if penalty is not None:
                p = penalty(model)
                if p is not None:
                    loss = loss + p
            optimiser.zero_grad(set_to_none=True)
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * idx.shape[0]
        res.loss.append(total / n)
        res.epochs_run = epoch
        msg = f"{label}epoch {epoch:3d}/{cfg.epochs}: loss {res.loss[-1]:.4f}"
        if not math.isfinite(res.loss[-1]):
            res.stopped = "loss is not finite (lower lr or reg_weight)"
            if progress:
                progress(msg + " — stopping: " + res.stopped)
            break
        if valid is not None and valid.shape[0] and epoch % cfg.eval_every == 0:
            model.eval()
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
        has_valid = valid is not None and valid.shape[0] > 0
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
