"""Benchmark: ``matmul_precision`` float32 (the default) against bfloat16, speed and quality, in one run.

1. THOR_U: seconds per epoch of the default 1-N and of KvsAll (``bench_kge.ours_epoch_seconds``:
   11 epochs minus 1, so the set-up and the warm-up epoch are not counted), one thread, the two
   precisions in turn ``--repeats`` times (min / median / max), then test MRR and Hits@10 after
   early stopping on validation (``ContinualLearner.learn_session`` + ``evaluate``, filtered, both
   sides) for seeds ``0 .. --seeds - 1`` of each.
2. The synthetic FB15k-237-sized graph (``bench_kge.synthetic_graph``): ``--heldout`` random
   triples held out, ``--large-epochs`` whole epochs of 1-N (ANALOGY dim 200, batches of 1,000
   queries, Adagrad lr 0.1, N3 0.01) trained by ``train()`` on the rest at ``--threads`` threads,
   for each precision from the same initial model: each epoch's seconds (whole epochs, nothing
   multiplied) and mean loss, then the held-out triples' filtered MRR / Hits@10 (filter: every
   triple of the graph; the ranking itself is float32 for both).

    .venv/bin/python bench/bench_kge_precision.py [--repeats 3] [--seeds 5] [--large-epochs 1] [--threads 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kge import LARGE, ours_epoch_seconds, ours_full, synthetic_graph  # noqa: E402

from bt_robot.kge import KGEConfig, load_tsv  # noqa: E402
from bt_robot.kge.config import MATMUL_PRECISIONS  # noqa: E402
from bt_robot.kge.evaluation import FilterIndex, evaluate  # noqa: E402
from bt_robot.kge.learner import _make_optimiser  # noqa: E402
from bt_robot.kge.models import model_class  # noqa: E402
from bt_robot.kge.training import train  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402


def spread(xs: list[float], scale: float = 1.0, fmt: str = ".1f") -> str:
    """min / median / max of ``xs`` times ``scale``."""
    return "/".join(format(v * scale, fmt) for v in (min(xs), statistics.median(xs), max(xs)))


def thor_u(repeats: int, seeds: int) -> None:
    """Part 1 (see the module docstring)."""
    tr, va, te, al = (load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test", "all"))
    names = sorted({x for h, _, t in al for x in (h, t)})
    print(f"THOR_U: {len(names)} entities, {len(tr)} train triples; ANALOGY dim 200, 1 thread")
    for training in ("1n", "kvsall"):
        times: dict[str, list[float]] = {p: [] for p in MATMUL_PRECISIONS}
        for _ in range(repeats):
            for p in MATMUL_PRECISIONS:
                cfg = KGEConfig(training=training, threads=1, matmul_precision=p)
                times[p].append(ours_epoch_seconds(cfg, tr, names))
        ratio = [a / b for a, b in zip(times["float32"], times["bfloat16"])]
        print(f"  {training}: ms/epoch (min/median/max of {repeats}) float32 {spread(times['float32'], 1000)}, "
              f"bfloat16 {spread(times['bfloat16'], 1000)}; float32 / bfloat16 per pair {spread(ratio, 1, '.2f')}",
              flush=True)
        for p in MATMUL_PRECISIONS:
            runs = [ours_full(KGEConfig(training=training, threads=1, matmul_precision=p, seed=s), tr, va, te, al, names)
                    for s in range(seeds)]
            mrr = [r["mrr"] for r in runs]
            print(f"  {training} {p}: test MRR over seeds 0-{seeds - 1} {np.mean(mrr):.4f} ± {np.std(mrr, ddof=1):.4f} "
                  f"(sd; {' '.join(f'{m:.4f}' for m in mrr)}), Hits@10 {np.mean([r['hits10'] for r in runs]):.4f}, "
                  f"epochs {' '.join(str(r['epochs']) for r in runs)}, to stop {spread([r['to_stop'] for r in runs], 1, '.2f')} s",
                  flush=True)


def large(epochs: int, threads: int, heldout: int) -> None:
    """Part 2 (see the module docstring)."""
    torch.set_num_threads(threads)
    every = synthetic_graph(*LARGE)
    rng = np.random.default_rng(0)
    pick = np.zeros(every.shape[0], dtype=bool)
    pick[rng.choice(every.shape[0], heldout, replace=False)] = True
    trip, test = every[~pick], every[pick]
    filt = FilterIndex(every)
    print(f"\nsynthetic graph: {LARGE[0]:,} entities, {LARGE[1]} relations; {trip.shape[0]:,} triples trained, "
          f"{test.shape[0]:,} held out; 1-N, ANALOGY dim 200, batches of 1,000 queries, {threads} thread(s), "
          f"{epochs} epoch(s), torch {torch.__version__}")
    for p in MATMUL_PRECISIONS:
        cfg = KGEConfig(batch_size=1000, threads=threads, matmul_precision=p, seed=0)
        g = torch.Generator().manual_seed(0)
        model = model_class(cfg.model)(LARGE[0], LARGE[1], cfg.dim, True, cfg.init_scale, g)
        opt = _make_optimiser(cfg, model.parameters())
        secs, losses = [], []
        for _ in range(epochs):
            t0 = time.perf_counter()
            res = train(model, opt, trip, dataclasses.replace(cfg, epochs=1), g)
            secs.append(time.perf_counter() - t0)
            losses.append(res.loss[-1])
        m = evaluate(model, test, filt, [str(r) for r in range(LARGE[1])], per_relation=False)
        print(f"  {p}: seconds per epoch {' '.join(f'{s:.1f}' for s in secs)}; mean loss per epoch "
              f"{' '.join(f'{v:.5f}' for v in losses)}; held-out filtered MRR {m.mrr:.4f} Hits@10 {m.hits10:.4f} "
              f"(tail MRR {m.tail.mrr:.4f}, head MRR {m.head.mrr:.4f})", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--repeats", type=int, default=3, help="THOR_U epoch timings per precision, in turn")
    ap.add_argument("--seeds", type=int, default=5, help="THOR_U trainings per precision and training mode")
    ap.add_argument("--large-epochs", type=int, default=1, help="whole 1-N epochs on the large graph (0: skip it)")
    ap.add_argument("--threads", type=int, default=2, help="threads on the large graph")
    ap.add_argument("--heldout", type=int, default=2000, help="large-graph triples held out for the MRR")
    ap.add_argument("--skip-thor-u", action="store_true")
    args = ap.parse_args()
    if not args.skip_thor_u:
        thor_u(args.repeats, args.seeds)
    if args.large_epochs > 0:
        large(args.large_epochs, args.threads, args.heldout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
