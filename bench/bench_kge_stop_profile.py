"""Where ours' training to early stop spends its wall time: bench_kge_tuned's chosen settings, THOR_U.

Each model's chosen setting (read from a ``bench_kge_tuned.py --out`` JSON file) is trained to early
stop ``--fits`` times after 3 warm-up fits, as ``bench_kge_tuned.py`` times it
(``ContinualLearner.learn_session`` on the train split, early stopping on valid), with the parts
below timed by wrapping the functions that do them (``time.perf_counter`` around each call; the
wrapping adds about a microsecond a call):

- the batches: the fast path's forward (``fast.all_entities_ce``), its backward
  (``fast.all_entities_ce_grads``) and the optimiser's step (``step_with``), summed;
- each epoch's filtered validation ranking (``ValidRanker.totals``), its plan made on the first
  call (``ValidRanker._make``);
- each epoch's shuffle (``Examples.permuted``) and batch split (``training._fast_batches``);
- set-up: the examples and their dense targets (``make_examples``, ``Examples.densify``), the
  filter's index (``FilterIndex._build``);
- ``learn_session`` outside ``train`` (vocabularies, ids, the filter's triples, bookkeeping);
- the rest of ``train``: the epoch loop's Python between those calls, the best-epoch snapshot and
  its restore, set-up not listed.

Printed per model: the fits' seconds (min / median / max) and each part's mean milliseconds a fit
and share of the mean fit.  ``--cprofile N``: also cProfile's top N functions by internal time over
the fits (their times inflated by the profiler).  ``--epoch-ops N``: instead, the per-epoch
figure's work (``bench_kge_tuned.py``'s ``Ours.epoch_seconds``: KvsAll at batch 128, lr 0.1, N3
0.01, no smoothing, no validation, 10 epochs a call) run 5 times under ``torch.profiler``: its
operators' self time (top N) against the calls' wall time, so what is not the three products shows.

    .venv/bin/python bench/bench_kge_stop_profile.py [--models analogy,complex] [--precision float32] [--fits 30]
"""

from __future__ import annotations

import argparse
import collections
import cProfile
import io
import json
import pstats
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kge_tuned import Ours  # noqa: E402

from bt_robot.kge import evaluation, examples, fast, learner, optimisers, training  # noqa: E402

PARTS = {  # (module or class, function name) -> the part's name
    (fast, "all_entities_ce"): "batches: forward (fast.all_entities_ce)",
    (fast, "all_entities_ce_grads"): "batches: backward (fast.all_entities_ce_grads)",
    (optimisers.TableOptimiser, "step_with"): "batches: optimiser step (step_with)",
    (evaluation.ValidRanker, "totals"): "per epoch: validation ranking (ValidRanker.totals)",
    (evaluation.ValidRanker, "_make"): "once: validation plan (ValidRanker._make)",
    (examples.Examples, "permuted"): "per epoch: shuffle (Examples.permuted)",
    (training, "_fast_batches"): "per epoch: batch split (_fast_batches)",
    (training, "make_examples"): "set-up: make_examples",
    (examples.Examples, "densify"): "set-up: dense targets (Examples.densify)",
    (evaluation.FilterIndex, "_build"): "set-up: filter index (FilterIndex._build)",
    (learner, "train"): "train()",
}


def wrap(acc: dict[str, float]) -> None:
    """Wrap every function of :data:`PARTS` so that its calls' seconds add up in ``acc``."""
    for (owner, name), part in PARTS.items():
        f = getattr(owner, name)

        def timed(*a: Any, _f: Callable[..., Any] = f, _part: str = part, **k: Any) -> Any:
            t = time.perf_counter()
            try:
                return _f(*a, **k)
            finally:
                acc[_part] += time.perf_counter() - t

        setattr(owner, name, timed)


