"""Benchmark: an epoch on a synthetic FB15k-237-sized graph (14,541 entities, 237 relations,
272,115 triples), 2 threads: negative sampling with the row-wise step (kge/sparse.py) against
the dense one, 1-N, and PyKEEN's ComplEx sLCWA when PyKEEN is installed (the bench extra).

Every run trains one epoch over the same random ``--fraction`` of the triples (all 14,541
entities kept, so a batch costs what it costs on the whole graph) and its time is scaled to the
whole graph's 272,115 triples; ``--fraction 1`` trains whole epochs.  Ours: ComplEx (``--model``),
dim 200 (100 complex numbers), batches of 128 queries (each triple asked both ways), 32 negatives
per query, Adagrad lr 0.1, N3 0.01.  PyKEEN: ComplEx with 100 complex dimensions, sLCWA, batches
of 128 triples (one side corrupted each), 32 negatives per triple, softmax cross-entropy, Adagrad
lr 0.1 — half our scored pairs per triple, which the table says.

Before the timed runs each side trains one epoch over 256 triples (first-call costs out of the
figures); ``--repeats K`` times every row K times, the rows in turn, and keeps each row's
fastest (on a shared machine the other jobs only ever add time).

``--bf16`` adds a row: 1-N with ``matmul_precision="bfloat16"`` (the fast path's three matrix
products from bfloat16 operands; docs/kge.md, "Mixed precision").

    .venv/bin/python bench/bench_kge_sparse.py [--fraction 0.1] [--repeats 2] [--threads 1] [--skip-pykeen] [--bf16]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kge import LARGE, synthetic_graph  # noqa: E402

from bt_robot.kge import KGEConfig  # noqa: E402
from bt_robot.kge.learner import _make_optimiser  # noqa: E402
from bt_robot.kge.models import model_class  # noqa: E402
from bt_robot.kge.training import train  # noqa: E402


def ours_epoch(cfg: KGEConfig, triples: np.ndarray) -> float:
    """Seconds of one training epoch of ``triples`` (no validation) from a fresh model."""
    g = torch.Generator().manual_seed(cfg.seed)
    model = model_class(cfg.model)(LARGE[0], LARGE[1], cfg.dim, True, cfg.init_scale, g)
    opt = _make_optimiser(cfg, model.parameters())
    t0 = time.perf_counter()
    res = train(model, opt, triples, dataclasses.replace(cfg, epochs=1), g)
    seconds = time.perf_counter() - t0
    assert res.epochs_run == 1
    return seconds


def pykeen_epoch(triples: np.ndarray, dim: int, neg: int, seed: int) -> float:
    """Seconds of one sLCWA epoch of PyKEEN's ComplEx over ``triples``."""
    from pykeen.models import ComplEx
    from pykeen.training import SLCWATrainingLoop
    from pykeen.triples import CoreTriplesFactory

    tf = CoreTriplesFactory.create(mapped_triples=torch.as_tensor(triples, dtype=torch.long),
                                   num_entities=LARGE[0], num_relations=LARGE[1])
    model = ComplEx(triples_factory=tf, embedding_dim=dim // 2, loss="crossentropy", random_seed=seed,
                    entity_initializer="xavier_normal_", relation_initializer="xavier_normal_")
    loop = SLCWATrainingLoop(model=model, triples_factory=tf, optimizer="adagrad", optimizer_kwargs={"lr": 0.1},
                             negative_sampler="basic", negative_sampler_kwargs={"num_negs_per_pos": neg})
    t0 = time.perf_counter()
    loop.train(triples_factory=tf, num_epochs=1, batch_size=128, use_tqdm=False)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--fraction", type=float, default=0.1, help="share of the triples an epoch trains (1: whole epochs)")
    ap.add_argument("--model", default="complex")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--skip-pykeen", action="store_true")
    ap.add_argument("--repeats", type=int, default=1, help="timed runs per row, in turn; the fastest is kept")
    ap.add_argument("--bf16", action="store_true", help="add 1-N with matmul_precision=bfloat16")
    ap.add_argument("--skip-negative", action="store_true", help="no negative-sampling rows")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    every = synthetic_graph(*LARGE)
    rng = np.random.default_rng(0)
    part = every[np.sort(rng.choice(every.shape[0], int(round(args.fraction * every.shape[0])), replace=False))]
    scale = LARGE[2] / part.shape[0]
    print(f"synthetic graph: {LARGE[0]:,} entities, {LARGE[1]} relations, {LARGE[2]:,} triples; an epoch over "
          f"{part.shape[0]:,} of them, scaled x{scale:.2f}; {args.threads} threads, torch {torch.__version__}")
    base = KGEConfig(model=args.model, dim=200, training="negative", neg_samples=32, threads=args.threads, seed=0)
    runs: list[tuple[str, Callable[[np.ndarray], float]]] = [
        (f"ours {args.model}, negative sampling, row-wise step (default)", lambda t: ours_epoch(base, t)),
        (f"ours {args.model}, negative sampling, dense step (sparse=False)",
         lambda t: ours_epoch(dataclasses.replace(base, sparse=False), t)),
        (f"ours {args.model}, 1-N (default training)", lambda t: ours_epoch(dataclasses.replace(base, training="1n"), t))]
    if args.bf16:
        runs.append((f"ours {args.model}, 1-N, matmul_precision=bfloat16",
                     lambda t: ours_epoch(dataclasses.replace(base, training="1n", matmul_precision="bfloat16"), t)))
    if args.skip_negative:
        runs = [r for r in runs if "negative sampling" not in r[0]]
    if not args.skip_pykeen:
        try:
            from importlib.metadata import version

            import pykeen  # noqa: F401
        except ImportError:
            print("  PyKEEN not installed (pip install -e '.[bench]'): no comparison")
        else:
            runs.append((f"PyKEEN {version('pykeen')} ComplEx sLCWA (half the scored pairs per triple)",
                         lambda t: pykeen_epoch(t, 200, 32, 0)))
    ours_epoch(base, part[:256])  # warm-up, each side
    if runs[-1][0].startswith("PyKEEN"):
        runs[-1][1](part[:256])
    best: dict[str, float] = {}
    for _ in range(max(args.repeats, 1)):
        for label, run in runs:
            s = run(part) * scale
            best[label] = min(best.get(label, s), s)
            print(f"  {label}: {s:.1f} s per epoch", flush=True)
    rows = [(label, best[label]) for label, _ in runs]
    ref = rows[0][1]
    print(f"\n| run | s per epoch | / {rows[0][0]} |\n|---|---:|---:|")
    for label, s in rows:
        print(f"| {label} | {s:.1f} | {s / ref:.2f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
