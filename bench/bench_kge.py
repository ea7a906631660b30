"""Benchmark: bt_robot.kge ANALOGY vs PyKEEN ComplEx (LCWA) on THOR_U, in one run.

Prints, for both and with their ratios: seconds per epoch (PyKEEN as shipped, and with its
per-epoch ``gc.collect()`` switched off), time to early stop, evaluation time and final
filtered test MRR / Hits@10; the thread count per graph size (1 vs 2 threads); and the
cost of (part of) an epoch on a synthetic FB15k-237-sized graph.  Same floats per entity
(ANALOGY dim D = ComplEx dim D/2 complex numbers).  PyKEEN is the ``bench`` extra; without it
only our figures print.  PyKEEN's ComplEx is trained like ours: init std ~0.1 (``xavier_normal_``;
its default std-1 ``normal_`` init does not learn THOR_U), softmax cross-entropy, Adagrad lr 0.1,
batch 128, inverse triples, early stop on validation MRR checked every epoch with patience 5.

``--bf16`` adds, on the large graph, the same batches with ``matmul_precision="bfloat16"``
(the fast path's three matrix products from bfloat16 operands; docs/kge.md, "Mixed precision")
and the mean loss of the timed batches of both; ``--large-only`` skips THOR_U.

    .venv/bin/python bench/bench_kge.py [--dim 200] [--large-batches 20] [--skip-pykeen] [--bf16] [--large-only]
"""

from __future__ import annotations

import argparse
import dataclasses
import random
import sys
import time
import types
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.kge import ContinualLearner, KGEConfig, load_tsv  # noqa: E402
from bt_robot.kge.learner import choose_threads  # noqa: E402
from bt_robot.kge.training import Examples, batch_loss, make_examples  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402


def ours_epoch_seconds(cfg: KGEConfig, train: list, names: list[str], epochs: int = 10) -> float:
    """Seconds per epoch: (time of 1 + epochs epochs - time of 1 epoch) / epochs, so the
    session's set-up and the first (warm-up) epoch are not counted."""
    times = []
    for n in (1, 1 + epochs):
        learner = ContinualLearner(dataclasses.replace(cfg, epochs=n, patience=n + 1, strategy="finetune"))
        learner.add_entities(names)
        t0 = time.perf_counter()
        learner.learn_session(train)
        times.append(time.perf_counter() - t0)
    return (times[1] - times[0]) / epochs


def ours_full(cfg: KGEConfig, train: list, valid: list, test: list, allt: list, names: list[str]) -> dict:
    learner = ContinualLearner(dataclasses.replace(cfg, strategy="finetune"))
    learner.add_entities(names)
    t0 = time.perf_counter()
    r = learner.learn_session(train, valid, allt)
    t_train = time.perf_counter() - t0
    t0 = time.perf_counter()
    m = learner.evaluate(test, allt)
    t_eval = time.perf_counter() - t0
    return {"to_stop": t_train, "epochs": r.epochs_run, "eval": t_eval, "mrr": m.mrr, "hits10": m.hits10}


