"""Microseconds of the pieces session 13's round of kge/ changed or checked, THOR_U, one thread.

A model is trained once (ANALOGY's chosen float32 setting of session 12's study, to early stop),
then each piece below is called ``--number`` times in a row, ``--repeat`` times, and the fastest
repeat's mean is printed: its process CPU time (``time.process_time``: the other jobs of a shared
machine do not add to it by taking the core) and its wall time.  The pieces:

- ``ValidRanker.totals`` of THOR_U's valid split (this checkout's code: run it in two checkouts
  to compare them);
- one side's queries: ``tail_query`` on gathered rows (what ``score_tails`` runs) and, where the
  checkout has it, ``Model.rank_queries``;
- ``fair_ranks`` of a 384 x 209 table against the two comparisons and two counts it replaced;
- the N3 term's square root (ComplEx at batch 128: 256 x 100 floats) into a column slice and into
  a contiguous buffer, and the coefficient rows both ways (main's and this round's);
- a 784 x 209 ``index_select`` (an epoch's shuffle of the dense targets) into a new tensor and
  into a kept one (``out=``);
- ``torch.exp`` and ``torch.log_softmax`` of 128 x 209 floats;
- Python's garbage collector during one fit (its collections' seconds, from ``gc.callbacks``).

    .venv/bin/python bench/bench_kge_stop_micro.py
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_kge_tuned import Ours  # noqa: E402

from bt_robot.kge.evaluation import FilterIndex, ValidRanker, fair_ranks  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def timed(f: Callable[[], Any], number: int, repeat: int) -> tuple[float, float]:
    """(CPU us, wall us) a call: the fastest repeat's mean."""
    best_c = best_w = float("inf")
    for _ in range(repeat):
        c, w = time.process_time(), time.perf_counter()
        for _ in range(number):
            f()
        best_c = min(best_c, (time.process_time() - c) / number * 1e6)
        best_w = min(best_w, (time.perf_counter() - w) / number * 1e6)
    return best_c, best_w


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--number", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    torch.set_num_threads(1)
    settings = ROOT / "docs/results/kge/bench_tuned_thor_u_tpe20_analogy_complex_s12_float32.json"
    params = json.loads(settings.read_text())["rows"]["analogy"]["ours"]["chosen"]
    ours = Ours("analogy", 1, 0)
    r = ours.fit(params)
    learner = r["model"]
    m = learner.model
    valid = learner._filter_ids(ours.splits["valid"])
    filt = FilterIndex(learner._filter_ids(ours.filt))
    ranker = ValidRanker(valid, filt)
    ranker.totals(m)
    rows: list[tuple[str, Callable[[], Any]]] = [("ValidRanker.totals, THOR_U valid (192 triples, both sides)",
                                                   lambda: ranker.totals(m))]
    h, rel = torch.as_tensor(valid[:, 0]), torch.as_tensor(valid[:, 1])
    with torch.no_grad():
        e_t, r_t = m.ent.detach(), m.rel.detach()
        rows.append(("one side's queries: tail_query of gathered rows (192 x 200)",
                     lambda: m.tail_query(e_t.index_select(0, h), r_t.index_select(0, rel))))
        if hasattr(m, "rank_queries"):
            rows.append(("one side's queries: Model.rank_queries (192 x 200)", lambda: m.rank_queries(h, rel, False)))
        g = torch.Generator().manual_seed(0)
        table = torch.randn(384, 209, generator=g)
        target = torch.randint(0, 209, (384,), generator=g)

        def comparisons() -> torch.Tensor:
            s = table.gather(1, target.view(-1, 1))
            return 1.0 + (table > s).sum(1).to(torch.float64) + ((table == s).sum(1).to(torch.float64) - 1.0) / 2.0

        rows += [("fair_ranks of a 384 x 209 table (this checkout's)", lambda: fair_ranks(table, target)),
                 ("the two comparisons and two counts, 384 x 209", comparisons)]
        m2 = torch.rand(256, 100, generator=g) + 1e-12
        coef = torch.empty(256, 200)
        sm = torch.empty(256, 100)
        rows += [("sqrt of 256 x 100 into a column slice of a 256 x 200 buffer",
                  lambda: torch.sqrt(m2, out=coef[:, :100])),
                 ("sqrt of 256 x 100 into a contiguous buffer", lambda: torch.sqrt(m2, out=sm)),
                 ("main's N3 coef: sqrt into the first half, copied to the second",
                  lambda: (torch.sqrt(m2, out=coef[:, :100]), coef[:, 100:].copy_(coef[:, :100]))),
                 ("this round's: sqrt into a contiguous buffer, copied to both halves",
                  lambda: (torch.sqrt(m2, out=sm), coef[:, :100].copy_(sm), coef[:, 100:].copy_(sm)))]
        dense = torch.rand(784, 209, generator=g)
        perm = torch.randperm(784, generator=g)
        kept = torch.empty(784, 209)
        rows += [("index_select 784 x 209 into a new tensor", lambda: dense.index_select(0, perm)),
                 ("index_select 784 x 209 into a kept one", lambda: torch.index_select(dense, 0, perm, out=kept))]
        x = torch.randn(128, 209, generator=g) - 5
        out = torch.empty(128, 209)
        rows += [("torch.exp of 128 x 209 (26,752 floats)", lambda: torch.exp(x, out=out)),
                 ("torch.log_softmax of 128 x 209", lambda: torch.log_softmax(x, 1, out=out))]
        print(f"THOR_U, one thread, torch {torch.__version__}; fastest of {args.repeat} x {args.number} calls; "
              f"code of {ROOT}")
        print(f"  {'piece':78s} {'CPU us':>8s} {'wall us':>8s}")
        for name, f in rows:
            c, w = timed(f, args.number, args.repeat)
            print(f"  {name:78s} {c:8.1f} {w:8.1f}")
    spent = [0.0, 0]
    start = [0.0]

    def cb(phase: str, info: dict[str, Any]) -> None:
        if phase == "start":
            start[0] = time.perf_counter()
        else:
            spent[0] += time.perf_counter() - start[0]
            spent[1] += 1

    gc.callbacks.append(cb)
    fits = 20
    for _ in range(fits):
        ours.fit(params)
    gc.callbacks.remove(cb)
    print(f"  garbage collector during a fit to early stop: {spent[1] / fits:.1f} collections, "
          f"{spent[0] / fits * 1e3:.3f} ms (mean of {fits} fits)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
