"""Ours' time to early stop in two checkouts, in turn: does a change make it faster, with the same result?

For each checkout (``--base DIR``, e.g. a detached worktree of main, and this one) a fresh process
trains each model's chosen setting (read from a ``bench_kge_tuned.py --out`` JSON file) to early
stop ``--fits`` times after one warm-up fit, as ``bench_kge_tuned.py`` times it
(``ContinualLearner.learn_session`` on THOR_U's train split, early stopping on valid, one thread);
the checkouts take turns for ``--rounds`` rounds (the first of each pair alternating), so both see
the same minutes of a shared machine.  Per fit: wall seconds and the process's CPU seconds
(``time.process_time``, which the other jobs do not add to by taking the core).  Each checkout's
epochs, valid MRR, test MRR, Hits@10 and last training loss must be the same in every round
(``repr``, every digit); printed: whether they are the same in both checkouts, and per model and
checkout min / median / max of the fits, and base / this of the minima and medians.

    .venv/bin/python bench/bench_kge_stop_ab.py --base /tmp/main-worktree [--precision float32] [--rounds 6] [--fits 10]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve()
ROOT = HERE.parent.parent
FIGURES = ("epochs", "valid", "test", "hits10", "loss")


def child(settings: Path, precision: str, fits: int, models: list[str]) -> None:
    """In a checkout's own process (its code first on the path): the fits of each model, as JSON."""
    sys.path.insert(0, os.getcwd())
    sys.path.insert(0, os.path.join(os.getcwd(), "bench"))  # the checkout's own bench (it puts its root first)
    import torch
    from bench_kge_tuned import Ours

    import bt_robot

    assert Path(bt_robot.__file__).resolve().is_relative_to(Path.cwd().resolve()), bt_robot.__file__

    torch.set_num_threads(1)
    chosen = json.loads(settings.read_text())["rows"]
    out: dict[str, Any] = {}
    for name in models:
        params = chosen[name]["ours"]["chosen"]
        ours = Ours(name, 1, 0, precision)
        ours.fit(params)
        wall, cpu = [], []
        for _ in range(fits):
            r = ours.fit(params)
            wall.append(r["to_stop"])
            cpu.append(r["cpu_to_stop"] if "cpu_to_stop" in r else float("nan"))
        test = ours.test(r)
        out[name] = {"epochs": r["epochs"], "valid": repr(r["valid_mrr"]), "test": repr(test[0]),
                     "hits10": repr(test[1]), "loss": repr(r["model"].history[-1].loss[-1]), "wall": wall, "cpu": cpu}
    print(json.dumps(out))


def load() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--base", type=Path, required=True, help="the other checkout (its bench/bench_kge_tuned.py is used)")
    ap.add_argument("--precision", default="float32", choices=("float32", "bfloat16"))
    ap.add_argument("--settings", type=Path, help="default: session 12's docs/results/kge/"
                    "bench_tuned_thor_u_tpe20_analogy_complex_s12_<precision>.json")
    ap.add_argument("--models", default="analogy,complex")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--fits", type=int, default=10)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    settings = args.settings or ROOT / f"docs/results/kge/bench_tuned_thor_u_tpe20_analogy_complex_s12_{args.precision}.json"
    models = [m for m in args.models.split(",") if m]
    if args.child:
        child(settings, args.precision, args.fits, models)
        return 0
    trees = {"base": args.base.resolve(), "this": ROOT}
    runs: dict[str, dict[str, dict[str, list[float]]]] = {t: {m: {"wall": [], "cpu": []} for m in models} for t in trees}
    figures: dict[tuple[str, str], dict[str, Any]] = {}
    print(f"ours' fits to early stop, {args.precision}, settings of {settings.name}; base {trees['base']}, this "
          f"{ROOT}; {args.rounds} rounds of {args.fits} fits a model a checkout\nstart {time.strftime('%H:%M:%S')} "
          f"load {load()}", flush=True)
    for i in range(args.rounds):
        for t in (("base", "this") if i % 2 == 0 else ("this", "base")):
            env = dict(os.environ, PYTHONPATH=str(trees[t]))
            p = subprocess.run([sys.executable, str(HERE), "--child", "--base", str(args.base), "--precision",
                                args.precision, "--settings", str(settings), "--models", args.models, "--fits",
                                str(args.fits)], cwd=trees[t], env=env, capture_output=True, text=True, check=True)
            got = json.loads(p.stdout.strip().splitlines()[-1])
            for m, v in got.items():
                runs[t][m]["wall"] += v["wall"]
                runs[t][m]["cpu"] += v["cpu"]
                fig = {k: v[k] for k in FIGURES}
                if figures.setdefault((m, t), fig) != fig:
                    raise SystemExit(f"{t} {m}: round {i} gave {fig}, an earlier round {figures[(m, t)]}")
        print(f"round {i + 1} done {time.strftime('%H:%M:%S')} load {load()}", flush=True)
    for m in models:
        same = figures[(m, "base")] == figures[(m, "this")]
        print(f"\n{m}: {figures[(m, 'this')]}\n  the same figures in both checkouts: {same}"
              + ("" if same else f" (base: {figures[(m, 'base')]})"))
        for kind, what in (("wall", "wall s"), ("cpu", "CPU s")):
            for t in trees:
                x = runs[t][m][kind]
                print(f"  {t}: {len(x)} fits, {what} to early stop min / median / max "
                      f"{min(x):.4f} / {statistics.median(x):.4f} / {max(x):.4f}")
            b, n = runs["base"][m][kind], runs["this"][m][kind]
            print(f"  base / this, {what}: minima {min(b) / min(n):.3f}, medians {statistics.median(b) / statistics.median(n):.3f}")
    print(f"end {time.strftime('%H:%M:%S')} load {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
