"""RESCAL (Nickel, Tresp, Kriegel, ICML 2011): a full ``dim x dim`` matrix per relation, ``h^T W_r t``.

The full bilinear family, of which the block-diagonal models are restrictions.  Its
relations cost ``dim^2`` floats each, which a graph with few relations (THOR_U: 15) affords;
trained with 1-N / KvsAll cross-entropy it was the strongest of the classic models on
FB15K-237 in Ruffinelli, Broscheit, Gemulla, "You CAN Teach an Old Dog New Tricks! On
Training Knowledge Graph Embeddings" (ICLR 2020, Table 2), a dense graph with few relations
per entity pair.  Its weight regulariser measures entity rows and relation matrices alike,
``sum |x|^3`` per float.

The fast path (:meth:`Rescal.fast_queries`) groups a batch's queries by relation and runs one
matrix product per relation of the batch (``H_r W_r``; the gradients ``dQ_r W_r^T`` and
``H_r^T dQ_r``) on the tables' own rows: the autograd path instead gathers a ``dim x dim``
matrix per query and scatters its gradient back.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from bt_robot.kge.models import register
from bt_robot.kge.models.base import Model, Work, work_buffer


@register
class Rescal(Model):
    """RESCAL scores over growable tables (relation rows are flattened ``dim x dim`` matrices)."""

    name = "rescal"
    summary = "RESCAL (Nickel et al. 2011): a full dim x dim matrix per relation, h^T W_r t"
    has_fast_path: ClassVar[bool] = True
    rank_rows_alone: ClassVar[bool] = False  # one product per relation: its floats depend on the relation's row count

    @property
    def rel_width(self) -> int:
        """A relation row holds its ``dim x dim`` matrix, row-major."""
        return self.dim * self.dim

    def _matrix(self, r: torch.Tensor) -> torch.Tensor:
        return r.reshape(*r.shape[:-1], self.dim, self.dim)

    def _init(self, n: int, width: int, generator: torch.Generator | None) -> torch.Tensor:
        # a relation matrix scaled by 1 / sqrt(dim): a query h W has the size of an entity row
        scale = self.init_scale if width == self.dim else self.init_scale / self.dim ** 0.5
        return torch.randn(n, width, generator=generator) * scale

    def tail_query(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """``h^T W_r``."""
        return (h.unsqueeze(-2) @ self._matrix(r)).squeeze(-2)

    def head_query(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """``W_r t``."""
        return (self._matrix(r) @ t.unsqueeze(-1)).squeeze(-1)

    # -- scores without autograd: one matrix product per relation ---------------------------
    def _grouped(self, x: torch.Tensor, r: torch.Tensor, table: torch.Tensor, transpose: bool) -> torch.Tensor:
        """Rows ``x_i W_{r_i}`` (``transpose``: ``W_{r_i} x_i``) by one ``(n_r, d) x (d, d)`` product per
        relation of ``r`` on the table's own rows (the batched form gathers a ``d x d`` matrix per row)."""
        d = self.dim
        order = torch.argsort(r, stable=True)
        uniq, counts = torch.unique_consecutive(r.index_select(0, order), return_counts=True)
        xs = x.index_select(0, order)
        q = torch.empty_like(xs)
        lo = 0
        for rid, n in zip(uniq.tolist(), counts.tolist()):
            W = table[rid].view(d, d)
            torch.mm(xs[lo:lo + n], W.t() if transpose else W, out=q[lo:lo + n])
            lo += n
        return torch.empty_like(q).index_copy_(0, order, q)

    def _no_graph(self, e: torch.Tensor) -> bool:
        """Whether no gradient is wanted of these scores (evaluation, predictions, a frozen teacher)."""
        return not torch.is_grad_enabled() or not (e.requires_grad or self.rel.requires_grad)

    def score_tails(self, h: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores of (h, r, every entity); without autograd, one product per relation."""
        e = self.ent if ent is None else ent
        if not self._no_graph(e):
            return super().score_tails(h, r, ent)
        with torch.no_grad():
            return self._grouped(e.index_select(0, h), r, self.rel, False) @ e.T

    def score_heads(self, t: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores of (every entity, r, t); without autograd, one product per relation."""
        e = self.ent if ent is None else ent
        if not self._no_graph(e):
            return super().score_heads(t, r, ent)
        with torch.no_grad():
            rows = e.index_select(0, t)
            q = self._grouped(rows, r, self.rel_inv, False) if self.reciprocal else self._grouped(rows, r, self.rel, True)
            return q @ e.T

    def rank_queries(self, anchor: torch.Tensor, r: torch.Tensor, heads: bool) -> torch.Tensor:
        """See :meth:`Model.rank_queries`: the queries of :meth:`score_tails` / :meth:`score_heads`
        without autograd (one product per relation)."""
        with torch.no_grad():
            rows = self.ent.index_select(0, anchor)
            if not heads:
                return self._grouped(rows, r, self.rel, False)
            return self._grouped(rows, r, self.rel_inv, False) if self.reciprocal else self._grouped(rows, r, self.rel, True)

    def penalty_rows(self, ee: torch.Tensor, rr: torch.Tensor, tail: torch.Tensor | None) -> list[torch.Tensor]:
        """Entity rows together, relation matrices apart (their rows are wider)."""
        return [torch.cat([ee] + ([tail] if tail is not None else []), 0), rr]

    # -- the fast path ---------------------------------------------------------------------
    def fast_queries(self, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                     rq: torch.Tensor, tail: torch.Tensor | None, w: float,
                     work: Work | None = None) -> tuple[torch.Tensor, torch.Tensor | None, Any]:
        """See :meth:`Model.fast_queries` (``work``: the relation matrices' buffers): the queries sorted by relation, one ``H_r W_r`` per
        relation of the batch; N3 of a relation matrix counted once per query that uses it,
        computed on the table's own row while it is in cache (no gathered copy of the matrices)."""
        d, R = self.dim, rel.shape[0]
        ee = ent.index_select(0, e)
        order = torch.argsort(rq, stable=True)
        uniq, counts = torch.unique_consecutive(rq.index_select(0, order), return_counts=True)
        ee_s = ee.index_select(0, order)
        q_s = torch.empty_like(ee_s)
        groups: list[tuple[int, int, int, torch.Tensor, torch.Tensor | None]] = []
        cubes: list[torch.Tensor] = []
        rels = uniq.tolist()
        # each relation's |W| W (its N3 value here, its N3 gradient in fast_query_grads), one row each
        absw = work_buffer(work, "rescal_absw", (R + rel_inv.shape[0], d * d), ent) if w > 0 else None
        lo = 0
        for j, (r, n) in enumerate(zip(rels, counts.tolist())):
            W = (rel[r] if r < R else rel_inv[r - R]).view(d, d)
            torch.mm(ee_s[lo:lo + n], W, out=q_s[lo:lo + n])
            aw = None
            if absw is not None:
                flat, aw = W.view(-1), absw[j]
                cubes.append(torch.dot(torch.abs(flat, out=aw).mul_(flat), flat))  # sum |W|^3
            groups.append((r, lo, lo + n, W, aw))
            lo += n
        q = torch.empty_like(q_s).index_copy_(0, order, q_s)
        n3v = xe = coef = None
        if w > 0:
            xe = torch.cat([ee, ent.index_select(0, tail)]) if tail is not None else ee
            coef = xe.abs()
            n3v = (xe * xe * coef).sum() + torch.dot(torch.stack(cubes), counts.to(ee.dtype))
        return q, n3v, (e, tail, ee_s, order, groups, xe, coef, R, rel_inv.shape[0], work)

    def fast_query_grads(self, d_ent: torch.Tensor, dq: torch.Tensor, saved: Any,
                         pen: float | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """See :meth:`Model.fast_query_grads`: per relation ``dQ_r W_r^T`` (query entities) and
        ``H_r^T dQ_r`` plus N3's ``count * pen * W |W|`` (its matrix, written in place), then
        N3's ``pen * x |x|`` for the entity rows."""
        e, tail, ee_s, order, groups, xe, coef, R, R_inv, work = saved
        d = self.dim
        dq_s = dq.index_select(0, order)
        dh_s = torch.empty_like(dq_s)
        d_rel = work_buffer(work, "rescal_d_rel", (R + R_inv, d * d), dq)
        if len(groups) < R + R_inv:  # the rows no query used: a zero gradient
            unused = sorted(set(range(R + R_inv)) - {g[0] for g in groups})
            d_rel.index_fill_(0, torch.tensor(unused, dtype=torch.long), 0.0)
        scale = float(pen)
        for r, lo, hi, W, aw in groups:
            torch.mm(dq_s[lo:hi], W.t(), out=dh_s[lo:hi])
            dW = d_rel[r]
            torch.mm(ee_s[lo:hi].t(), dq_s[lo:hi], out=dW.view(d, d))
            if xe is not None:
                assert aw is not None  # N3 on: its |W| W was kept
                dW.add_(aw, alpha=(hi - lo) * scale)
        d_ent.index_add_(0, e.index_select(0, order), dh_s)
        if xe is not None:
            idx = torch.cat([e, tail]) if tail is not None else e
            d_ent.index_add_(0, idx, torch.mul(xe, coef).mul_(pen))
        return d_rel[:R], d_rel[R:]
