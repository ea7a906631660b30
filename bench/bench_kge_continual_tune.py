"""The continual defaults chosen on the *validation* matrices of THOR_U's 6-session protocol.

The protocol of ``bt-robot experiment sessions --dataset thor_u --split entity --sessions 6``
(the default strategy, ``replay+distill``), with every session's *test* split replaced by its
validation split: after each session the validation triples of every seen session are ranked,
and a setting is scored by the mean over ``--seeds`` of the average MRR over seen sessions of
that validation matrix.  The test splits are never read.  An Optuna study (TPE, seeded) of
``--trials`` trials over replay_per_epoch, cl_weight, warm_patience and warm_batch_size; trial 0
is the current default (``KGEConfig``), so the study reports the default's own validation score
beside the best.  Seeds are split and training seeds; the default ``--seeds 0,1`` are tuning
seeds (the figures in docs/kge.md are reported on seeds 10-19, which this never reads).

    .venv/bin/python bench/bench_kge_continual_tune.py [--trials 12] [--seeds 0,1] [--out FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.experiments.sessions import Session, run_protocol, split_sessions  # noqa: E402
from bt_robot.kge import KGEConfig, load_tsv  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402

SPACE: dict[str, tuple[str, tuple[Any, ...]]] = {
    "replay_per_epoch": ("choice", (300, 600, 1200)),
    "cl_weight": ("log", (0.25, 4.0)),
    "warm_patience": ("choice", (1, 2, 3)),
    "warm_batch_size": ("choice", (128, 256)),
}


def valid_sessions(seed: int) -> list[Session]:
    """THOR_U cut into 6 sessions by entity (seed ``seed``), each session's test split its validation split."""
    tr, va, te = (load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test"))
    sessions, _, _ = split_sessions(tr, va, te, 6, "entities", seed)
    return [Session(s.train, s.valid, list(s.valid)) for s in sessions]


def score(params: dict[str, Any], seeds: list[int], data: dict[int, list[Session]],
          filt: list) -> tuple[float, list[float]]:
    """Mean over seeds of the validation matrix's average MRR over seen sessions, and each seed's."""
    per = []
    for seed in seeds:
        cfg = dataclasses.replace(KGEConfig(), seed=seed, **params)
        per.append(run_protocol(data[seed], cfg, filt).metrics()["avg_mrr_seen"])
    return sum(per) / len(per), per


def main() -> int:
    import optuna

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--trials", type=int, default=12)
    ap.add_argument("--seeds", default="0,1", help="tuning seeds, comma-separated (never 10-19)")
    ap.add_argument("--sampler-seed", type=int, default=0)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    if any(10 <= s <= 19 for s in seeds):
        raise SystemExit(f"--seeds {args.seeds}: 10-19 are the reporting seeds; tune on others")
    torch.set_num_threads(1)
    filt = [t for s in ("train", "valid", "test") for t in load_tsv(THOR_U_DIR / f"{s}.tsv")]
    data = {s: valid_sessions(s) for s in seeds}
    default = {k: getattr(KGEConfig(), k) for k in SPACE}
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows: list[dict[str, Any]] = []

    def objective(trial: Any) -> float:
        params: dict[str, Any] = {}
        for name, (kind, v) in SPACE.items():
            params[name] = (trial.suggest_categorical(name, list(v)) if kind == "choice"
                            else trial.suggest_float(name, v[0], v[1], log=kind == "log"))
        t0 = time.perf_counter()
        mean, per = score(params, seeds, data, filt)
        rows.append({"number": trial.number, "params": params, "valid_avg_mrr_seen": mean, "per_seed": per,
                     "seconds": round(time.perf_counter() - t0, 1)})
        print(f"trial {trial.number:2d}: valid avg MRR over seen {mean:.4f} {[round(x, 4) for x in per]} "
              f"{params} ({rows[-1]['seconds']} s)", flush=True)
        return mean

    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=args.sampler_seed))
    study.enqueue_trial(default)
    study.optimize(objective, n_trials=args.trials)
    best = max(rows, key=lambda r: r["valid_avg_mrr_seen"])
    print(f"\ndefault {default}: {rows[0]['valid_avg_mrr_seen']:.4f}\n"
          f"best (trial {best['number']}) {best['params']}: {best['valid_avg_mrr_seen']:.4f}")
    if args.out:
        args.out.write_text(json.dumps({"seeds": seeds, "trials": rows, "default": default, "best": best,
                                        "space": {k: list(v[1]) for k, v in SPACE.items()},
                                        "selected_on": "valid matrices' avg MRR over seen sessions"}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
