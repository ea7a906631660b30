"""unique_rows / unique_rows_counted: np.unique(axis=0)'s rows, order, first indices and counts, faster."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from bt_robot.kge.triples import unique_rows, unique_rows_counted


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 40).flatmap(lambda n: arrays(np.int64, (n, 3), elements=st.integers(0, 6))))
def test_the_same_as_numpys_unique_over_rows(a: np.ndarray) -> None:
    want = np.unique(a, axis=0, return_index=True, return_counts=True)
    got = unique_rows_counted(a)
    for w, g in zip(want, got):
        assert w.dtype == g.dtype and np.array_equal(w, g)
    assert np.array_equal(unique_rows(a), want[0])


def test_input_outside_the_key_falls_back_to_numpy() -> None:
    neg = np.array([[1, -2], [0, 5], [1, -2]])
    big = np.array([[2 ** 40, 2 ** 40, 1], [0, 0, 0]], dtype=np.int64)  # keys past int64
    for a in (neg, big, np.zeros((0, 3), dtype=np.int64)):
        want = np.unique(a, axis=0, return_index=True, return_counts=True)
        assert all(np.array_equal(w, g) for w, g in zip(want, unique_rows_counted(a)))
