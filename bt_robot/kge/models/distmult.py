"""DistMult (Yang et al., ICLR 2015): a diagonal relation, ``<h, r, t>`` (symmetric in h and t).

ANALOGY with only real blocks.
"""

from __future__ import annotations

from bt_robot.kge.models import register
from bt_robot.kge.models.block import BlockBilinear


@register
class DistMult(BlockBilinear):
    """DistMult scores over growable tables."""

    name = "distmult"
    summary = "DistMult (Yang et al. 2015): diagonal relations, <h, r, t>"

    @classmethod
    def split(cls, dim: int) -> tuple[int, int]:
        """Every float real."""
        return dim, 0
