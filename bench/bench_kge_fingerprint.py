"""A fingerprint of training, to show a speed-up changes no result: every listed configuration
trains three THOR_U sessions (replay + distillation merged, the default strategy, unless the
configuration says otherwise) and the final parameters, losses, validation MRRs and optimiser
state are saved; ``compare`` says, per configuration, whether two fingerprints are identical
bit for bit.  Run ``write`` from two checkouts (each imports its own ``bt_robot``), then compare:

    .venv/bin/python bench/bench_kge_fingerprint.py write /tmp/before.pt     # in the old checkout
    .venv/bin/python bench/bench_kge_fingerprint.py write /tmp/after.pt      # in the new one
    .venv/bin/python bench/bench_kge_fingerprint.py compare /tmp/before.pt /tmp/after.pt
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.kge import ContinualLearner, KGEConfig, load_tsv  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402

CONFIGS: dict[str, dict[str, Any]] = {
    "default": {}, "kvsall": {"training": "kvsall"}, "kvsall_ls": {"training": "kvsall", "label_smoothing": 0.1},
    "1n_ls": {"label_smoothing": 0.1, "reg_weight": 0.05}, "complex": {"model": "complex"},
    "distmult_kv": {"model": "distmult", "training": "kvsall"}, "batchdistill": {"distill_mode": "batch"},
    "noreg": {"regulariser": "none"}, "neg": {"training": "negative", "loss": "bce"},
    "neg_ce": {"training": "negative"}, "neg_l2": {"training": "negative", "regulariser": "l2", "loss": "bce"},
    "neg_norec": {"training": "negative", "reciprocal": False}, "ewc": {"strategy": "replay+ewc"},
    "rescal": {"model": "rescal", "dim": 32}, "rescal_kv": {"model": "rescal", "dim": 32, "training": "kvsall"},
    "adam": {"optimiser": "adam", "lr": 0.01},
}


def write(out: Path, names: list[str]) -> None:
    """Train each configuration (dim 64 unless set, 4 epochs a session, 1 thread, seed 3) and save the fingerprint."""
    torch.set_num_threads(1)
    train, valid = load_tsv(THOR_U_DIR / "train.tsv"), load_tsv(THOR_U_DIR / "valid.tsv")
    parts = [train[i::3] for i in range(3)]
    result = {}
    for name in names:
        kw = {"dim": 64, **CONFIGS[name]}
        learner = ContinualLearner(KGEConfig(epochs=4, patience=50, warm_patience=50, threads=1, seed=3, **kw))
        trace: list[Any] = []
        for i, part in enumerate(parts):
            res = learner.learn_session(part + (parts[i - 1][:50] if i else []), valid[:60])
            trace += [res.loss, res.valid_mrr]
        result[name] = {"trace": trace, "params": {n: p.detach().clone() for n, p in learner.model.named_parameters()},
                        "optimiser": learner.optimiser.state_dict()}
        print(f"{name}: last loss {trace[-2][-1]:.10f}", flush=True)
    torch.save(result, out)


def same(a: Any, b: Any) -> bool:
    """Bit-for-bit equality of nested tensors, dicts, lists and numbers."""
    if torch.is_tensor(a):
        return torch.is_tensor(b) and a.dtype == b.dtype and a.shape == b.shape and torch.equal(a, b)
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return bool(a == b)


def compare(a: Path, b: Path) -> int:
    """Print IDENTICAL or DIFFERENT per configuration of both files; 1 if any differs."""
    fa, fb = torch.load(a, weights_only=False), torch.load(b, weights_only=False)
    differ = 0
    for name in fa:
        if name not in fb:
            continue
        ok = same(fa[name], fb[name])
        differ += not ok
        last = f" (last loss {fa[name]['trace'][-2][-1]:.10f} vs {fb[name]['trace'][-2][-1]:.10f})" if not ok else ""
        print(f"{name}: {'IDENTICAL' if ok else 'DIFFERENT'}{last}")
    return int(differ > 0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    sub = ap.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("write", allow_abbrev=False)
    w.add_argument("out", type=Path)
    w.add_argument("--configs", default=",".join(CONFIGS), help=f"comma-separated, of {', '.join(CONFIGS)}")
    c = sub.add_parser("compare", allow_abbrev=False)
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = ap.parse_args()
    if args.cmd == "write":
        names = [n for n in args.configs.split(",") if n]
        unknown = [n for n in names if n not in CONFIGS]
        if unknown:
            raise SystemExit(f"--configs: unknown {unknown}; known: {', '.join(CONFIGS)}")
        write(args.out, names)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
