"""Block-diagonal bilinear models: ANALOGY and its special cases ComplEx and DistMult.

A relation is a block-diagonal matrix of 1x1 real blocks and 2x2 blocks of the form
``[[a, -b], [b, a]]`` (a complex number); an entity is a vector of the same size.  The score
``h^T B_r t`` is the DistMult product on the real part plus the ComplEx product
``Re(<h, r, conj(t)>)`` on the complex part.  A model chooses the split (:meth:`split`):
ANALOGY half and half, ComplEx all complex, DistMult all real.

Layout of an entity or relation row: ``[real (n_real) | complex re (n_c) | complex im (n_c)]``.
These models have :mod:`bt_robot.kge.fast`'s hand-written gradient, for any split.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from bt_robot.kge.models.base import Model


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

    def fast_queries(self, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                     rq: torch.Tensor, tail: torch.Tensor | None, w: float) -> tuple[torch.Tensor, torch.Tensor | None, Any]:
        """See :meth:`Model.fast_queries`: the query rows gathered from ``cat([rel, rel_inv])``,
        the block product, and N3 over ``cat([query entities, tails, query relations])``."""
        rel_all = torch.cat([rel, rel_inv], 0)
        ee, rr = ent.index_select(0, e), rel_all.index_select(0, rq)
        q = self.tail_query_nograd(ee, rr)
        n3v = x = coef = None
        if w > 0:
            x = torch.cat([ee, ent.index_select(0, tail), rr] if tail is not None else [ee, rr], 0)
            n3v, coef = self.n3_parts(x)
        return q, n3v, (e, rq, tail, ee, rr, x, coef, rel.shape[0], rel_inv.shape[0])

    def fast_query_grads(self, d_ent: torch.Tensor, dq: torch.Tensor, saved: Any,
                         pen: float | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """See :meth:`Model.fast_query_grads`: the block product's transposes (:meth:`add_head_query_`)
        and N3's ``3 x coef`` per row, added into the rows' gradients, then into the tables."""
        e, rq, tail, ee, rr, x, coef, R, R_inv = saved
        B = e.shape[0]
        idx = e
        if x is not None:
            rows = coef.mul_(x).mul_(pen)  # the N3 gradient of each row of x (in coef's memory: read once)
            if tail is not None:
                idx = torch.cat([e, tail])
        else:
            rows = ee.new_zeros(2 * B, ee.shape[1])
        n_e = rows.shape[0] - B
        self.add_head_query_(rows[:B], dq, rr)  # + d/d(query entity rows)
        self.add_head_query_(rows[n_e:], dq, ee)  # + d/d(query relation rows)
        d_ent.index_add_(0, idx, rows[:n_e])
        d_rel = ee.new_zeros(R + R_inv, ee.shape[1])
        d_rel.index_add_(0, rq, rows[n_e:])
        return d_rel[:R], d_rel[R:]

    def head_query(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """p with ``score(h, r, t) = h . p`` for every h."""
        tr, ta, tb = self._parts(t)
        rr, ra, rb = self._parts(r)
        return torch.cat([rr * tr, ra * ta + rb * tb, ra * tb - rb * ta], dim=-1)

    def add_head_query_(self, out: torch.Tensor, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """``out += head_query(t, r)`` in place, without autograd (5 fused multiply-adds).

        ``tail_query(h, r)`` is linear in h and in r; its transposes are ``head_query(dq, r)``
        and ``head_query(dq, h)``, so this also accumulates the gradients of a query vector."""
        tr, ta, tb = self._parts(t)
        rr, ra, rb = self._parts(r)
        o_r, o_a, o_b = self._parts(out)
        if self.n_real:
            o_r.addcmul_(rr, tr)
        if self.n_c:
            o_a.addcmul_(ra, ta).addcmul_(rb, tb)
            o_b.addcmul_(ra, tb).addcmul_(rb, ta, value=-1.0)
        return out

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
