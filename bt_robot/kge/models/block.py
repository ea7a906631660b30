"""Block-diagonal bilinear models: ANALOGY and its special cases ComplEx and DistMult.

A relation is a block-diagonal matrix of 1x1 real blocks and 2x2 blocks of the form
``[[a, -b], [b, a]]`` (a complex number); an entity is a vector of the same size.  The score
``h^T B_r t`` is the DistMult product on the real part plus the ComplEx product
``Re(<h, r, conj(t)>)`` on the complex part.  A model chooses the split (:meth:`split`):
ANALOGY half and half, ComplEx all complex, DistMult all real.

Layout of an entity or relation row: ``[real (n_real) | complex re (n_c) | complex im (n_c)]``.
These models have :mod:`bt_robot.kge.fast`'s hand-written gradient, for any split.  On a
THOR_U-sized batch (128 queries, 200 floats, 209 entities) that step is bound by per-kernel
overhead more than by arithmetic, so its tensors live in a :class:`_Plan` made once per batch
shape: every buffer and every view of the block layout is made there, a batch only runs
kernels into them (the same kernels on the same floats as the plain expressions:
``bench/bench_kge_fingerprint.py`` finds every configuration bit for bit the same).
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from bt_robot.kge.models.base import Model, Work


class BlockBilinear(Model):
    """A block-diagonal bilinear score over growable tables; subclasses choose :meth:`split`."""

    has_fast_path: ClassVar[bool] = True
    _keep: torch.Tensor
    _swap: torch.Tensor
    _cross: torch.Tensor
    _sign: torch.Tensor

    @classmethod
    def split(cls, dim: int) -> tuple[int, int]:
        """(n_real, n_complex) for ``dim`` floats: ``n_real + 2 * n_complex == dim``."""
        raise NotImplementedError

    def setup(self) -> None:
        """The block layout's index buffers."""
        dim = self.dim
        self.n_real, self.n_c = self.split(dim)
        a, c = self.n_real, self.n_c
        # q = h * r[:, keep] + h[:, swap] * (r[:, cross] * sign): the block product in 5 tensor ops
        real, re, im = list(range(a)), list(range(a, a + c)), list(range(a + c, dim))
        self.register_buffer("_keep", torch.tensor(real + re + re), persistent=False)
        self.register_buffer("_swap", torch.tensor(real + im + re), persistent=False)
        self.register_buffer("_cross", torch.tensor(real + im + im), persistent=False)
        self.register_buffer("_sign", torch.tensor([0.0] * a + [-1.0] * c + [1.0] * c), persistent=False)
        self._sizes = [a, c, c]

    def _parts(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """Views of the real, complex re and complex im floats (one call: the fast path is
        bound by per-operator overhead on THOR_U-sized batches)."""
        return x.split_with_sizes(self._sizes, -1)

    def tail_query(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """``[h_re * r_re, ha * ra - hb * rb, ha * rb + hb * ra]`` for real / complex re / im parts."""
        return h * r.index_select(-1, self._keep) + h.index_select(-1, self._swap) * (
            r.index_select(-1, self._cross) * self._sign)

    def tail_query_nograd(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """:meth:`tail_query` without autograd, written into one output (5 kernels, no gathers;
        a part without floats is skipped)."""
        hr, ha, hb = self._parts(h)
        rr, ra, rb = self._parts(r)
        shape = h.shape if h.shape == r.shape else torch.broadcast_shapes(h.shape, r.shape)
        q = torch.empty(shape, dtype=h.dtype, device=h.device)
        qr, qa, qb = self._parts(q)
        if self.n_real:
            torch.mul(hr, rr, out=qr)
        if self.n_c:
            torch.mul(ha, ra, out=qa).addcmul_(hb, rb, value=-1.0)
            torch.mul(ha, rb, out=qb).addcmul_(hb, ra)
        return q

    def rank_queries(self, anchor: torch.Tensor, r: torch.Tensor, heads: bool) -> torch.Tensor:
        """See :meth:`Model.rank_queries`: :meth:`tail_query`'s floats (reciprocal, or the tail
        side) from 4-7 products and sums of the parts rather than its gathers of whole rows:
        ``h_re * r_re`` (``+ h_re * (r_re * 0)`` there: an exact zero), ``ha * ra - hb * rb``
        (``ha * ra + hb * (rb * -1)`` there: the same, as negation is exact) and ``hb * ra + ha *
        rb`` (addition commutes), each product and sum rounded once as there (no fused
        multiply-add, which rounds once for both and gives other floats)."""
        if heads and not self.reciprocal:
            return super().rank_queries(anchor, r, heads)
        with torch.no_grad():
            h = self.ent.index_select(0, anchor)
            rows = (self.rel_inv if heads else self.rel).index_select(0, r)
            hr, ha, hb = self._parts(h)
            rr, ra, rb = self._parts(rows)
            q = torch.empty_like(h)
            qr, qa, qb = self._parts(q)
            if self.n_real:
                torch.mul(hr, rr, out=qr)
            if self.n_c:
                torch.mul(ha, ra, out=qa).sub_(hb * rb)
                torch.mul(hb, ra, out=qb).add_(ha * rb)
            return q

    def fast_queries(self, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                     rq: torch.Tensor, tail: torch.Tensor | None, w: float,
                     work: Work | None = None) -> tuple[torch.Tensor, torch.Tensor | None, Any]:
        """See :meth:`Model.fast_queries`: the query rows gathered from ``cat([rel, rel_inv])``,
        the block product, and N3 over ``cat([query entities, tails, query relations])``.

        Every tensor is written into the buffers of a :class:`_Plan` (kept in ``work`` per batch
        shape, so a training's batches reuse them and their views): the same kernels on the same
        floats as the plain expressions, with no allocation and no view made per batch."""
        B, R = e.shape[0], rel.shape[0]
        key = ("block", B, R + rel_inv.shape[0], tail is not None, w > 0)
        plan = work.get(key) if work is not None else None
        if plan is None:
            plan = _Plan(self, B, R, rel_inv.shape[0], tail is not None, w > 0, ent.dtype)
            if work is not None:
                work[key] = plan
        torch.cat([rel, rel_inv], 0, out=plan.rel_all)
        torch.index_select(ent, 0, e, out=plan.ee)
        torch.index_select(plan.rel_all, 0, rq, out=plan.rr)
        if plan.tl is not None:
            torch.index_select(ent, 0, tail, out=plan.tl)  # type: ignore[arg-type]
        plan.ee2.copy_(plan.ee)  # the partner rows of the gradients' block products: [rr; ee]
        (hr, ha, hb), (rr, ra, rb), (qr, qa, qb) = plan.h_parts, plan.r_parts, plan.q_parts
        if self.n_real:
            torch.mul(hr, rr, out=qr)
        if self.n_c:
            torch.mul(ha, ra, out=qa).addcmul_(hb, rb, value=-1.0)
            torch.mul(ha, rb, out=qb).addcmul_(hb, ra)
        n3v = plan.n3() if w > 0 else None
        return plan.q, n3v, (e, rq, tail, plan)

    def fast_dq_out(self, saved: Any) -> torch.Tensor | None:
        """See :meth:`Model.fast_dq_out`: the plan's query-gradient buffer (its views are made once)."""
        return saved[3].dq

    def fast_query_grads(self, d_ent: torch.Tensor, dq: torch.Tensor, saved: Any,
                         pen: float | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """See :meth:`Model.fast_query_grads`: N3's ``3 x coef`` per row, then the block
        product's transposes added into the rows' gradients, then those into the tables.

        ``tail_query(h, r)`` is linear in h and in r; its transposes are ``head_query(dq, r)``
        (the query entities' gradient) and ``head_query(dq, h)`` (the query relations'), each
        5 multiply-adds: the two are one set of 5 on the stacked ``[entity rows; relation
        rows]`` with partners ``[rr; ee]`` and ``dq`` broadcast over the pair."""
        e, rq, tail, plan = saved
        rows = plan.rows
        if plan.has_n3:
            rows.mul_(plan.x).mul_(pen)  # the N3 gradient of each row of x (in coef's memory)
        else:
            rows.zero_()
        out, partner = plan.out_parts, plan.partner_parts
        t = plan.dq_parts if dq is plan.dq else self._parts(dq)
        if self.n_real:
            out[0].addcmul_(partner[0], t[0])
        if self.n_c:
            out[1].addcmul_(partner[1], t[1]).addcmul_(partner[2], t[2])
            out[2].addcmul_(partner[1], t[2]).addcmul_(partner[2], t[1], value=-1.0)
        d_ent.index_add_(0, torch.cat([e, tail]) if plan.has_n3 and tail is not None else e, plan.rows_ent)
        d_rel = plan.d_rel
        d_rel.zero_()
        d_rel.index_add_(0, rq, plan.rows_rel)
        return plan.d_rel_fwd, plan.d_rel_inv

    def head_query(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """p with ``score(h, r, t) = h . p`` for every h."""
        tr, ta, tb = self._parts(t)
        rr, ra, rb = self._parts(r)
        return torch.cat([rr * tr, ra * ta + rb * tb, ra * tb - rb * ta], dim=-1)

    def n3_parts(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(N3 of the rows ``x``, ``coef``) with d N3 / dx = 3 x * coef: d|x|^3/dx = 3 x |x| (real
        blocks), d(|z|^2 + 1e-12)^1.5/dx = 3 x sqrt(|z|^2 + 1e-12) (both parts of a complex one).
        A part without floats is skipped (its sum is an exact 0: the same value)."""
        a, c = self.n_real, self.n_c
        sq = x * x
        x_r, _, _ = self._parts(x)
        s_r, s_a, s_b = self._parts(sq)
        value = coef = None
        if a:
            coef = x_r.abs()
            value = (s_r * coef).sum()
        if c:
            m2 = s_a + s_b + 1e-12
            sm = m2.sqrt()
            cube = (m2 * sm).sum()
            value = cube if value is None else value + cube
            coef = torch.cat([sm, sm] if coef is None else [coef, sm, sm], 1)
        assert value is not None and coef is not None  # dim >= 1
        return value, coef

    def n3(self, *xs: torch.Tensor) -> torch.Tensor:
        """Nuclear 3-norm (Lacroix et al. 2018): |x|^3 on real blocks, modulus^3 on complex ones."""
        total = xs[0].new_zeros(())
        for x in xs:
            total = total + self.n3_parts(x)[0]
        return total


class _Plan:
    """The buffers of :meth:`BlockBilinear.fast_queries` / ``fast_query_grads`` for one batch
    shape, and their views, made once: ``X`` holds the gathered rows ``[ee; tails; rr; ee]``
    (N3 reads ``x = [ee; tails; rr]``, the gradients' block products read ``[rr; ee]`` as
    partners of the stacked ``[entity rows; relation rows]``)."""

    def __init__(self, m: BlockBilinear, B: int, R: int, R_inv: int, tail: bool, n3: bool, dtype: torch.dtype) -> None:
        D, a, c = m.dim, m.n_real, m.n_c
        n_e = 2 * B if tail else B  # entity rows N3 measures: the query entities, then the tails
        X = torch.empty(n_e + 2 * B, D, dtype=dtype)
        self.has_n3 = n3
        self.ee, self.rr, self.ee2 = X[:B], X[n_e:n_e + B], X[n_e + B:]
        self.tl = X[B:n_e] if tail else None
        self.x = X[:n_e + B]
        self.h_parts, self.r_parts = m._parts(self.ee), m._parts(self.rr)
        self.q = torch.empty(B, D, dtype=dtype)
        self.q_parts = m._parts(self.q)
        self.dq = torch.empty(B, D, dtype=dtype)
        self.dq_parts = m._parts(self.dq)
        self.rel_all = torch.empty(R + R_inv, D, dtype=dtype)
        self.d_rel = torch.empty(R + R_inv, D, dtype=dtype)
        self.d_rel_fwd, self.d_rel_inv = self.d_rel[:R], self.d_rel[R:]
        nx = n_e + B
        if n3:  # the gradient rows are written in the memory of N3's coef, [|x_r| | sm | sm]
            self.rows = torch.empty(nx, D, dtype=dtype)
            rows_e = n_e  # the gradient rows of entities: the query entities (and tails)
            self.sq = torch.empty(nx, D, dtype=dtype)
            self.x_r = m._parts(self.x)[0]
            self.sq_parts, self.coef_parts = m._parts(self.sq), m._parts(self.rows)
            self.t_r = torch.empty(nx, a, dtype=dtype)
            self.m2 = torch.empty(nx, c, dtype=dtype)
            self.sm = torch.empty(nx, c, dtype=dtype)  # sqrt(m2): contiguous (see n3)
            self.t_c = torch.empty(nx, c, dtype=dtype)
            stacked = self.rows.view(3, B, D)[0::2] if tail else self.rows.view(2, B, D)
        else:
            self.rows = torch.empty(2 * B, D, dtype=dtype)
            rows_e = B
            stacked = self.rows.view(2, B, D)
        self.rows_ent, self.rows_rel = self.rows[:rows_e], self.rows[rows_e:]
        self.out_parts = m._parts(stacked)
        self.partner_parts = m._parts(X[n_e:].view(2, B, D))
        self.a, self.c = a, c

    def n3(self) -> torch.Tensor:
        """:meth:`BlockBilinear.n3_parts` of ``x`` into the buffers: the value; coef in ``rows``."""
        torch.mul(self.x, self.x, out=self.sq)
        s_r, s_a, s_b = self.sq_parts
        c_r, c_a, c_b = self.coef_parts
        value = None
        if self.a:
            torch.abs(self.x_r, out=c_r)
            value = torch.mul(s_r, c_r, out=self.t_r).sum()
        if self.c:
            torch.add(s_a, s_b, out=self.m2).add_(1e-12)
            # into a contiguous buffer, then copied to both halves of coef: torch's sqrt writing
            # a column slice ran 1.6x slower (THOR_U, ComplEx at batch 128: 19 against 12 us)
            sm = torch.sqrt(self.m2, out=self.sm)
            c_a.copy_(sm)
            c_b.copy_(sm)
            cube = torch.mul(self.m2, sm, out=self.t_c).sum()
            value = cube if value is None else value + cube
        assert value is not None  # dim >= 1
        return value