def epoch_ops(models: list[str], precision: str, threads: int, top: int) -> int:
    """The per-epoch figure's work under torch.profiler: operators' self time against wall time."""
    from torch.profiler import ProfilerActivity, profile

    print(f"THOR_U, {threads} thread(s), ours' matmul precision {precision}, per-epoch work (KvsAll, batch 128, "
          f"10 epochs a call, 5 calls after a warm-up call), torch {torch.__version__}")
    for name in [m for m in models if m]:
        call = Ours(name, threads, 0, precision).epoch_call(10)
        call()
        with profile(activities=[ProfilerActivity.CPU]) as prof:
            t = time.perf_counter()
            per_epoch = [call() for _ in range(5)]
            wall = time.perf_counter() - t
        events = prof.key_averages()
        total = sum(e.self_cpu_time_total for e in events) / 1e6
        mm = sum(e.self_cpu_time_total for e in events if e.key == "aten::mm") / 1e6
        print(f"\n{name}: wall {wall:.3f} s for 50 epochs under the profiler (per epoch {min(per_epoch) * 1e3:.2f} ms "
              f"at best); operators' self time {total:.3f} s, of which aten::mm {mm:.3f} s ({100 * mm / total:.1f} %), "
              f"the other operators {total - mm:.3f} s ({100 * (total - mm) / total:.1f} %); wall - operators "
              f"{wall - total:.3f} s (Python and the profiler's own cost)")
        print(events.table(sort_by="self_cpu_time_total", row_limit=top))
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--models", default="analogy,complex")
    ap.add_argument("--precision", default="float32", choices=("float32", "bfloat16"))
    ap.add_argument("--settings", type=Path, help="a bench_kge_tuned.py --out JSON file (default: session 12's "
                    "docs/results/kge/bench_tuned_thor_u_tpe20_analogy_complex_s12_<precision>.json)")
    ap.add_argument("--fits", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cprofile", type=int, default=0, help="also print cProfile's top N functions")
    ap.add_argument("--epoch-ops", type=int, default=0, help="the per-epoch work's top N operators instead")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    if args.epoch_ops:
        return epoch_ops(args.models.split(","), args.precision, args.threads, args.epoch_ops)
    path = args.settings or ROOT / f"docs/results/kge/bench_tuned_thor_u_tpe20_analogy_complex_s12_{args.precision}.json"
    chosen = json.loads(path.read_text())["rows"]
    acc: dict[str, float] = collections.defaultdict(float)
    wrap(acc)
    print(f"THOR_U, {args.threads} thread(s), ours' matmul precision {args.precision}, {args.fits} fits a model after "
          f"3 warm-up fits, settings of {path.name}, torch {torch.__version__}", flush=True)
    for name in [m for m in args.models.split(",") if m]:
        params = chosen[name]["ours"]["chosen"]
        ours = Ours(name, args.threads, 0, args.precision)
        for _ in range(3):
            r = ours.fit(params)
        acc.clear()
        prof = cProfile.Profile() if args.cprofile else None
        fits = []
        for _ in range(args.fits):
            if prof:
                prof.enable()
            r = ours.fit(params)
            if prof:
                prof.disable()
            fits.append(r["to_stop"])
        mean = sum(fits) / len(fits)
        print(f"\n{name}: {params}\n  {r['epochs']} epochs, valid MRR {r['valid_mrr']:.6f}; seconds to early stop "
              f"min / median / max {min(fits):.4f} / {statistics.median(fits):.4f} / {max(fits):.4f}")
        n = args.fits
        parts = dict(acc)
        parts["learn_session outside train()"] = sum(fits) - parts.get("train()", 0.0)
        listed = sum(v for k, v in parts.items() if k not in ("train()", "learn_session outside train()"))
        parts["rest of train(): the epoch loop's Python, best-epoch snapshot / restore, other set-up"] = (
            parts.get("train()", 0.0) - listed)
        print(f"  {'part':88s} {'ms a fit':>9s} {'share':>7s}")
        for k, v in sorted(parts.items(), key=lambda kv: -kv[1]):
            if k != "train()":
                print(f"  {k:88s} {v / n * 1e3:9.2f} {100 * v / n / mean:6.1f} %")
        print(f"  {'(train() in all)':88s} {parts.get('train()', 0.0) / n * 1e3:9.2f} "
              f"{100 * parts.get('train()', 0.0) / n / mean:6.1f} %")
        if prof:
            s = io.StringIO()
            pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(args.cprofile)
            print(s.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
