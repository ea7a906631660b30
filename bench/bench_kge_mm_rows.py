"""Does a row of a float32 product ``A @ B.T`` depend on how many rows ``A`` has?  (MKL, one thread.)

``ValidRanker`` scores a side's distinct validation queries once (fewer rows than the triples)
and takes it that each row comes out with the same floats as in the product of all the triples'
rows.  For B of each size below (columns x inner floats) and a random A of 520 rows, every product
of A's rows ``start:start + m`` (m in :data:`ROWS`, start 0, 1 or 7) is compared bit for bit with
those rows of the whole product.  Printed: per (columns, inner) the row counts m whose rows differ.

    .venv/bin/python bench/bench_kge_mm_rows.py
"""

from __future__ import annotations

import sys

import torch

ROWS = list(range(1, 70)) + [96, 101, 102, 128, 149, 150, 192, 255, 256, 257, 384, 511, 512]


def main() -> int:
    torch.set_num_threads(1)
    g = torch.Generator().manual_seed(0)
    print(f"torch {torch.__version__}, {torch.backends.mkl.is_available() and 'MKL' or 'no MKL'}, one thread; "
          f"row counts tried: 1-69 and {ROWS[69:]}, at starts 0, 1 and 7")
    tried = differ = 0
    for n in (209, 50, 120, 300, 517, 1000):
        for k in (200, 100, 64, 400):
            a, b = torch.randn(520, k, generator=g) * 0.3, torch.randn(n, k, generator=g) * 0.3
            whole = a @ b.T
            bad = sorted({m for m in ROWS for start in (0, 1, 7)
                          if not torch.equal(a[start:start + m] @ b.T, whole[start:start + m])})
            tried += 3 * len(ROWS)
            differ += sum(3 for _ in bad)
            print(f"  B {n} x {k}: rows differ at m = {bad if bad else 'none'}")
    print(f"{tried} products compared, {differ} differ")
    return 0


if __name__ == "__main__":
    sys.exit(main())
