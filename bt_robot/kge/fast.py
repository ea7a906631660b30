"""The fast path of training: a hand-written loss gradient and a direct optimiser step.

The reference is the plain autograd path (``training.batch_loss`` with ``KGEConfig.fast=False``,
then ``backward()`` and ``optimiser.step()``): the loss written with ordinary torch operators.
This module computes the same loss of the same batch, for the configurations it covers
(:func:`covers`: reciprocal relations, no dropout, cross-entropy over every entity with 1-N or
KvsAll targets, N3 or no regulariser), with its gradient written by hand: one embedding
gather, the block product, three matrix products, softmax, N3 and two ``index_add_``, and no
autograd node (most of a small batch's time is per-operator overhead). Without a penalty, or
with penalties that give their gradient by hand too, those gradients go straight to the
optimiser's fused kernel (:meth:`bt_robot.kge.optimisers.TableOptimiser.step_with`), with no
``.grad`` and no autograd graph.

``KGEConfig.fast`` is the one switch; ``tests/kge/test_fast.py`` trains both ways and compares
losses, parameters and filtered MRR.
"""

from __future__ import annotations

from typing import Any

import torch

from bt_robot.kge.models.block import BlockBilinear
from bt_robot.kge.objectives import Objective

SoftTargets = tuple[torch.Tensor, torch.Tensor, torch.Tensor]  # merged distillation: see all_entities_ce
Saved = tuple[Any, ...]  # what all_entities_ce hands to all_entities_ce_grads


def covers(reciprocal: bool, dropout: float, obj: Objective, reg_weight: float) -> bool:
    """Whether the hand-written loss computes this configuration's loss (else: autograd only):
    a training mode scoring every entity, a softmax loss, a penalty it writes (or none)."""
    return (reciprocal and dropout <= 0 and obj.training.all_entities and obj.loss.softmax
            and (obj.penalty.hand_written or reg_weight <= 0))


def all_entities_ce(ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                    rq: torch.Tensor, target: torch.Tensor, model: BlockBilinear, ls: float,
                    w: float, soft: SoftTargets | None = None) -> tuple[torch.Tensor, Saved]:
    """Cross-entropy (label smoothing ``ls``) of queries ``(e, rq)`` scored against every entity,
    plus ``w / B`` times the N3 of the rows used (query entity, query relation and, for a single
    target, the target's row): the value and what :func:`all_entities_ce_grads` needs.

    ``target``: (B,) entity ids (1-N) or (B, N) rows summing to one (KvsAll).  Reciprocal model,
    no dropout.  The same value as the reference (``training.batch_loss`` with ``fast=False``);
    no autograd graph is built.

    ``soft`` (merged distillation): ``(extra, extra_sum, const)`` adds, per row, ``sum_k
    extra_k * (log extra_k / w_row - logp_k)`` / B, i.e. ``w_row * KL(p_teacher || softmax)``
    with ``extra = w_row * p_teacher`` (rows of zeros for queries without a teacher row),
    ``extra_sum`` its row sums and ``const`` the batch's sum of ``w_row * sum p log p``.
    Its gradient w.r.t. the scores is ``w_row (softmax - p_teacher)``, so the row is trained on
    the soft target ``(y + w p_teacher) / (1 + w)`` scaled by ``1 + w`` (learning without
    forgetting's form): no extra forward or backward pass.
    """
    with torch.no_grad():
        B, N = e.shape[0], ent.shape[0]
        rel_all = torch.cat([rel, rel_inv], 0)
        ee, rr = ent.index_select(0, e), rel_all.index_select(0, rq)
        q = model.tail_query_nograd(ee, rr)
        logp = torch.log_softmax(torch.mm(q, ent.t()), 1)
        hard = target.dim() == 1
        if hard:
            picked = logp.gather(1, target.view(-1, 1)).sum()
            ce = -picked / B if ls == 0 else -((1 - ls) * picked + ls / N * logp.sum()) / B
        else:
            if ls:
                target = target * (1 - ls) + ls / N
            ce = -(target * logp).sum() / B
        if soft is not None:
            ce = ce + (soft[2] - (soft[0] * logp).sum()) / B
        x = coef = None
        if w > 0:
            x = torch.cat([ee, ent.index_select(0, target), rr] if hard else [ee, rr], 0)
            n3v, coef = model.n3_parts(x)
            ce = ce + w * n3v / B
    return ce, (ent, e, rq, target, q, ee, rr, logp, x, coef, model, ls, w, rel.shape[0], rel_inv.shape[0], soft)


def all_entities_ce_grads(saved: Saved, grad: float | torch.Tensor = 1.0) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(d ent, d rel, d rel_inv) of ``grad`` times :func:`all_entities_ce`'s value."""
    ent, e, rq, target, q, ee, rr, logp, x, coef, model, ls, w, R, R_inv, soft = saved
    with torch.no_grad():
        B, N = e.shape[0], ent.shape[0]
        gb = grad / B
        ds = logp.exp()  # (softmax - targets) * grad / B: d value / d scores
        if soft is not None:  # + w_row (softmax - p_teacher)
            ds.mul_(soft[1].unsqueeze(1) + 1.0).sub_(soft[0])
        hard = target.dim() == 1
        if hard:
            if ls:
                ds.sub_(ls / N)
            ds.scatter_add_(1, target.view(-1, 1), ds.new_full((B, 1), ls - 1.0))
        else:
            ds.sub_(target)
        ds.mul_(gb)
        dq = torch.mm(ds, ent)
        d_ent = torch.mm(ds.t(), q)
        idx = e
        if x is not None:
            rows = torch.mul(x, coef).mul_(gb * (3.0 * w))  # the N3 gradient of each row of x
            if hard:
                idx = torch.cat([e, target])
        else:
            rows = ent.new_zeros(2 * B, ent.shape[1])
        n_e = rows.shape[0] - B
        model.add_head_query_(rows[:B], dq, rr)  # + d/d(query entity rows)
        model.add_head_query_(rows[n_e:], dq, ee)  # + d/d(query relation rows)
        d_ent.index_add_(0, idx, rows[:n_e])
        d_rel = ent.new_zeros(R + R_inv, ent.shape[1])
        d_rel.index_add_(0, rq, rows[n_e:])
    return d_ent, d_rel[:R], d_rel[R:]


class AllEntitiesCE(torch.autograd.Function):
    """:func:`all_entities_ce` as an autograd node (when a penalty needs the graph too)."""

    @staticmethod
    def forward(ctx: Any, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor,
                e: torch.Tensor, rq: torch.Tensor, target: torch.Tensor, model: BlockBilinear, ls: float, w: float,
                soft: SoftTargets | None = None) -> torch.Tensor:
        """The value; the tensors the gradient needs are kept on ``ctx``."""
        ce, saved = all_entities_ce(ent, rel, rel_inv, e, rq, target, model, ls, w, soft)
        ctx.save_for_backward(*saved[:10])
        ctx.rest = saved[10:]
        return ce

    @staticmethod
    def backward(ctx: Any, grad: torch.Tensor) -> tuple[torch.Tensor | None, ...]:
        """The hand-written gradient w.r.t. ``ent``, ``rel``, ``rel_inv`` (None for the rest)."""
        return (*all_entities_ce_grads(tuple(ctx.saved_tensors) + ctx.rest, grad),) + (None,) * 7
