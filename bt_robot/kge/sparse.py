"""Negative sampling that touches only the rows a batch uses (a row-wise Adagrad step).

A negative-sampling batch reads the rows of its query entities, its answers, its sampled
entities and its query relations.  The plain path gathers them from the whole tables, so
``backward()`` makes a gradient the size of each table and Adagrad updates every float of it.
Here the batch's unique rows are gathered once into leaf tensors, the same loss is computed on
them, and :meth:`bt_robot.kge.optimisers.Adagrad.step_rows` runs the same fused kernel on
those rows only.  For Adagrad a row without a gradient is not changed by a dense step either
(its sum gains 0 and it moves by 0), so the result is the plain path's, bit for bit
(``tests/kge/test_sparse.py``), at a cost that does not grow with the number of entities.
Adam moves every row at every step (its moments decay), so it keeps the plain path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
import torch.nn.functional as F

from bt_robot.kge.objectives import objective

if TYPE_CHECKING:
    from bt_robot.kge.config import KGEConfig
    from bt_robot.kge.examples import Examples
    from bt_robot.kge.models.base import Model

__all__ = ["Rows", "by_hand", "rows_by_hand", "rows_grads", "rows_loss"]

# (table, row ids, the leaf holding them, the leaf's first and past-last row of this table)
Rows = list[tuple[torch.Tensor, torch.Tensor, torch.Tensor, int, int]]


def rows_loss(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig,
              g: torch.Generator) -> tuple[torch.Tensor, Rows]:
    """The negative-sampling loss of queries ``idx`` on leaves of the rows they use, and the
    ``(table, ids, leaf)`` of each table (after ``backward()``, ``leaf.grad`` is the rows'
    gradient).  The random draws are the plain path's, in its order (dropout, then negatives)."""
    training, loss_fn, penalty = objective(cfg)
    e, rq, tgt = ex.ent[idx], ex.rq[idx], ex.target[idx]
    B, R = int(e.shape[0]), model.n_relations
    keep = torch.rand((B, model.dim), generator=g) >= cfg.dropout if cfg.dropout > 0 else None
    neg = torch.randint(0, model.n_entities, (B, cfg.neg_samples), generator=g)
    cand = torch.cat([tgt.view(-1, 1), neg], 1)
    ids, inv = torch.unique(torch.cat([e, cand.reshape(-1)]), return_inverse=True)
    ent = model.ent.detach().index_select(0, ids).requires_grad_()
    e_local, cand_local = inv[:B], inv[B:].view(B, -1)
    fwd = rq < R
    if model.reciprocal:  # the query rows of cat([rel, rel_inv]), as query_vectors reads them
        r_ids, r_inv = torch.unique(rq, return_inverse=True)
        rel = torch.cat([model.rel.detach(), model.rel_inv.detach()], 0).index_select(0, r_ids).requires_grad_()
    else:
        r_ids, r_inv = torch.unique(torch.where(fwd, rq, rq - R), return_inverse=True)
        rel = model.rel.detach().index_select(0, r_ids).requires_grad_()
    ee = F.embedding(e_local, ent)
    ed = ee if keep is None else ee * keep / (1.0 - cfg.dropout)
    rr = F.embedding(r_inv, rel)
    if model.reciprocal:
        q = model.tail_query(ed, rr)
    else:
        q = torch.where(fwd.unsqueeze(1), model.tail_query(ed, rr), model.head_query(ed, rr))
    scores = (q.unsqueeze(1) * F.embedding(cand_local, ent)).sum(-1)
    loss = loss_fn.first(scores)
    if cfg.reg_weight > 0:
        loss = penalty.add(loss, model, model.penalty_rows(ee, rr, F.embedding(cand_local[:, 0], ent)), cfg.reg_weight, B)
    rows: Rows = [(model.ent, ids, ent, 0, int(ids.shape[0]))]
    if model.reciprocal:  # r_ids is sorted: the forward rows first, then the inverse ones
        n_fwd = int((r_ids < R).sum())
        rows.append((model.rel, r_ids[:n_fwd], rel, 0, n_fwd))
        rows.append((model.rel_inv, r_ids[n_fwd:] - R, rel, n_fwd, int(r_ids.shape[0])))
    else:
        rows.append((model.rel, r_ids, rel, 0, int(r_ids.shape[0])))
    return loss, rows


