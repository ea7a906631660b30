"""The fast path of training: a hand-written loss gradient and a direct optimiser step.

The reference is the plain autograd path (``training.batch_loss`` with ``KGEConfig.fast=False``,
then ``backward()`` and ``optimiser.step()``): the loss written with ordinary torch operators.
This module computes the same loss of the same batch, for the configurations it covers
(:func:`covers`: reciprocal relations, no dropout, cross-entropy over every entity with 1-N or
KvsAll targets, N3 or no regulariser) of a model with ``has_fast_path``, with its gradient
written by hand: the model's queries and N3 (``Model.fast_queries``: the block product of the
block-diagonal models, one matrix product per relation for RESCAL), three matrix products,
softmax, and the queries' transposes (``Model.fast_query_grads``), and no autograd node (most
of a small batch's time is per-operator overhead). Without a penalty, or
with penalties that give their gradient by hand too, those gradients go straight to the
optimiser's fused kernel (:meth:`bt_robot.kge.optimisers.TableOptimiser.step_with`), with no
``.grad`` and no autograd graph.

``KGEConfig.fast`` is the one switch; ``tests/kge/test_fast.py`` trains both ways and compares
losses, parameters and filtered MRR.

``KGEConfig.matmul_precision`` (:data:`MATMUL_DTYPES`): ``"float32"`` (the default) computes
the three (batch x entities x dim) matrix products in float32; ``"bfloat16"`` gives them
bfloat16 operands (the entity table and the queries rounded to bfloat16 once per batch, the
scores' gradient once per batch), with float32 accumulation inside the kernel and bfloat16
results turned back into float32 at once (torch 2.13 has no CPU ``mm`` with a float32 result
from bfloat16 operands).  Everything else stays float32: the queries and N3 (the model's own
products), the log-softmax and its gradient, the loss, the parameters and the optimiser's
state.  On this project's CPU (AVX512-BF16, no AMX) the three products ran 2.5-7.9x faster at
FB15k-237 size and a whole 1-N batch 1.8-3.6x; evaluation (ranking) is not touched
(``tests/kge/test_precision.py``; docs/kge.md, "Mixed precision").
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from bt_robot.kge.models.base import Model, Work, work_buffer
from bt_robot.kge.objectives import Objective

MATMUL_DTYPES: dict[str, torch.dtype | None] = {"float32": None, "bfloat16": torch.bfloat16}
"""``KGEConfig.matmul_precision`` -> the operands' dtype of the fast path's three products
(None: float32, today's floats exactly); its keys are ``config.MATMUL_PRECISIONS``."""

SoftTargets = tuple[torch.Tensor, torch.Tensor, torch.Tensor]  # merged distillation: see all_entities_ce
Saved = tuple[Any, ...]  # what all_entities_ce hands to all_entities_ce_grads


def covers(reciprocal: bool, dropout: float, obj: Objective, reg_weight: float) -> bool:
    """Whether the hand-written loss computes this configuration's loss (else: autograd only):
    a training mode scoring every entity, a softmax loss, a penalty it writes (or none)."""
    return (reciprocal and dropout <= 0 and obj.training.all_entities and obj.loss.softmax
            and (obj.penalty.hand_written or reg_weight <= 0))


def all_entities_ce(ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                    rq: torch.Tensor, target: torch.Tensor, model: Model, ls: float,
                    w: float, soft: SoftTargets | None = None,
                    work: Work | None = None, low: torch.dtype | None = None) -> tuple[torch.Tensor | float, Saved]:
    """Cross-entropy (label smoothing ``ls``) of queries ``(e, rq)`` scored against every entity,
    plus ``w / B`` times the N3 of the rows used (query entity, query relation and, for a single
    target, the target's row): the value and what :func:`all_entities_ce_grads` needs.

    ``target``: (B,) entity ids (1-N) or (B, N) rows summing to one (KvsAll).  Reciprocal model
    with ``has_fast_path`` (its :meth:`~bt_robot.kge.models.base.Model.fast_queries` gives the
    queries and N3), no dropout.  The same value as the reference (``training.batch_loss`` with
    ``fast=False``); no autograd graph is built.

    ``work`` (a dict the caller keeps across batches, each batch's step done before the next
    call): the model's and the gradients' buffers live there and are reused, and the value is a
    float, its last few float32 operations done on two scalars (:func:`_value`) rather than by a
    kernel each: the same IEEE operations, so the same bits.  Without ``work``, a 0-d tensor.

    ``soft`` (merged distillation): ``(extra, extra_sum, const)`` adds, per row, ``sum_k
    extra_k * (log extra_k / w_row - logp_k)`` / B, i.e. ``w_row * KL(p_teacher || softmax)``
    with ``extra = w_row * p_teacher`` (rows of zeros for queries without a teacher row),
    ``extra_sum`` its row sums and ``const`` the batch's sum of ``w_row * sum p log p``.
    Its gradient w.r.t. the scores is ``w_row (softmax - p_teacher)``, so the row is trained on
    the soft target ``(y + w p_teacher) / (1 + w)`` scaled by ``1 + w`` (learning without
    forgetting's form): no extra forward or backward pass.

    ``low`` (:data:`MATMUL_DTYPES`): the dtype of the score product's operands and of the
    gradient's two (bfloat16); None: float32.  The log-softmax reads the low-precision scores
    and writes float32.
    """
    with torch.no_grad():
        B, N = e.shape[0], ent.shape[0]
        hard = target.dim() == 1
        q, n3v, part = model.fast_queries(ent, rel, rel_inv, e, rq, target if hard else None, w, work)
        if low is None:
            logp = _log_softmax(q, ent, work)
            q_low = ent_low = None
        else:
            logp, q_low, ent_low = _low_log_softmax(q, ent, low, work)
        ce: torch.Tensor | float
        if work is not None and not ls and soft is None and logp.dtype == torch.float32:
            ce = _value(logp.gather(1, target.view(-1, 1)).sum() if hard else (target * logp).sum(), n3v, B, w)
        else:
            if hard:
                picked = logp.gather(1, target.view(-1, 1)).sum()
                ce = -picked / B if ls == 0 else -((1 - ls) * picked + ls / N * logp.sum()) / B
            else:
                if ls:
                    target = target * (1 - ls) + ls / N
                ce = -(target * logp).sum() / B
            if soft is not None:
                ce = ce + (soft[2] - (soft[0] * logp).sum()) / B
            if n3v is not None:
                ce = ce + w * n3v / B
            if work is not None:
                ce = ce.item()
    return ce, (ent, target, q, logp, model, ls, w, soft, part, work, q_low, ent_low)


def _log_softmax(q: torch.Tensor, ent: torch.Tensor, work: Work | None) -> torch.Tensor:
    """``log_softmax(q @ ent.T, 1)`` in float32; with ``work``, the scores and the result in
    buffers kept there (the same kernels, called with ``out=``: the same floats).  On a large
    graph a fresh (B, N) tensor costs about as much as the kernel that fills it: the allocator
    hands tens of MB back to the system and takes them again, page by page, every batch (a
    float32 log-softmax at B = 1,000, N = 14,541: 39 ms into a fresh tensor, 11 ms into a kept
    one, docs/results/kge/precision_matmul.txt)."""
    if work is None:
        return torch.log_softmax(torch.mm(q, ent.t()), 1)
    shape = (q.shape[0], ent.shape[0])
    scores = torch.mm(q, _transposed(ent, work), out=work_buffer(work, "scores", shape, q))
    return torch.log_softmax(scores, 1, out=work_buffer(work, "logp", shape, q))


def _rounded(x: torch.Tensor, low: torch.dtype, work: Work | None, key: str) -> torch.Tensor:
    """``x`` rounded to ``low`` (round to nearest even, as ``Tensor.to``), in a buffer of ``work``
    reused by the next batch (none: a fresh tensor)."""
    if work is None:
        return x.to(low)
    return work_buffer(work, key, tuple(x.shape), x, low).copy_(x)


def _low_log_softmax(q: torch.Tensor, ent: torch.Tensor, low: torch.dtype,
                     work: Work | None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``(log_softmax(q @ ent.T) in float32, q and ent rounded to low)``: the product of the
    rounded operands (float32 accumulation, a ``low`` result), widened to float32, then the
    float32 log-softmax.  With ``work`` every (B, N) tensor is a buffer kept there: on a large
    graph a fresh one costs about as much as the kernel that fills it (the allocator hands
    tens of MB back to the system and takes them again, page by page), and torch's CPU
    log-softmax from ``low`` input to float32 output is several times slower than widening
    first (torch 2.13; docs/kge.md, "Mixed precision")."""
    ent_low = _rounded(ent, low, work, "low_ent")
    q_low = _rounded(q, low, work, "low_q")
    shape = (q.shape[0], ent.shape[0])
    if work is None:
        return torch.log_softmax(torch.mm(q_low, ent_low.t()).to(q.dtype), 1), q_low, ent_low
    scores = torch.mm(q_low, ent_low.t(), out=work_buffer(work, "low_scores", shape, q, low))
    wide = work_buffer(work, "low_wide", shape, q).copy_(scores)
    return torch.log_softmax(wide, 1, out=work_buffer(work, "low_logp", shape, q)), q_low, ent_low


def _transposed(ent: torch.Tensor, work: Work | None) -> torch.Tensor:
    """``ent.t()``, made once per table when the caller keeps ``work`` (the view follows the
    table's in-place steps)."""
    if work is None:
        return ent.t()
    hit = work.get("ent_t")
    if hit is None or hit[0] is not ent:
        hit = work["ent_t"] = (ent, ent.t())
    return hit[1]


def _value(picked: torch.Tensor, n3v: torch.Tensor | None, B: int, w: float) -> float:
    """``-picked / B + w * n3v / B`` in float32, as torch's 0-d float32 operations compute it
    (numpy's float32 scalars round each operation the same way: IEEE single precision)."""
    b = np.float32(B)
    v = np.float32(-picked.item()) / b
    if n3v is not None:
        v = v + np.float32(w) * np.float32(n3v.item()) / b
    return float(v)


def all_entities_ce_grads(saved: Saved, grad: float | torch.Tensor = 1.0) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(d ent, d rel, d rel_inv) of ``grad`` times :func:`all_entities_ce`'s value (with its
    ``work``: the tensors are buffers there, overwritten by the next batch)."""
    ent, target, q, logp, model, ls, w, soft, part, work, q_low, ent_low = saved
    with torch.no_grad():
        B, N = logp.shape
        gb = grad / B
        ds = logp.exp_()  # (softmax - targets) * grad / B: d value / d scores (in logp's memory: read once)
        if soft is not None:  # + w_row (softmax - p_teacher)
            ds.mul_(soft[1].unsqueeze(1) + 1.0).sub_(soft[0])
        if target.dim() == 1:
            if ls:
                ds.sub_(ls / N)
            ds.scatter_add_(1, target.view(-1, 1), ds.new_full((B, 1), ls - 1.0))
        else:
            ds.sub_(target)
        dq_out = model.fast_dq_out(part)
        d_ent_out = None if work is None else work_buffer(work, "d_ent", tuple(ent.shape), ent)
        ds.mul_(gb)
        if ent_low is None:
            dq = torch.mm(ds, ent) if dq_out is None else torch.mm(ds, ent, out=dq_out)
            d_ent = torch.mm(ds.t(), q) if d_ent_out is None else torch.mm(ds.t(), q, out=d_ent_out)
        else:  # low operands, float32 results (mm's low result, widened)
            ds_low = _rounded(ds, ent_low.dtype, work, "low_ds")
            dq = _widened(torch.mm(ds_low, ent_low), dq_out)
            d_ent = _widened(torch.mm(ds_low.t(), q_low), d_ent_out)
        d_rel, d_rel_inv = model.fast_query_grads(d_ent, dq, part, gb * (3.0 * w) if w > 0 else 0.0)
    return d_ent, d_rel, d_rel_inv


def _widened(x: torch.Tensor, out: torch.Tensor | None) -> torch.Tensor:
    """``x`` as float32: into ``out`` when given, else a new tensor."""
    return x.float() if out is None else out.copy_(x)


class AllEntitiesCE(torch.autograd.Function):
    """:func:`all_entities_ce` as an autograd node (when a penalty needs the graph too)."""

    @staticmethod
    def forward(ctx: Any, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor,
                e: torch.Tensor, rq: torch.Tensor, target: torch.Tensor, model: Model, ls: float, w: float,
                soft: SoftTargets | None = None, low: torch.dtype | None = None) -> torch.Tensor:
        """The value; the tensors the gradient needs are kept on ``ctx``."""
        ce, saved = all_entities_ce(ent, rel, rel_inv, e, rq, target, model, ls, w, soft, low=low)
        assert isinstance(ce, torch.Tensor)  # no work: a tensor
        ctx.saved = saved  # intermediate tensors of a no-grad computation (no input nor output among them)
        return ce

    @staticmethod
    def backward(ctx: Any, grad: torch.Tensor) -> tuple[torch.Tensor | None, ...]:
        """The hand-written gradient w.r.t. ``ent``, ``rel``, ``rel_inv`` (None for the rest)."""
        saved, ctx.saved = ctx.saved, None
        return (*all_entities_ce_grads(saved, grad),) + (None,) * 8
