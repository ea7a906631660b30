"""ComplEx (Trouillon et al., ICML 2016): every float in a complex block, ``Re(<h, r, conj(t)>)``.

ANALOGY with no real block; ``dim`` floats hold ``dim // 2`` complex numbers (an odd ``dim``
leaves one real float, a DistMult coordinate).
"""

from __future__ import annotations

from bt_robot.kge.models import register
from bt_robot.kge.models.block import BlockBilinear


@register
class ComplEx(BlockBilinear):
    """ComplEx scores over growable tables."""

    name = "complex"
    summary = "ComplEx (Trouillon et al. 2016): all complex blocks, Re(<h, r, conj(t)>)"

    @classmethod
    def split(cls, dim: int) -> tuple[int, int]:
        """Every pair of floats a complex number."""
        return dim % 2, dim // 2
