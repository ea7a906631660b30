"""Would early stopping's validation ranking in bfloat16 give the same ranks?  THOR_U's valid split.

For each model, ours' chosen setting with ``matmul_precision="bfloat16"`` (read from a
``bench_kge_tuned.py --out`` JSON file) is trained to early stop, and after *every* epoch the
valid split is ranked twice: as training ranks it (``ValidRanker``, float32 products) and with the
product's operands rounded to bfloat16 (float32 accumulation, the result widened to float32;
the same filter and fair ties).  Printed: per epoch the ranks that differ out of 384 and both
MRRs; the seconds of one (192 x dim) x (dim x 209) product in each precision (fastest of 5 x 2,000).

    .venv/bin/python bench/bench_kge_valid_bf16.py [--models analogy,complex]
"""

from __future__ import annotations

import argparse
import json
import sys
import timeit
from pathlib import Path
from typing import Any

import numpy as np
import torch

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kge_tuned import Ours  # noqa: E402

from bt_robot.kge import evaluation, training  # noqa: E402
from bt_robot.kge.evaluation import FilterIndex, RankSummary, fair_ranks  # noqa: E402
from bt_robot.kge.triples import Side  # noqa: E402


def ranks(model: Any, triples: np.ndarray, filt: FilterIndex, low: bool) -> np.ndarray:
    """Filtered fair ranks (heads, then tails) of ``triples``, the product's operands in bfloat16 if ``low``."""
    trip = torch.as_tensor(triples)
    h, r, t = trip[:, 0], trip[:, 1], trip[:, 2]
    out = []
    with torch.no_grad():
        ent = model.ent
        for side in (Side.HEAD, Side.TAIL):
            q = model.rank_queries(side.pick(h, t), r, side is Side.HEAD)
            sc = (q.bfloat16() @ ent.bfloat16().t()).float() if low else q @ ent.t()
            target = side.pick(t, h)
            rows, cols = filt.known_of(side, h.numpy(), r.numpy(), t.numpy())
            keep = cols != target.numpy()[rows]
            sc[torch.from_numpy(rows[keep]), torch.from_numpy(cols[keep])] = float("-inf")
            out.append(fair_ranks(sc, target).numpy())
    return np.concatenate(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--models", default="analogy,complex")
    ap.add_argument("--settings", type=Path,
                    default=ROOT / "docs/results/kge/bench_tuned_thor_u_tpe20_analogy_complex_s12_bfloat16.json")
    args = ap.parse_args()
    torch.set_num_threads(1)
    chosen = json.loads(args.settings.read_text())["rows"]
    print(f"THOR_U valid split, 1 thread, settings of {args.settings.name}, torch {torch.__version__}")
    for name in [m for m in args.models.split(",") if m]:
        ours = Ours(name, 1, 0, "bfloat16")
        rows: list[str] = []
        real = evaluation.ValidRanker.totals

        def totals(self: Any, model: Any, _rows: list[str] = rows) -> tuple[float, float]:
            got = real(self, model)
            a, b = ranks(model, self.triples, self.filt, False), ranks(model, self.triples, self.filt, True)
            _rows.append(f"    epoch {len(_rows) + 1:2d}: {int((a != b).sum()):3d} of {a.size} ranks differ; MRR float32 "
                         f"{RankSummary.of(a).mrr:.6f} (training's {got[0]:.6f}), bfloat16 {RankSummary.of(b).mrr:.6f}")
            return got

        training.ValidRanker.totals = totals  # type: ignore[method-assign]
        try:
            r = ours.fit(chosen[name]["ours"]["chosen"])
        finally:
            training.ValidRanker.totals = real  # type: ignore[method-assign]
        print(f"\n{name} ({r['epochs']} epochs, valid MRR {r['valid_mrr']:.6f}):")
        print("\n".join(rows))
        m = r["model"].model
        with torch.no_grad():
            q = torch.randn(192, m.dim)
            e = m.ent.detach().clone()
            ql, el = q.bfloat16(), e.bfloat16()
            f32 = min(timeit.repeat(lambda: q @ e.t(), number=2000, repeat=5)) / 2000
            b16 = min(timeit.repeat(lambda: (ql @ el.t()).float(), number=2000, repeat=5)) / 2000
        print(f"  one (192 x {m.dim}) x ({m.dim} x {m.n_entities}) product: float32 {f32 * 1e6:.1f} us, "
              f"bfloat16 operands (widened) {b16 * 1e6:.1f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
