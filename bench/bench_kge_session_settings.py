"""The robot's session settings (``run.session_validation``, ``run.session_epochs``, the warm
patience) compared on THOR_U *validation* only, on seeds that report nothing.

A stand-in for a robot run's sessions, cheaper than runs: THOR_U's 6-session protocol split by
entity (seeds ``--seeds``), learnt with the robot's embedding settings (``KGEConfig`` defaults,
as ``builders.robot_kge_config`` makes them, epochs from the setting).  THOR_U's valid split is
cut in two by a stable hash of each triple: half A plays the robot's prior validation (early
stopping, ``session_validation = "prior"``; "none" trains a fixed number of epochs, validating
on nothing), half B scores: the average MRR over seen sessions of B's per-session parts.  The
test split is never read.

    .venv/bin/python bench/bench_kge_session_settings.py [--seeds 0,1] [--out FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.experiments.sessions import Session, run_protocol, split_sessions  # noqa: E402
from bt_robot.kge import KGEConfig, load_tsv  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402
from bt_robot.stable import stable_fraction  # noqa: E402

# (session_validation, epochs, warm_patience): the robot's current setting first
SETTINGS = [("prior", 40, 2), ("prior", 20, 2), ("prior", 60, 2), ("prior", 40, 3), ("prior", 40, 5),
            ("none", 10, 2), ("none", 20, 2), ("none", 40, 2), ("none", 60, 2)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--seeds", default="0,1", help="split and training seeds (never 10-19)")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    if any(10 <= s <= 19 for s in seeds):
        raise SystemExit(f"--seeds {args.seeds}: 10-19 are the reporting seeds")
    torch.set_num_threads(1)
    tr, va, te = (load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test"))
    filt = tr + va + te
    rows = []
    print("| session_validation | epochs | warm patience | valid-B avg MRR seen (per seed) | mean | epochs run / session | s / session |")
    print("|---|---:|---:|---|---:|---:|---:|")
    for validation, epochs, warm_patience in SETTINGS:
        per, ep, secs = [], [], []
        for seed in seeds:
            sessions, _, _ = split_sessions(tr, va, te, 6, "entities", seed)
            half = [Session(s.train, [t for t in s.valid if stable_fraction("|".join(t)) < 0.5],
                            [t for t in s.valid if stable_fraction("|".join(t)) >= 0.5]) for s in sessions]
            if validation == "none":
                half = [Session(s.train, [], s.test) for s in half]
            cfg = dataclasses.replace(KGEConfig(), seed=seed, epochs=epochs, warm_patience=warm_patience,
                                      valid_scope="seen" if validation == "prior" else "session")
            t0 = time.perf_counter()
            res = run_protocol(half, cfg, filt)
            secs.append((time.perf_counter() - t0) / len(half))
            per.append(res.metrics()["avg_mrr_seen"])
            ep.append(sum(s.epochs_run for s in res.sessions) / len(res.sessions))
        mean = sum(per) / len(per)
        rows.append({"session_validation": validation, "epochs": epochs, "warm_patience": warm_patience,
                     "per_seed": per, "mean": mean, "epochs_per_session": sum(ep) / len(ep),
                     "seconds_per_session": sum(secs) / len(secs)})
        print(f"| {validation} | {epochs} | {warm_patience} | {', '.join(f'{x:.4f}' for x in per)} | {mean:.4f} | "
              f"{rows[-1]['epochs_per_session']:.1f} | {rows[-1]['seconds_per_session']:.2f} |", flush=True)
    if args.out:
        args.out.write_text(json.dumps({"seeds": seeds, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
