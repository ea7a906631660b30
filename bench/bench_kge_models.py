"""Benchmark: every registered model against PyKEEN's same model on THOR_U, side by side, in one run.

Per model: test filtered MRR and Hits@10 (both sides, realistic ties), seconds to early stop and
seconds per epoch, 2 threads (``--threads``).  The same data (train / valid / test, inverse
triples / reciprocal relations), 200 floats per entity (ComplEx: 100 complex numbers; ANALOGY
is PyKEEN's AutoSF with ANALOGY's six block coefficients, 4 blocks of 50), softmax
cross-entropy, Adagrad lr 0.1, batch 128, early stop on validation MRR checked every epoch with
patience 5, the best epoch kept.  Ours trains 1-N (the default) and KvsAll (the same work as
PyKEEN's LCWA, per query all known answers); PyKEEN trains LCWA with its own default
regulariser per model and ``xavier_normal_`` initialisation (its defaults do not all learn
THOR_U, see bench/bench_kge.py).  Neither side is tuned here: both take these shared settings.
PyKEEN is the ``bench`` extra; without it only our figures print.

    .venv/bin/python bench/bench_kge_models.py [--threads 2] [--skip-pykeen]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import types
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.kge import ContinualLearner, KGEConfig, load_tsv  # noqa: E402
from bt_robot.kge.models import MODEL_NAMES  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402

ANALOGY_COEFFICIENTS = [(0, 0, 0, 1), (1, 1, 1, 1), (2, 2, 2, 1), (2, 3, 3, 1), (3, 2, 3, 1), (3, 3, 2, -1)]


def ours(cfg: KGEConfig, splits: dict[str, list], names: list[str]) -> dict[str, float]:
    """Seconds to early stop, seconds per epoch (over the epochs run), test MRR and Hits@10."""
    learner = ContinualLearner(cfg)
    learner.add_entities(names)
    filt = splits["train"] + splits["valid"] + splits["test"]
    t0 = time.perf_counter()
    res = learner.learn_session(splits["train"], splits["valid"], filt)
    to_stop = time.perf_counter() - t0
    m = learner.evaluate(splits["test"], filt)
    return {"to_stop": to_stop, "epoch": to_stop / max(res.epochs_run, 1), "epochs": res.epochs_run,
            "mrr": m.mrr, "hits10": m.hits10}


def pykeen_model(name: str, tf: object, seed: int) -> object:
    """PyKEEN's model of our ``name``, 200 floats per entity, xavier_normal_ initialised."""
    from pykeen import models

    init = {"entity_initializer": "xavier_normal_", "relation_initializer": "xavier_normal_"}
    common = {"triples_factory": tf, "loss": "crossentropy", "random_seed": seed}
    if name == "analogy":
        return models.AutoSF(embedding_dim=50, num_components=4, coefficients=ANALOGY_COEFFICIENTS,
                             embedding_kwargs={"initializer": "xavier_normal_"}, **common)
    cls = {"complex": models.ComplEx, "distmult": models.DistMult, "rescal": models.RESCAL}[name]
    return cls(embedding_dim=100 if name == "complex" else 200, **init, **common)


def pykeen_run(name: str, seed: int) -> dict[str, float]:
    """PyKEEN LCWA to early stop, its seconds per epoch (without its per-epoch gc.collect()), test figures."""
    import pykeen.training.training_loop as tl
    from pykeen.evaluation import RankBasedEvaluator
    from pykeen.stoppers import EarlyStopper
    from pykeen.training import LCWATrainingLoop
    from pykeen.triples import TriplesFactory

    all_tf = TriplesFactory.from_path(THOR_U_DIR / "all.tsv")
    kw = dict(entity_to_id=all_tf.entity_to_id, relation_to_id=all_tf.relation_to_id)
    tr = TriplesFactory.from_path(THOR_U_DIR / "train.tsv", create_inverse_triples=True, **kw)
    va = TriplesFactory.from_path(THOR_U_DIR / "valid.tsv", **kw)
    te = TriplesFactory.from_path(THOR_U_DIR / "test.tsv", **kw)
    real_gc = tl.gc
    tl.gc = types.SimpleNamespace(collect=lambda *a: 0)
    try:
        model = pykeen_model(name, tr, seed)
        loop = LCWATrainingLoop(model=model, triples_factory=tr, optimizer="adagrad", optimizer_kwargs={"lr": 0.1})
        evaluator = RankBasedEvaluator(batch_size=256)
        stopper = EarlyStopper(model=model, evaluator=evaluator, training_triples_factory=tr,
                               evaluation_triples_factory=va, frequency=1, patience=5, relative_delta=0.0,
                               metric="inverse_harmonic_mean_rank", evaluation_batch_size=256)
        t0 = time.perf_counter()
        losses = loop.train(triples_factory=tr, num_epochs=200, batch_size=128, use_tqdm=False, stopper=stopper)
        to_stop = time.perf_counter() - t0
        res = evaluator.evaluate(model, te.mapped_triples, additional_filter_triples=[tr.mapped_triples, va.mapped_triples],
                                 batch_size=256, use_tqdm=False)
    finally:
        tl.gc = real_gc
    n = max(len(losses), 1)
    return {"to_stop": to_stop, "epoch": to_stop / n, "epochs": n,
            "mrr": float(res.get_metric("both.realistic.inverse_harmonic_mean_rank")),
            "hits10": float(res.get_metric("both.realistic.hits_at_10"))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-pykeen", action="store_true")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    splits = {s: load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test")}
    names = sorted({x for h, _, t in load_tsv(THOR_U_DIR / "all.tsv") for x in (h, t)})
    have_pykeen = False
    if not args.skip_pykeen:
        try:
            import pykeen  # noqa: F401
            have_pykeen = True
        except ImportError:
            print("PyKEEN not installed (pip install -e '.[bench]'): our figures only")
    print(f"THOR_U, {args.threads} threads, seed {args.seed}, 200 floats per entity, torch {torch.__version__}")
    print("\n| model | run | test MRR | test Hits@10 | s to early stop (epochs) | s per epoch | PyKEEN / ours, s per epoch |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for name in MODEL_NAMES:
        base = KGEConfig(model=name, dim=200, threads=args.threads, seed=args.seed, strategy="finetune")
        rows = {f"ours {t}": ours(dataclasses.replace(base, training=t), splits, names) for t in ("1n", "kvsall")}
        if have_pykeen:
            rows["PyKEEN LCWA"] = pykeen_run(name, args.seed)
        for run, r in rows.items():
            ratio = f"{rows['PyKEEN LCWA']['epoch'] / r['epoch']:.1f}x" if have_pykeen and run.startswith("ours") else ""
            print(f"| {name} | {run} | {r['mrr']:.3f} | {r['hits10']:.3f} | {r['to_stop']:.2f} ({r['epochs']}) | "
                  f"{r['epoch'] * 1000:.1f} ms | {ratio} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
