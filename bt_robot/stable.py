"""Stable shares: a number in [0, 1) that a hash of a key decides, the same in every run and process.

The prior's share (``robot.prior_subset``) and the home exam (``exam.build_exam``) are drawn by it.
"""

from __future__ import annotations

import hashlib


def stable_fraction(key: str) -> float:
    """A number in [0, 1) that a hash of ``key`` decides: the same in every run and process."""
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:4], "big") / 2**32
