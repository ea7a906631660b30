"""RESCAL (Nickel, Tresp, Kriegel, ICML 2011): a full ``dim x dim`` matrix per relation, ``h^T W_r t``.

The full bilinear family, of which the block-diagonal models are restrictions.  Its
relations cost ``dim^2`` floats each, which a graph with few relations (THOR_U: 15) affords;
trained with 1-N / KvsAll cross-entropy it was the strongest of the classic models on
FB15K-237 in Ruffinelli, Broscheit, Gemulla, "You CAN Teach an Old Dog New Tricks! On
Training Knowledge Graph Embeddings" (ICLR 2020, Table 2), a dense graph with few relations
per entity pair.  No hand-written gradient: trained by autograd.  Its weight regulariser
measures entity rows and relation matrices alike, ``sum |x|^3`` per float.
"""

from __future__ import annotations

import torch

from bt_robot.kge.models import register
from bt_robot.kge.models.base import Model


@register
class Rescal(Model):
    """RESCAL scores over growable tables (relation rows are flattened ``dim x dim`` matrices)."""

    name = "rescal"
    summary = "RESCAL (Nickel et al. 2011): a full dim x dim matrix per relation, h^T W_r t"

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

    def penalty_rows(self, ee: torch.Tensor, rr: torch.Tensor, tail: torch.Tensor | None) -> list[torch.Tensor]:
        """Entity rows together, relation matrices apart (their rows are wider)."""
        return [torch.cat([ee] + ([tail] if tail is not None else []), 0), rr]
