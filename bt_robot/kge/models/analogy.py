"""ANALOGY (Liu, Wu, Yang, ICML 2017): half the floats real blocks, half complex ones.

For ``dim`` floats, ``dim // 4`` complex blocks take ``dim // 2`` floats and the rest is real,
so any size works.  With ``dim % 4 == 0`` a row is four equal blocks ``[b1 | b2 | b3 | b4]``
and the score is ``<h1,r1,t1> + <h2,r2,t2> + <h3,r3,t3> + <h3,r4,t4> + <h4,r3,t4> - <h4,r4,t3>``
(ANALOGY written as an AutoSF block function).  The library's default model.
"""

from __future__ import annotations

from bt_robot.kge.models import register
from bt_robot.kge.models.block import BlockBilinear


def split_dim(dim: int) -> tuple[int, int]:
    """(n_real, n_complex) for ``dim`` floats: ``n_real + 2 * n_complex == dim``."""
    if dim < 1:
        raise ValueError("dim must be at least 1")
    n_c = dim // 4
    return dim - 2 * n_c, n_c


@register
class Analogy(BlockBilinear):
    """ANALOGY scores over growable entity and relation tables."""

    name = "analogy"
    summary = "ANALOGY (Liu et al. 2017): block-diagonal, half real (DistMult) and half complex (ComplEx) blocks"

    @classmethod
    def split(cls, dim: int) -> tuple[int, int]:
        """Half the floats in complex blocks, the rest real."""
        return split_dim(dim)