def pykeen_run(dim: int, seed: int, threads: int, epochs_timing: int = 10, full: bool = True) -> dict:
    import pykeen.training.training_loop as tl
    from pykeen.evaluation import RankBasedEvaluator
    from pykeen.models import ComplEx
    from pykeen.stoppers import EarlyStopper
    from pykeen.training import LCWATrainingLoop
    from pykeen.triples import TriplesFactory

    torch.set_num_threads(threads)
    all_tf = TriplesFactory.from_path(THOR_U_DIR / "all.tsv")
    kw = dict(entity_to_id=all_tf.entity_to_id, relation_to_id=all_tf.relation_to_id)
    # inverse triples: LCWA then trains head and tail prediction, as our reciprocal relations do
    tr = TriplesFactory.from_path(THOR_U_DIR / "train.tsv", create_inverse_triples=True, **kw)
    va = TriplesFactory.from_path(THOR_U_DIR / "valid.tsv", **kw)
    te = TriplesFactory.from_path(THOR_U_DIR / "test.tsv", **kw)

    def new_loop() -> tuple[object, object]:
        # PyKEEN's ComplEx default initialiser is torch's normal_ (std 1 for each real and imaginary
        # part, as in Trouillon et al.): at 100 complex dimensions initial scores have std ~19, the
        # loss saturates and LCWA training stays near chance (test MRR 0.03).  PyKEEN's xavier_normal_
        # gives std ~0.1 per part here, i.e. the same scale as ours (init_scale 0.1).  Loss and
        # optimiser as ours: softmax cross-entropy over all entities ("crossentropy"; with LCWA the
        # targets are all known tails of the query), Adagrad lr 0.1.  Regulariser: ComplEx's
        # default (L2, weight 0.01); an N3-like p=3 one gave about the same MRR.
        model = ComplEx(triples_factory=tr, embedding_dim=dim // 2, loss="crossentropy", random_seed=seed,
                        entity_initializer="xavier_normal_", relation_initializer="xavier_normal_")
        loop = LCWATrainingLoop(model=model, triples_factory=tr, optimizer="adagrad", optimizer_kwargs={"lr": 0.1})
        return model, loop

    out: dict[str, float] = {}
    real_gc = tl.gc
    for label, gc_mod in (("as_shipped", real_gc), ("no_gc", types.SimpleNamespace(collect=lambda *a: 0))):
        tl.gc = gc_mod
        model, loop = new_loop()
        loop.train(triples_factory=tr, num_epochs=1, batch_size=128, use_tqdm=False)  # warm-up
        t0 = time.perf_counter()
        loop.train(triples_factory=tr, num_epochs=1 + epochs_timing, batch_size=128, use_tqdm=False,
                   continue_training=True)
        out[f"epoch_{label}"] = (time.perf_counter() - t0) / epochs_timing
    tl.gc = real_gc
    if not full:
        return out
    # time to early stop (PyKEEN as shipped) with our stopping rule: validation MRR after every
    # epoch, stop after 5 checks without improvement; the stopper reloads the best epoch's weights
    # when it stops.  (EarlyStopper's default metric is Hits@10, its default frequency 10 epochs.)
    # The batch size goes to the evaluator too: after its first check the stopper takes the
    # evaluator's batch_size (None unless set here), and PyKEEN then falls back to 32 on CPU.
    model, loop = new_loop()
    evaluator = RankBasedEvaluator(batch_size=256)
    stopper = EarlyStopper(model=model, evaluator=evaluator, training_triples_factory=tr,
                           evaluation_triples_factory=va, frequency=1, patience=5, relative_delta=0.0,
                           metric="inverse_harmonic_mean_rank", evaluation_batch_size=256)
    t0 = time.perf_counter()
    loop.train(triples_factory=tr, num_epochs=200, batch_size=128, use_tqdm=False, stopper=stopper)
    out["to_stop"] = time.perf_counter() - t0
    out["epochs"] = stopper.best_epoch if stopper.best_epoch is not None else float("nan")
    t0 = time.perf_counter()
    res = evaluator.evaluate(model, te.mapped_triples, additional_filter_triples=[tr.mapped_triples, va.mapped_triples],
                             batch_size=256, use_tqdm=False)
    out["eval"] = time.perf_counter() - t0
    out["mrr"] = float(res.get_metric("both.realistic.inverse_harmonic_mean_rank"))
    out["hits10"] = float(res.get_metric("both.realistic.hits_at_10"))
    return out


