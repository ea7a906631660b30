"""The fast path's three float32 products at THOR_U's shapes: their speed, and whether another layout gives the same floats.

A KvsAll batch of B queries (200 floats per entity, THOR_U's 209 entities) runs three products:
the scores ``q @ ent.T`` (B x 200 by 200 x 209), the queries' gradient ``ds @ ent`` and the entity
table's ``ds.T @ q``.  Each is timed as the fast path calls it (``out=`` a kept buffer) and in
other layouts of the same product (a contiguous transposed operand, the transposed product
transposed back), each compared bit for bit with the first (``torch.equal``).  Printed per shape:
microseconds a call (the fastest of 7 rounds of ``--calls`` calls) and GFLOP/s (2 B 200 209 a call).

    .venv/bin/python bench/bench_kge_mm_layouts.py [--threads 1] [--batches 16,64,128,256]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import torch

D, N = 200, 209


def best_us(f: Callable[[], object], calls: int) -> float:
    """The fastest of 7 rounds of ``calls`` calls, microseconds a call."""
    best = float("inf")
    for _ in range(7):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best * 1e6


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--batches", default="16,64,128,256")
    ap.add_argument("--calls", type=int, default=500)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s), D {D}, N {N}", flush=True)
    for B in (int(b) for b in args.batches.split(",")):
        g = torch.Generator().manual_seed(B)
        q, ent, ds = torch.randn(B, D, generator=g), torch.randn(N, D, generator=g), torch.randn(B, N, generator=g)
        ent_t, q_t, ds_t = ent.t().contiguous(), q.t().contiguous(), ds.t().contiguous()
        o1, o2, o3 = torch.empty(B, N), torch.empty(B, D), torch.empty(N, D)
        forms: dict[str, list[tuple[str, Callable[[], torch.Tensor]]]] = {
            "scores q @ ent.T": [("as trained, out=", lambda: torch.mm(q, ent.t(), out=o1)),
                                 ("q @ contiguous ent.T", lambda: torch.mm(q, ent_t)),
                                 ("(ent @ q.T).T", lambda: torch.mm(ent, q.t()).t())],
            "d q = ds @ ent": [("as trained, out=", lambda: torch.mm(ds, ent, out=o2)),
                               ("contiguous ds.T, transposed", lambda: torch.mm(ds_t.t(), ent)),
                               ("(ent.T @ ds.T).T", lambda: torch.mm(ent.t(), ds.t()).t())],
            "d ent = ds.T @ q": [("as trained, out=", lambda: torch.mm(ds.t(), q, out=o3)),
                                 ("contiguous ds.T @ q", lambda: torch.mm(ds_t, q)),
                                 ("(q.T @ ds).T", lambda: torch.mm(q.t(), ds).t()),
                                 ("ds.T @ (contiguous q.T).T", lambda: torch.mm(ds.t(), q_t.t()))],
        }
        flops = 2 * B * D * N / 1e3  # per microsecond: GFLOP/s
        for product, variants in forms.items():
            ref = variants[0][1]().clone()
            for name, f in variants:
                us = best_us(f, args.calls)
                same = torch.equal(f(), ref)
                print(f"B {B:4d}  {product:18s} {name:30s} {us:8.1f} us  {flops / us:6.1f} GFLOP/s  "
                      f"same floats as trained: {same}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
