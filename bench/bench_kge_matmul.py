"""Benchmark: the fast path's three matrix products at FB15k-237 size, by every way torch 2.13 offers
to run them below float32 on a CPU, and the (B, N) elementwise steps around them.

Shapes: a 1-N batch of B = 1,000 queries, N = 14,541 entities, dim 200 (bench_kge.py's large
graph): the scores ``q @ ent.T`` (1000 x 200 x 14541), and the gradient's ``ds @ ent`` and
``ds.T @ q``.  Ways:

- float32 (the default);
- ``torch.backends.mkldnn.matmul.fp32_precision = "bf16"`` and
  ``torch.set_float32_matmul_precision("medium")``: torch's knobs for float32 matmuls (process-wide);
- ``torch.autocast("cpu", dtype=torch.bfloat16)``: a bfloat16 result;
- explicit bfloat16 operands (what ``matmul_precision="bfloat16"`` does: ``kge/fast.py``).

Each: min / median / max milliseconds over ``--repeats`` calls after one warm-up, and the largest
absolute difference from the float32 product (the scores' largest magnitude printed for scale).
Then the elementwise steps: the float32 log-softmax into a fresh tensor and into a kept buffer,
from bfloat16 input straight to float32, and the widening / rounding copies.

    .venv/bin/python bench/bench_kge_matmul.py [--threads 1] [--repeats 7]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import torch


def timed(f: Callable[[], object], repeats: int) -> str:
    """min/median/max ms of ``repeats`` calls of ``f`` after one warm-up."""
    f()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    ts.sort()
    return f"{ts[0] * 1e3:.1f}/{ts[len(ts) // 2] * 1e3:.1f}/{ts[-1] * 1e3:.1f} ms"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    n, d, b = 14541, 200, 1000
    g = torch.Generator().manual_seed(0)
    ent = torch.randn(n, d, generator=g) * 0.1
    q = torch.randn(b, d, generator=g)
    ds = torch.softmax(q @ ent.t(), 1) / b
    with open("/proc/cpuinfo") as f:
        flags = next((line.split(":", 1)[1].split() for line in f if line.startswith("flags")), [])
    print(f"torch {torch.__version__}, {args.threads} thread(s); CPU flags: "
          f"{' '.join(x for x in flags if 'bf16' in x or 'amx' in x) or 'no bf16 / amx'}; "
          f"ms min/median/max of {args.repeats}")
    products = {"q @ ent.T": (q, ent.t()), "ds @ ent": (ds, ent), "ds.T @ q": (ds.t(), q)}
    ref = {name: torch.mm(x, y) for name, (x, y) in products.items()}

    def row(way: str, mm: Callable[[torch.Tensor, torch.Tensor], torch.Tensor],
            prep: Callable[[torch.Tensor], torch.Tensor] = lambda x: x) -> None:
        cells = []
        for name, (x, y) in products.items():
            xp, yp = prep(x), prep(y)
            diff = (mm(xp, yp).float() - ref[name]).abs().max().item() / ref[name].abs().max().item()
            cells.append(f"{name} {timed(lambda: mm(xp, yp), args.repeats)} (max |diff| / max |ref| {diff:.1e})")
        print(f"  {way}: " + "; ".join(cells), flush=True)

    row("float32", torch.mm)
    torch.backends.mkldnn.matmul.fp32_precision = "bf16"
    row('mkldnn.matmul.fp32_precision="bf16"', torch.mm)
    torch.backends.mkldnn.matmul.fp32_precision = "ieee"
    torch.set_float32_matmul_precision("medium")
    row('set_float32_matmul_precision("medium")', torch.mm)
    torch.set_float32_matmul_precision("highest")

    def autocast_mm(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        with torch.autocast("cpu", dtype=torch.bfloat16):
            return torch.mm(x, y)

    row("autocast(cpu, bfloat16) (result bfloat16; the operands cast per call)", autocast_mm)
    row("explicit bfloat16 operands (operands rounded beforehand, result bfloat16)", torch.mm,
        lambda x: x.to(torch.bfloat16))
    s16 = torch.mm(q.to(torch.bfloat16), ent.t().to(torch.bfloat16))
    s32 = s16.float()
    buf, wide, low = torch.empty_like(s32), torch.empty_like(s32), torch.empty_like(s16)
    print("  (B, N) elementwise steps:")
    for name, f in (("log_softmax float32 -> a fresh tensor", lambda: torch.log_softmax(s32, 1)),
                    ("log_softmax float32 -> a kept buffer (out=)", lambda: torch.log_softmax(s32, 1, out=buf)),
                    ("log_softmax bfloat16 -> float32 (dtype=)", lambda: torch.log_softmax(s16, 1, dtype=torch.float32)),
                    ("bfloat16 -> float32, a fresh tensor (.float())", lambda: s16.float()),
                    ("bfloat16 -> float32 into a kept buffer (copy_)", lambda: wide.copy_(s16)),
                    ("float32 -> bfloat16 into a kept buffer (copy_)", lambda: low.copy_(s32)),
                    ("float32 * scalar -> bfloat16 buffer (mul out=)", lambda: torch.mul(s32, 0.5, out=low)),
                    ("exp_ in place", lambda: buf.exp_())):
        print(f"    {name}: {timed(f, args.repeats)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
