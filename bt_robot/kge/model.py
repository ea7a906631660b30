"""ANALOGY (Liu, Wu, Yang, ICML 2017) in torch, with embedding tables that grow.

A relation is a block-diagonal matrix of 1x1 real blocks and 2x2 blocks of the form
``[[a, -b], [b, a]]`` (a complex number); an entity is a vector of the same size.  The score
``h^T B_r t`` is therefore the DistMult product on the real part plus the ComplEx product
``Re(<h, r, conj(t)>)`` on the complex part.  For ``dim`` floats, ``dim // 4`` complex blocks
take ``dim // 2`` floats (ANALOGY's half/half split) and the rest is real, so any size works.

Layout of an entity or relation row: ``[real (n_real) | complex re (n_c) | complex im (n_c)]``.
With ``dim % 4 == 0`` these are the four equal blocks ``[b1 | b2 | b3 | b4]`` in which the
score is ``<h1,r1,t1> + <h2,r2,t2> + <h3,r3,t3> + <h3,r4,t4> + <h4,r3,t4> - <h4,r4,t3>``
(ANALOGY written as an AutoSF block function).

With ``reciprocal=True`` each relation also has an inverse row, used to answer ``(?, r, t)``
as ``(t, r^-1, ?)`` (Lacroix et al. 2018); the score function itself is unchanged.
"""

from __future__ import annotations

import torch
from torch import nn


def split_dim(dim: int) -> tuple[int, int]:
    """(n_real, n_complex) for ``dim`` floats: ``n_real + 2 * n_complex == dim``."""
    if dim < 1:
        raise ValueError("dim must be at least 1")
    n_c = dim // 4
    return dim - 2 * n_c, n_c


class Analogy(nn.Module):
    """ANALOGY scores over growable entity and relation tables."""

    _keep: torch.Tensor
    _swap: torch.Tensor
    _cross: torch.Tensor
    _sign: torch.Tensor

    def __init__(self, n_entities: int, n_relations: int, dim: int, reciprocal: bool = True,
                 init_scale: float = 0.1, generator: torch.Generator | None = None) -> None:
        super().__init__()
        self.dim = dim
        self.reciprocal = reciprocal
        self.init_scale = init_scale
        self.n_real, self.n_c = split_dim(dim)
        a, c = self.n_real, self.n_c
        # q = h * r[:, keep] + h[:, swap] * (r[:, cross] * sign): the block product in 5 tensor ops
        real, re, im = list(range(a)), list(range(a, a + c)), list(range(a + c, dim))
        self.register_buffer("_keep", torch.tensor(real + re + re), persistent=False)
        self.register_buffer("_swap", torch.tensor(real + im + re), persistent=False)
        self.register_buffer("_cross", torch.tensor(real + im + im), persistent=False)
        self.register_buffer("_sign", torch.tensor([0.0] * a + [-1.0] * c + [1.0] * c), persistent=False)
        self.ent = nn.Parameter(self._init(n_entities, generator))
        self.rel = nn.Parameter(self._init(n_relations, generator))
        self.rel_inv = nn.Parameter(self._init(n_relations if reciprocal else 0, generator))

    def _init(self, n: int, generator: torch.Generator | None) -> torch.Tensor:
        return torch.randn(n, self.dim, generator=generator) * self.init_scale

    @property
    def n_entities(self) -> int:
        """Rows of the entity table."""
        return self.ent.shape[0]

    @property
    def n_relations(self) -> int:
        """Rows of the (forward) relation table."""
        return self.rel.shape[0]

    # -- the score -----------------------------------------------------------------
    def _parts(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        a, c = self.n_real, self.n_c
        return x[..., :a], x[..., a:a + c], x[..., a + c:]

    def tail_query(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """q with ``score(h, r, t) = q . t`` for every t:
        ``[h_re * r_re, ha * ra - hb * rb, ha * rb + hb * ra]`` for real / complex re / im parts."""
        return h * r.index_select(-1, self._keep) + h.index_select(-1, self._swap) * (
            r.index_select(-1, self._cross) * self._sign)

    def tail_query_nograd(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """:meth:`tail_query` without autograd, written into one output (5 kernels, no gathers)."""
        hr, ha, hb = self._parts(h)
        rr, ra, rb = self._parts(r)
        q = torch.empty(torch.broadcast_shapes(h.shape, r.shape), dtype=h.dtype, device=h.device)
        qr, qa, qb = self._parts(q)
        torch.mul(hr, rr, out=qr)
        torch.mul(ha, ra, out=qa).addcmul_(hb, rb, value=-1.0)
        torch.mul(ha, rb, out=qb).addcmul_(hb, ra)
        return q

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
        o_r.addcmul_(rr, tr)
        o_a.addcmul_(ra, ta).addcmul_(rb, tb)
        o_b.addcmul_(ra, tb).addcmul_(rb, ta, value=-1.0)
        return out

    def score_hrt(self, h: torch.Tensor, r: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """Scores of id triples (forward relations): ``h^T B_r t``."""
        return (self.tail_query(self.ent[h], self.rel[r]) * self.ent[t]).sum(-1)

    def score_tails(self, h: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores of (h, r, every entity)."""
        e = self.ent if ent is None else ent
        return self.tail_query(e[h], self.rel[r]) @ e.T

    def score_heads(self, t: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores for (every entity, r, t): via r^-1 when reciprocal."""
        e = self.ent if ent is None else ent
        if self.reciprocal:
            return self.tail_query(e[t], self.rel_inv[r]) @ e.T
        return self.head_query(e[t], self.rel[r]) @ e.T

    def all_relations(self) -> torch.Tensor:
        """Forward rows then inverse rows: query index ``r + n_relations`` is ``r^-1``."""
        return torch.cat([self.rel, self.rel_inv], 0) if self.reciprocal else self.rel

    # -- growth ----------------------------------------------------------------------
    def grow(self, n_entities: int, n_relations: int, generator: torch.Generator | None = None) -> dict[str, int]:
        """Append rows up to the given sizes; earlier rows are copied bit for bit.

        Returns the old row counts by parameter name (for moving optimiser state).
        """
        old = {"ent": self.n_entities, "rel": self.n_relations, "rel_inv": self.rel_inv.shape[0]}
        want = {"ent": n_entities, "rel": n_relations, "rel_inv": n_relations if self.reciprocal else 0}
        for name, n in want.items():
            p: nn.Parameter = getattr(self, name)
            if n > p.shape[0]:
                extra = self._init(n - p.shape[0], generator)
                setattr(self, name, nn.Parameter(torch.cat([p.data, extra], 0)))
        return old


def n3_parts(model: Analogy, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(N3 of the rows ``x``, ``coef``) with d N3 / dx = 3 x * coef: d|x|^3/dx = 3 x |x| (real
    blocks), d(|z|^2 + 1e-12)^1.5/dx = 3 x sqrt(|z|^2 + 1e-12) (both parts of a complex one)."""
    a, c = model.n_real, model.n_c
    sq = x * x
    coef = x[:, :a].abs()
    value = (sq[:, :a] * coef).sum()
    if c:
        m2 = sq[:, a:a + c] + sq[:, a + c:] + 1e-12
        sm = m2.sqrt()
        value = value + (m2 * sm).sum()
        coef = torch.cat([coef, sm, sm], 1)
    return value, coef


def n3(model: Analogy, *xs: torch.Tensor) -> torch.Tensor:
    """Nuclear 3-norm (Lacroix et al. 2018): |x|^3 on real blocks, modulus^3 on complex ones."""
    total = xs[0].new_zeros(())
    for x in xs:
        total = total + n3_parts(model, x)[0]
    return total