def synthetic_graph(n_ent: int, n_rel: int, n_triples: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    # skewed degrees, like a real graph
    h = np.minimum((rng.pareto(1.2, n_triples) * 50).astype(np.int64), n_ent - 1)
    t = rng.integers(0, n_ent, n_triples)
    r = rng.integers(0, n_rel, n_triples)
    return np.unique(np.stack([h, r, t], 1), axis=0)


LARGE = (14541, 237, 272115)  # entities, relations, triples: FB15k-237's sizes


def large_data(cfg: KGEConfig) -> tuple[np.ndarray, Examples]:
    """The FB15k-237-sized random graph and its training examples, built once for every timed run."""
    trip = synthetic_graph(*LARGE)
    return trip, make_examples(trip, LARGE[1], cfg.training == "kvsall")


def large_epoch(cfg: KGEConfig, batches: int, threads: int, data: tuple[np.ndarray, Examples],
                direct: bool = True, losses: list[float] | None = None) -> tuple[float, int, int]:
    """(seconds per batch, batches per epoch, n triples) on ``data`` (:func:`large_data`), each
    call from the same fresh model and optimiser (``losses``: each batch's loss appended).

    ``direct``: the path ``train()`` takes without a penalty (kge/fast.py: hand-written gradient
    straight into the fused Adagrad kernel, no autograd graph, its buffers kept across batches
    as ``train()`` keeps them; ``cfg.matmul_precision`` applies); else the reference, the plain
    autograd path (``KGEConfig.fast=False``: ``batch_loss`` + ``backward()`` + ``step()`` of the
    same fused optimiser)."""
    from bt_robot.kge import fast
    from bt_robot.kge.learner import _make_optimiser
    from bt_robot.kge.models.analogy import Analogy
    from bt_robot.kge.training import _fast_inputs

    torch.set_num_threads(threads)
    trip, ex = data
    g = torch.Generator().manual_seed(0)
    model = Analogy(LARGE[0], LARGE[1], cfg.dim, True, cfg.init_scale, g)
    opt = _make_optimiser(cfg, model.parameters())
    step = opt.step_with if direct else None
    bs = 1000
    perm = torch.randperm(len(ex), generator=g)
    lcfg = dataclasses.replace(cfg, batch_size=bs, fast=direct)
    work: dict = {}
    low = fast.MATMUL_DTYPES[cfg.matmul_precision]
    t0 = time.perf_counter()
    for b in range(batches):
        idx = perm[b * bs:(b + 1) * bs]
        if step is not None:
            value, saved = fast.all_entities_ce(*_fast_inputs(model, ex, idx, lcfg), None, work, low)
            step(list(fast.all_entities_ce_grads(saved)))
            if losses is not None:
                losses.append(float(value))
            continue
        loss = batch_loss(model, ex, idx, lcfg, g)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if losses is not None:
            losses.append(loss.item())
    return (time.perf_counter() - t0) / batches, (len(ex) + bs - 1) // bs, trip.shape[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--large-batches", type=int, default=20, help="batches of 1000 timed on the large graph")
    ap.add_argument("--skip-pykeen", action="store_true")
    ap.add_argument("--bf16", action="store_true", help="also time the large graph with matmul_precision=bfloat16")
    ap.add_argument("--large-only", action="store_true", help="only the large synthetic graph (no THOR_U)")
    args = ap.parse_args()
    if args.large_only:
        large(args)
        return 0
    tr, va, te, al = (load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test", "all"))
    names = sorted({x for h, _, t in al for x in (h, t)})
    base = KGEConfig(dim=args.dim, seed=args.seed)
    print(f"THOR_U: {len(names)} entities, {len(tr)} train triples; ANALOGY dim {args.dim} "
          f"(= ComplEx {args.dim // 2} complex), torch {torch.__version__}, {torch.get_num_threads()} threads available")
    # the first training at a thread count pays first-call costs in its 1-epoch run, which the
    # difference then subtracts (seen as 0.8, -1.0 and -257 ms/epoch): one untimed call at each first
    for th in (1, 2):
        ours_epoch_seconds(dataclasses.replace(base, threads=th), tr, names, epochs=1)
    per_thread = {}
    for th in (1, 2):
        per_thread[th] = ours_epoch_seconds(dataclasses.replace(base, threads=th), tr, names)
        print(f"  ours, {th} thread(s): {per_thread[th] * 1000:.1f} ms/epoch")
    for training in ("1n", "kvsall"):  # the fast path against its reference, the plain autograd path
        c = dataclasses.replace(base, threads=1, training=training)
        f, r = ours_epoch_seconds(c, tr, names), ours_epoch_seconds(dataclasses.replace(c, fast=False), tr, names)
        print(f"  ours {training}, 1 thread: fast path {f * 1000:.1f} ms/epoch, autograd reference (KGEConfig.fast=False) "
              f"{r * 1000:.1f} ms/epoch: fast / reference {f / r:.2f}x")
    best_th = min(per_thread, key=per_thread.get)
    print(f"  -> {best_th} thread(s) faster on THOR_U (KGEConfig(threads=0) picks "
          f"{choose_threads(base, len(names))} thread(s) here)")
    cfg = dataclasses.replace(base, threads=best_th)
    ours = ours_full(cfg, tr, va, te, al, names)
    ours["epoch"] = per_thread[best_th]
    ours["epoch_kvsall"] = ours_epoch_seconds(dataclasses.replace(cfg, training="kvsall"), tr, names)
    kv = ours_full(dataclasses.replace(cfg, training="kvsall"), tr, va, te, al, names)
    print(f"  ours KvsAll: {ours['epoch_kvsall'] * 1000:.1f} ms/epoch, early stop after {kv['epochs']} epochs in "
          f"{kv['to_stop']:.2f} s, test MRR {kv['mrr']:.4f} Hits@10 {kv['hits10']:.4f}")
    if args.bf16:
        c16 = dataclasses.replace(cfg, training="kvsall", matmul_precision="bfloat16")
        ours["epoch_kvsall_bf16"] = ours_epoch_seconds(c16, tr, names)
        kv16 = ours_full(c16, tr, va, te, al, names)
        print(f"  ours KvsAll, matmul_precision=bfloat16: {ours['epoch_kvsall_bf16'] * 1000:.1f} ms/epoch "
              f"(float32 / bfloat16 {ours['epoch_kvsall'] / ours['epoch_kvsall_bf16']:.2f}x), early stop after "
              f"{kv16['epochs']} epochs in {kv16['to_stop']:.2f} s, test MRR {kv16['mrr']:.4f} Hits@10 {kv16['hits10']:.4f}")
    print(f"  ours: {ours['epoch'] * 1000:.1f} ms/epoch, early stop after {ours['epochs']} epochs in "
          f"{ours['to_stop']:.2f} s, eval {ours['eval'] * 1000:.1f} ms, test MRR {ours['mrr']:.4f} Hits@10 {ours['hits10']:.4f}")
    if not args.skip_pykeen:
        try:
            import pykeen  # noqa: F401
        except ImportError:
            print("  PyKEEN not installed (pip install -e '.[bench]'): no comparison")
        else:
            pk = {th: pykeen_run(args.dim, args.seed, th, full=False) for th in (1, 2)}
            for th, v in pk.items():
                print(f"  PyKEEN ComplEx LCWA, {th} thread(s): {v['epoch_as_shipped'] * 1000:.1f} ms/epoch as shipped, "
                      f"{v['epoch_no_gc'] * 1000:.1f} ms/epoch without gc.collect()")
            pth = 2 if pk[2]["epoch_no_gc"] < pk[1]["epoch_no_gc"] else 1
            p = pykeen_run(args.dim, args.seed, pth)
            # the fastest PyKEEN epoch timings measured in this run (favours PyKEEN)
            for k in ("epoch_as_shipped", "epoch_no_gc"):
                p[k] = min(p[k], pk[pth][k])
            print(f"  PyKEEN ComplEx LCWA ({pth} thread(s)): early stop (best epoch {p['epochs']}) in {p['to_stop']:.2f} s, "
                  f"eval {p['eval'] * 1000:.1f} ms, test MRR {p['mrr']:.4f} Hits@10 {p['hits10']:.4f}")
            print("\n| measure | ours | PyKEEN | PyKEEN / ours |\n|---|---:|---:|---:|")
            rows = [("s/epoch, ours 1-N (default) vs PyKEEN as shipped", ours["epoch"], p["epoch_as_shipped"]),
                    ("s/epoch, ours 1-N (default) vs PyKEEN without gc.collect", ours["epoch"], p["epoch_no_gc"]),
                    ("s/epoch, ours KvsAll (= LCWA work) vs PyKEEN as shipped", ours["epoch_kvsall"], p["epoch_as_shipped"]),
                    ("s/epoch, ours KvsAll (= LCWA work) vs PyKEEN without gc.collect", ours["epoch_kvsall"],
                     p["epoch_no_gc"]),
                    ("s to early stop", ours["to_stop"], p["to_stop"]),
                    *([("s/epoch, ours KvsAll bfloat16 products vs PyKEEN without gc.collect",
                        ours["epoch_kvsall_bf16"], p["epoch_no_gc"])] if args.bf16 else []),
                    ("s evaluation (test, filtered)", ours["eval"], p["eval"])]
            for name, a, b in rows:
                print(f"| {name} | {a:.4f} | {b:.4f} | {b / a:.1f}x |")
            print(f"| test MRR | {ours['mrr']:.4f} | {p['mrr']:.4f} | |")
            print(f"| test Hits@10 | {ours['hits10']:.4f} | {p['hits10']:.4f} | |")
    if args.large_batches > 0:
        large(args)
    return 0


def large(args: argparse.Namespace) -> None:
    """The large synthetic graph's part: seconds per batch of the fast path and its autograd
    reference, 1 and 2 threads (and, with ``--bf16``, the fast path from bfloat16 operands)."""
    base = KGEConfig(dim=args.dim, seed=args.seed)
    print(f"\nsynthetic FB15k-237-sized graph (14,541 entities, 237 relations), dim {args.dim}, batches of 1000, "
          f"torch {torch.__version__}:")
    data = large_data(base)
    for th in (1, 2):
        l32: list[float] = []
        spb, nb, nt = large_epoch(base, args.large_batches, th, data, losses=l32)
        ag, _, _ = large_epoch(base, args.large_batches, th, data, direct=False)
        print(f"  {th} thread(s): {spb:.3f} s/batch x {nb} batches ({nt:,} triples, both directions) "
              f"= {spb * nb:.0f} s per epoch (timed {args.large_batches} batches; the path training takes); "
              f"autograd reference (fast=False): {ag:.3f} s/batch; fast / reference {spb / ag:.2f}x", flush=True)
        if args.bf16:
            l16: list[float] = []
            bf, _, _ = large_epoch(dataclasses.replace(base, matmul_precision="bfloat16"), args.large_batches, th,
                                   data, losses=l16)
            print(f"  {th} thread(s), matmul_precision=bfloat16: {bf:.3f} s/batch = {bf * nb:.0f} s per epoch; "
                  f"float32 / bfloat16 {spb / bf:.2f}x; mean loss of the {len(l16)} timed batches "
                  f"{np.mean(l32):.5f} (float32) vs {np.mean(l16):.5f} (bfloat16), last batch "
                  f"{l32[-1]:.5f} vs {l16[-1]:.5f}", flush=True)


if __name__ == "__main__":
    random.seed(0)
    sys.exit(main())
