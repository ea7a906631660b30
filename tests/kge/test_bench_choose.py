"""bench/bench_kge_tuned.py's rules for choosing a study's setting on validation (``--choose``)."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

from bench_kge_tuned import batches, choose, n_train_queries, rr_se  # noqa: E402


def _fit(number: int, mrr: float, se: float, epochs: int, batch_size: int) -> dict[str, Any]:
    return {"number": number, "valid_mrr": mrr, "valid_se": se, "epochs": epochs,
            "params": {"batch_size": batch_size}}


FITS = [
    _fit(0, 0.650, 0.02, 8, 64),     # cheap (8 x 13 = 104 batches) but below the floor 0.702 - 0.018
    _fit(1, 0.700, 0.02, 27, 128),   # 27 x 7 = 189
    _fit(2, 0.702, 0.018, 20, 64),   # the highest valid MRR: 20 x 13 = 260 batches
    _fit(3, 0.690, 0.02, 19, 128),   # 19 x 7 = 133: the fewest within one standard error
    _fit(4, 0.684, 0.02, 36, 256),   # at the floor (0.702 - 0.018, as rounded): 36 x 4 = 144
]


def test_best_rule_takes_the_highest_valid_mrr_and_the_first_of_equal_ones() -> None:
    got = choose(FITS, "best", 784)
    assert got["number"] == 2 and got["best_number"] == 2 and got["floor"] == 0.702
    tied = FITS + [_fit(5, 0.702, 0.01, 5, 256)]
    assert choose(tied, "best", 784)["number"] == 2


def test_one_se_rule_takes_the_fewest_batches_within_one_standard_error() -> None:
    got = choose(FITS, "1se", 784)
    assert got["number"] == 3 and got["best_number"] == 2
    assert got["floor"] == pytest.approx(0.702 - 0.018)
    # a smaller standard error leaves trial 3 out: then trial 1 (189 batches) is the cheapest within
    narrow = [dict(f, valid_se=0.005) if f["number"] == 2 else f for f in FITS]
    assert choose(narrow, "1se", 784)["number"] == 1
    # equal batches: the higher valid MRR, then the earlier trial
    same = [_fit(0, 0.70, 0.05, 10, 128), _fit(1, 0.71, 0.05, 10, 128), _fit(2, 0.71, 0.05, 10, 128)]
    assert choose(same, "1se", 784)["number"] == 1


def test_batches_and_queries_and_standard_error() -> None:
    assert batches(20, 64, 784) == 20 * 13 and batches(19, 128, 784) == 19 * 7 and batches(3, 256, 768) == 9
    train = [("a", "r", "b"), ("a", "r", "c"), ("b", "s", "c"), ("d", "r", "b")]
    # (h, r): (a, r), (b, s), (d, r); (t, r^-1): (b, r), (c, r), (c, s)
    assert n_train_queries(train) == 6
    ranks = np.array([1.0, 2.0, 4.0, 1.0])
    rr = np.array([1.0, 0.5, 0.25, 1.0])
    sd = math.sqrt(((rr - rr.mean()) ** 2).sum() / 3)
    assert rr_se(ranks) == pytest.approx(sd / 2.0)