def rows_grads(rows: Rows) -> list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]:
    """``(table, ids, gradient of those rows)`` per table, after ``backward()``."""
    out = []
    for table, table_ids, leaf, lo, hi in rows:
        grad = leaf.grad if leaf.grad is not None else torch.zeros_like(leaf)
        out.append((table, table_ids, grad[lo:hi]))
    return out


def by_hand(model: Model, cfg: KGEConfig) -> bool:
    """Whether :func:`rows_by_hand` covers this configuration: ``cfg.fast``, a reciprocal model with
    the fast path, no dropout, a penalty written by hand (N3 or none)."""
    return (cfg.fast and model.has_fast_path and model.reciprocal and cfg.dropout <= 0
            and objective(cfg).penalty.hand_written)


def rows_by_hand(model: Model, ex: Examples, idx: torch.Tensor | slice, cfg: KGEConfig,
                 g: torch.Generator) -> tuple[torch.Tensor, list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]]:
    """:func:`rows_loss`'s loss (the same draws, the same rows) with its gradient written by hand,
    as the fast path writes 1-N's: the model's queries and N3 (``Model.fast_queries``), the
    candidates' scores, the loss's gradient (``Loss.first_and_grad``) and the transposes
    (``Model.fast_query_grads``); no autograd graph.  ``(loss, (table, ids, rows' gradient) per
    table)`` for ``Adagrad.step_rows``.  Equal to the autograd path to float rounding
    (``tests/kge/test_sparse.py``)."""
    _, loss_fn, penalty = objective(cfg)
    e, rq, tgt = ex.ent[idx], ex.rq[idx], ex.target[idx]
    B, R = int(e.shape[0]), model.n_relations
    neg = torch.randint(0, model.n_entities, (B, cfg.neg_samples), generator=g)
    cand = torch.cat([tgt.view(-1, 1), neg], 1)
    ids, inv = torch.unique(torch.cat([e, cand.reshape(-1)]), return_inverse=True)
    r_ids, r_inv = torch.unique(rq, return_inverse=True)  # sorted: forward rows, then inverse ones
    fwd_ids, inv_ids = r_ids[r_ids < R], r_ids[r_ids >= R] - R
    with torch.no_grad():
        ent = model.ent.index_select(0, ids)
        rel = torch.cat([model.rel.index_select(0, fwd_ids), model.rel_inv.index_select(0, inv_ids)])
        e_local, cand_local = inv[:B], inv[B:].view(B, -1)
        w = penalty.fast_weight(cfg.reg_weight)
        q, n3v, part = model.fast_queries(ent, rel, rel[:0], e_local, r_inv, cand_local[:, 0], w)
        cand_rows = ent.index_select(0, cand_local.reshape(-1)).view(B, -1, ent.shape[1])
        scores = (q.unsqueeze(1) * cand_rows).sum(-1)
        loss, ds = loss_fn.first_and_grad(scores)
        if n3v is not None:
            loss = loss + w * n3v / B
        dq = (ds.unsqueeze(2) * cand_rows).sum(1)
        d_ent = torch.zeros_like(ent).index_add_(0, cand_local.reshape(-1),
                                                (ds.unsqueeze(2) * q.unsqueeze(1)).view(-1, ent.shape[1]))
        d_rel, _ = model.fast_query_grads(d_ent, dq, part, 3.0 * w / B if w > 0 else 0.0)
    n_fwd = int(fwd_ids.shape[0])
    return loss, [(model.ent, ids, d_ent), (model.rel, fwd_ids, d_rel[:n_fwd]), (model.rel_inv, inv_ids, d_rel[n_fwd:])]
