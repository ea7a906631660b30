"""Where ours' time to early stop goes: one tuned setting of ``bench_kge_tuned.py`` trained to early stop
on THOR_U (the same fit: ``Ours.fit``), timed as a whole and then split into its parts.

Printed: the seconds of ``learn_session`` (what ``bench_kge_tuned.py`` reports as time to early stop)
over ``--repeats`` fits, min / median / max; then, from ``--repeats`` more fits with timers around the
parts (medians per fit): set-up outside ``train()`` (vocabulary, ids, the filter's rows, after the
training the known triples), ``train()``'s set-up before its first batch (examples, dense targets),
the training batches, of which the matrix products (``torch.mm``, from torch's profiler: the fastest
of three more fits), the validation ranking after each epoch, and the rest of the epoch loop (shuffle, the best
parameters' copy, the early-stop restore).  Each part's timer reads the clock around calls it wraps,
so the parts add up to a little more than the plain fit's time.

Run from a checkout (it imports that checkout's ``bt_robot``); the set-up names the parts the
checkout has (its per-epoch ranking is ``ValidRanker.totals`` or, before it, ``evaluate``):

    .venv/bin/python bench/bench_kge_to_stop.py [--model complex] [--repeats 15] [--threads 1] [--plain-only]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import bt_robot.kge.evaluation as evaluation  # noqa: E402
import bt_robot.kge.fast as fast  # noqa: E402
import bt_robot.kge.learner as learner_mod  # noqa: E402
import bt_robot.kge.training as training  # noqa: E402
from bench.bench_kge_tuned import Ours  # noqa: E402

# the studies whose chosen trial (ours, KvsAll) is trained, per model
STUDIES = {"analogy": "bench_tuned_thor_u_tpe20_analogy_complex.json",
           "complex": "bench_tuned_thor_u_tpe20_analogy_complex.json",
           "distmult": "bench_tuned_thor_u_tpe20_distmult.json"}
RESULTS = Path(__file__).resolve().parent.parent / "docs" / "results" / "kge"


class Timers:
    """Seconds per part, summed over a fit."""

    def __init__(self) -> None:
        self.parts: dict[str, float] = {}
        self.first_batch: float | None = None

    def add(self, part: str, seconds: float) -> None:
        """Add ``seconds`` to ``part``."""
        self.parts[part] = self.parts.get(part, 0.0) + seconds


def _timed(t: Timers, part: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapped(*a: Any, **k: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            t.add(part, time.perf_counter() - t0)
    return wrapped


def instrument(t: Timers) -> Callable[[], None]:
    """Timers around train(), each epoch's ranking and each batch's loss, gradient and step; returns the undo."""
    undo: list[tuple[Any, str, Any]] = []

    def patch(obj: Any, name: str, new: Any) -> None:
        undo.append((obj, name, getattr(obj, name)))
        setattr(obj, name, new)

    patch(learner_mod, "train", _timed(t, "train()", training.train))
    if hasattr(evaluation, "ValidRanker"):
        patch(evaluation.ValidRanker, "totals", _timed(t, "ranking", evaluation.ValidRanker.totals))
    else:  # before ValidRanker: each epoch called evaluate()
        patch(training, "evaluate", _timed(t, "ranking", evaluation.evaluate))
    ce, grads = fast.all_entities_ce, fast.all_entities_ce_grads

    def ce_first(*a: Any, **k: Any) -> Any:
        if t.first_batch is None:
            t.first_batch = time.perf_counter()
        return _timed(t, "batches", ce)(*a, **k)

    patch(fast, "all_entities_ce", ce_first)
    patch(fast, "all_entities_ce_grads", _timed(t, "batches", grads))
    opt = learner_mod.TableOptimiser
    patch(opt, "step_with", _timed(t, "batches", opt.step_with))

    def restore() -> None:
        for obj, name, old in reversed(undo):
            setattr(obj, name, old)
    return restore


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--model", default="complex", choices=sorted(STUDIES))
    ap.add_argument("--study", type=Path, help="a bench_kge_tuned.py --out JSON whose chosen setting of ours is "
                    "trained (default: docs/results/kge/" + STUDIES["complex"] + " or the model's)")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--plain-only", action="store_true", help="the plain fits' times alone (for runs of two "
                    "checkouts in turn)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    ours = Ours(args.model, args.threads, 0)
    study = json.loads((args.study or RESULTS / STUDIES[args.model]).read_text())
    params = study["rows"][args.model]["ours"]["chosen"]
    first = ours.fit(params)  # warm-up (first-call costs out)
    plain = sorted(ours.fit(params)["to_stop"] for _ in range(args.repeats))
    ms = [x * 1000 for x in plain]
    print(f"THOR_U, {args.model} KvsAll, {args.threads} thread(s), {params}, torch {torch.__version__}")
    print(f"{first['epochs']} epochs, valid MRR {first['valid_mrr']:.4f}")
    print(f"time to early stop (learn_session), {args.repeats} fits: min {ms[0]:.1f} ms, median "
          f"{statistics.median(ms):.1f} ms, max {ms[-1]:.1f} ms")
    if args.plain_only:
        return 0
    rows: dict[str, list[float]] = {}
    for _ in range(args.repeats):
        t = Timers()
        restore = instrument(t)
        t_train0: list[float] = []
        real_train = learner_mod.train

        def train_start(*a: Any, **k: Any) -> Any:
            t_train0.append(time.perf_counter())
            return real_train(*a, **k)

        learner_mod.train = train_start
        try:
            r = ours.fit(params)
        finally:
            learner_mod.train = real_train
            restore()
        total = r["to_stop"]
        assert t.first_batch is not None and t_train0
        inside = t.parts["train()"]
        setup_in = t.first_batch - t_train0[0]
        parts = {"time to early stop": total, "set-up outside train()": total - inside,
                 "train() set-up before its first batch": setup_in,
                 "training batches (loss, gradient, step)": t.parts["batches"],
                 "validation ranking, every epoch": t.parts["ranking"],
                 "rest of the epoch loop (shuffle, best copy, restore)":
                     inside - setup_in - t.parts["batches"] - t.parts["ranking"]}
        for k, v in parts.items():
            rows.setdefault(k, []).append(v)
    from torch.profiler import ProfilerActivity, profile

    mms, n_mm = [], 0
    for _ in range(3):
        with profile(activities=[ProfilerActivity.CPU]) as prof:
            ours.fit(params)
        mms.append(sum(e.self_cpu_time_total for e in prof.key_averages() if e.key == "aten::mm") / 1e6)
        n_mm = sum(e.count for e in prof.key_averages() if e.key == "aten::mm")
    print(f"\nparts of {args.repeats} instrumented fits, min and median (ms; the median's share of the median fit):")
    med_total = statistics.median(rows["time to early stop"])
    for k, v in rows.items():
        m = statistics.median(v)
        print(f"  {k}: min {min(v) * 1000:.1f}, median {m * 1000:.1f} ({100 * m / med_total:.0f} %)")
    print(f"  matrix products (torch.mm, {n_mm} calls a fit, training and ranking; torch profiler, fastest of 3 "
          f"fits): {min(mms) * 1000:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
