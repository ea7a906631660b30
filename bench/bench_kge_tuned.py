"""Benchmark: bt-robot's models against PyKEEN's same model on THOR_U, *both tuned* the same way.

Each side gets the same Optuna study: TPE sampler seeded (``--sampler-seed``), ``--trials`` trials,
each trained with seed ``--seed`` to early stop on the validation split (filtered MRR, checked
every epoch, patience 5, the best epoch kept) and scored by that validation MRR; the test split
is read once, for the chosen trial's model only.  The shared space: Adagrad lr [0.01, 0.5] (log),
N3 weight [1e-4, 0.1] (log), batch {64, 128, 256}, label smoothing [0, 0.2]; fixed: 200 floats
per entity (ComplEx: 100 complex numbers), softmax cross-entropy, inverse triples / reciprocal
relations.  Ours trains KvsAll, PyKEEN trains LCWA (the same work: per (h, r) query every known
tail), with PyKEEN's ``LpRegularizer(p=3)`` (its N3, normalised by its own convention) and
``xavier_normal_`` initialisation; PyKEEN's per-epoch ``gc.collect()`` is switched off.
PyKEEN has no ANALOGY: our ANALOGY is set against PyKEEN's ComplEx (its study is run once).

Printed per model: the chosen setting, its valid MRR, test MRR and Hits@10, seconds to early
stop (the chosen trial's training: its run in the study and ``--stop-repeats`` more runs of its
setting after the studies, ours and PyKEEN's in turn, the fastest kept; each run gives the same
model, the same epochs) and the same fits' CPU seconds (the process's ``time.process_time``, every
thread's: on a shared machine the other jobs add to wall time by taking the core, not to this; they
still slow the core's work by sharing it and its caches), and seconds per epoch at the same work: ``--epoch-runs``
epochs of each side at batch 128 without evaluation, one training call from a fresh model (its
set-up counted in), after a 1-epoch warm-up call; the call is repeated ``--epoch-repeats``
times, ours and PyKEEN's in turn, and each side's fastest call is kept (as ``timeit`` does: on a
shared machine the other jobs only ever add time).  ``--epoch-only`` skips the studies and
prints the per-epoch table alone.

``--choose`` is how each side's setting is chosen, on validation only, the same rule on both
sides (:data:`RULES`): ``best`` (the default) the highest valid MRR; ``1se`` the one-standard-error
rule, the trial that trains the fewest batches to early stop among those within one standard
error of the highest valid MRR.  Each trial's valid MRR is printed with its standard error.

    .venv/bin/python bench/bench_kge_tuned.py [--models analogy,complex] [--trials 8] [--threads 2] [--choose 1se] [--out FILE]
    .venv/bin/python bench/bench_kge_tuned.py --epoch-only --models analogy,complex,distmult,rescal --threads 1
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bt_robot.kge import ContinualLearner, KGEConfig, load_tsv  # noqa: E402
from bt_robot.paths import THOR_U_DIR  # noqa: E402

SPACE = {"lr": ("log", (0.01, 0.5)), "reg_weight": ("log", (1e-4, 0.1)),
         "batch_size": ("choice", (64, 128, 256)), "label_smoothing": ("float", (0.0, 0.2))}
PYKEEN_MODEL = {"analogy": "complex", "complex": "complex", "distmult": "distmult", "rescal": "rescal"}


def suggest(trial: Any) -> dict[str, Any]:
    """One point of :data:`SPACE` from an Optuna trial."""
    out: dict[str, Any] = {}
    for name, (kind, v) in SPACE.items():
        if kind == "choice":
            out[name] = trial.suggest_categorical(name, list(v))
        else:
            out[name] = trial.suggest_float(name, v[0], v[1], log=kind == "log")
    return out


RULES = ("best", "1se")
"""How a study's setting is chosen, on validation only (``--choose``): ``best``, the trial of the
highest valid MRR (the first of equal ones); ``1se``, the one-standard-error rule (Hastie,
Tibshirani and Friedman, *The Elements of Statistical Learning*, 2nd ed., section 7.10): among
the trials whose valid MRR is at least the best trial's minus one standard error of it (the
standard deviation of that trial's valid reciprocal ranks, both sides, over the square root of
their count), the one that trains the fewest batches to early stop (:func:`batches`; then the
higher valid MRR, then the earlier trial)."""


def batches(epochs: int, batch_size: int, n_queries: int) -> int:
    """Training batches to early stop: ``epochs`` of ``ceil(n_queries / batch_size)`` (KvsAll and
    LCWA both train one example per distinct (entity, query relation) pair of the train split)."""
    return epochs * math.ceil(n_queries / batch_size)


def n_train_queries(train: list[tuple[str, str, str]]) -> int:
    """The distinct (h, r) and (t, r^-1) queries of ``train``: KvsAll's examples, PyKEEN's LCWA instances."""
    return len({(h, r) for h, r, _ in train}) + len({(t, r) for _, r, t in train})


def rr_se(ranks: np.ndarray) -> float:
    """The standard error of the MRR of ``ranks``: the reciprocal ranks' standard deviation
    (ddof 1) over the square root of their count."""
    rr = 1.0 / np.asarray(ranks, dtype=np.float64)
    return float(rr.std(ddof=1) / math.sqrt(rr.size))


def choose(fits: list[dict[str, Any]], rule: str, n_queries: int) -> dict[str, Any]:
    """The chosen fit of a study by ``rule`` (:data:`RULES`), from each fit's valid MRR, its
    standard error, epochs and batch size: validation only; the chosen one gets ``floor`` (the
    rule's least valid MRR) and ``best_number`` (the trial of the highest valid MRR)."""
    best = fits[0]
    for f in fits[1:]:
        if f["valid_mrr"] > best["valid_mrr"]:
            best = f
    if rule == "best":
        return {**best, "floor": best["valid_mrr"], "best_number": best["number"]}
    floor = best["valid_mrr"] - best["valid_se"]
    within = [f for f in fits if f["valid_mrr"] >= floor]
    pick = min(within, key=lambda f: (batches(f["epochs"], f["params"]["batch_size"], n_queries),
                                      -f["valid_mrr"], f["number"]))
    return {**pick, "floor": floor, "best_number": best["number"]}


def study(fit: Callable[[dict[str, Any]], dict[str, Any]], trials: int, sampler_seed: int,
          tag: str, rule: str = "best", n_queries: int = 0) -> dict[str, Any]:
    """Run ``trials`` fits proposed by a seeded TPE sampler (each scored by its valid MRR, every
    fit's model kept); the setting chosen by ``rule`` (:func:`choose`)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows: list[dict[str, Any]] = []
    fits: list[dict[str, Any]] = []

    def objective(trial: Any) -> float:
        params = suggest(trial)
        r = fit(params)
        rows.append({"number": trial.number, "params": params, "valid_mrr": r["valid_mrr"],
                     "valid_se": r["valid_se"], "epochs": r["epochs"], "seconds": round(r["to_stop"], 3),
                     "batches": batches(r["epochs"], params["batch_size"], n_queries) if n_queries else None})
        print(f"  {tag} trial {trial.number}: valid MRR {r['valid_mrr']:.4f} ± {r['valid_se']:.4f} ({r['epochs']} "
              f"epochs, {r['to_stop']:.1f} s) {params}", flush=True)
        fits.append({**r, "params": params, "number": trial.number})
        return float(r["valid_mrr"])

    s = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=sampler_seed))
    s.optimize(objective, n_trials=trials)
    best = choose(fits, rule, n_queries)
    print(f"  {tag}: chosen by rule {rule!r}: trial {best['number']} (the highest valid MRR: trial "
          f"{best['best_number']}; the rule's least valid MRR {best['floor']:.4f})", flush=True)
    return {"trials": rows, "best": best}


class Ours:
    """bt-robot's learner on THOR_U, KvsAll."""

    def __init__(self, model: str, threads: int, seed: int, precision: str = "float32") -> None:
        self.model, self.threads, self.seed, self.precision = model, threads, seed, precision
        self.splits = {s: load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test")}
        self.names = sorted({x for h, _, t in load_tsv(THOR_U_DIR / "all.tsv") for x in (h, t)})
        self.filt = self.splits["train"] + self.splits["valid"] + self.splits["test"]

    def config(self, params: dict[str, Any], **over: Any) -> KGEConfig:
        """The config of one trial."""
        return KGEConfig(model=self.model, dim=200, threads=self.threads, seed=self.seed, strategy="finetune",
                         training="kvsall", matmul_precision=self.precision, **{**params, **over})

    def fit(self, params: dict[str, Any]) -> dict[str, Any]:
        """Train to early stop on valid; valid MRR, epochs, seconds, the learner."""
        learner = ContinualLearner(self.config(params))
        learner.add_entities(self.names)
        c0, t0 = time.process_time(), time.perf_counter()
        res = learner.learn_session(self.splits["train"], self.splits["valid"], self.filt)
        to_stop, cpu = time.perf_counter() - t0, time.process_time() - c0
        m = learner.evaluate(self.splits["valid"], self.filt)
        assert m.ranks_head is not None and m.ranks_tail is not None
        return {"valid_mrr": m.mrr, "valid_se": rr_se(np.concatenate([m.ranks_head, m.ranks_tail])),
                "epochs": res.epochs_run, "to_stop": to_stop, "cpu_to_stop": cpu, "model": learner}

    def test(self, best: dict[str, Any]) -> tuple[float, float]:
        """Test MRR and Hits@10 of the chosen trial's model (the one read of test)."""
        m = best["model"].evaluate(self.splits["test"], self.filt)
        return m.mrr, m.hits10

    def epoch_seconds(self, runs: int) -> float:
        """Seconds per KvsAll epoch at batch 128 (no evaluation): one call of ``runs`` epochs from a
        fresh model (its set-up counted in)."""
        params = {"lr": 0.1, "reg_weight": 0.01, "batch_size": 128, "label_smoothing": 0.0}
        learner = ContinualLearner(self.config(params, epochs=runs, patience=runs))
        learner.add_entities(self.names)
        t0 = time.perf_counter()
        res = learner.learn_session(self.splits["train"], [], self.filt)
        return (time.perf_counter() - t0) / max(res.epochs_run, 1)

    def epoch_call(self, runs: int) -> Callable[[], float]:
        """:meth:`epoch_seconds` as a repeatable call, after a 1-epoch warm-up (first-call costs out)."""
        self.epoch_seconds(1)
        return lambda: self.epoch_seconds(runs)


class PyKEEN:
    """PyKEEN's LCWA training loop on THOR_U (gc.collect() per epoch off)."""

    def __init__(self, model: str, seed: int) -> None:
        import pykeen.training.training_loop as tl
        from pykeen.triples import TriplesFactory

        tl.gc = types.SimpleNamespace(collect=lambda *a: 0)
        self.model, self.seed = model, seed
        all_tf = TriplesFactory.from_path(THOR_U_DIR / "all.tsv")
        kw = dict(entity_to_id=all_tf.entity_to_id, relation_to_id=all_tf.relation_to_id)
        self.tr = TriplesFactory.from_path(THOR_U_DIR / "train.tsv", create_inverse_triples=True, **kw)
        self.va = TriplesFactory.from_path(THOR_U_DIR / "valid.tsv", **kw)
        self.te = TriplesFactory.from_path(THOR_U_DIR / "test.tsv", **kw)

    def make(self, reg_weight: float) -> Any:
        """PyKEEN's model, 200 floats per entity, N3-like regulariser of weight ``reg_weight``."""
        from pykeen import models

        cls = {"complex": models.ComplEx, "distmult": models.DistMult, "rescal": models.RESCAL}[self.model]
        return cls(triples_factory=self.tr, embedding_dim=100 if self.model == "complex" else 200,
                   entity_initializer="xavier_normal_", relation_initializer="xavier_normal_",
                   regularizer="lp", regularizer_kwargs={"p": 3.0, "weight": reg_weight, "normalize": True},
                   loss="crossentropy", random_seed=self.seed)

    def fit(self, params: dict[str, Any]) -> dict[str, Any]:
        """Train LCWA to early stop on valid; valid MRR, epochs, seconds, the model."""
        from pykeen.evaluation import RankBasedEvaluator
        from pykeen.stoppers import EarlyStopper
        from pykeen.training import LCWATrainingLoop

        model = self.make(params["reg_weight"])
        loop = LCWATrainingLoop(model=model, triples_factory=self.tr, optimizer="adagrad",
                                optimizer_kwargs={"lr": params["lr"]})
        evaluator = RankBasedEvaluator(batch_size=256)
        stopper = EarlyStopper(model=model, evaluator=evaluator, training_triples_factory=self.tr,
                               evaluation_triples_factory=self.va, frequency=1, patience=5, relative_delta=0.0,
                               metric="inverse_harmonic_mean_rank", evaluation_batch_size=256)
        c0, t0 = time.process_time(), time.perf_counter()
        losses = loop.train(triples_factory=self.tr, num_epochs=200, batch_size=params["batch_size"],
                            label_smoothing=params["label_smoothing"], use_tqdm=False, stopper=stopper)
        to_stop, cpu = time.perf_counter() - t0, time.process_time() - c0
        evaluator.clear_on_finalize = False  # this evaluation's ranks kept, for the standard error (each of
        # the stopper's evaluations cleared its own)
        res = evaluator.evaluate(model, self.va.mapped_triples,
                                 additional_filter_triples=[self.tr.mapped_triples, self.te.mapped_triples],
                                 batch_size=256, use_tqdm=False)
        ranks = np.concatenate([np.concatenate(evaluator.ranks[side, "realistic"]) for side in ("head", "tail")])
        return {"valid_mrr": float(res.get_metric("both.realistic.inverse_harmonic_mean_rank")),
                "valid_se": rr_se(ranks), "epochs": len(losses or []), "to_stop": to_stop, "cpu_to_stop": cpu,
                "model": model}

    def test(self, best: dict[str, Any]) -> tuple[float, float]:
        """Test MRR and Hits@10 of the chosen trial's model."""
        from pykeen.evaluation import RankBasedEvaluator

        res = RankBasedEvaluator(batch_size=256).evaluate(
            best["model"], self.te.mapped_triples, additional_filter_triples=[self.tr.mapped_triples,
                                                                              self.va.mapped_triples],
            batch_size=256, use_tqdm=False)
        return (float(res.get_metric("both.realistic.inverse_harmonic_mean_rank")),
                float(res.get_metric("both.realistic.hits_at_10")))

    def epoch_seconds(self, runs: int) -> float:
        """Seconds per LCWA epoch at batch 128 (no evaluation): one call of ``runs`` epochs from a fresh model."""
        from pykeen.training import LCWATrainingLoop

        loop = LCWATrainingLoop(model=self.make(0.01), triples_factory=self.tr, optimizer="adagrad",
                                optimizer_kwargs={"lr": 0.1})
        t0 = time.perf_counter()
        loop.train(triples_factory=self.tr, num_epochs=runs, batch_size=128, use_tqdm=False)
        return (time.perf_counter() - t0) / runs

    def epoch_call(self, runs: int) -> Callable[[], float]:
        """:meth:`epoch_seconds` as a repeatable call, after a 1-epoch warm-up, as ours."""
        self.epoch_seconds(1)
        return lambda: self.epoch_seconds(runs)


def epoch_pair(ours: Callable[[], float], theirs: Callable[[], float], repeats: int) -> tuple[float, float]:
    """Each side's fastest of ``repeats`` calls, called in turn (so both see the same load)."""
    a, b = [], []
    for _ in range(repeats):
        a.append(ours())
        b.append(theirs())
    return min(a), min(b)


def stop_pair(ours: Callable[[], dict[str, Any]], theirs: Callable[[], dict[str, Any]], repeats: int,
              first: tuple[dict[str, Any], dict[str, Any]], key: str = "to_stop") -> tuple[list[float], list[float]]:
    """Each side's seconds to early stop: the study's run (``first``) and ``repeats`` more fits of
    its chosen setting, the sides in turn; every fit must stop after the study's epochs.  Also
    each fit's CPU seconds (the process's, ``time.process_time``: what a shared machine's other
    jobs do not add to, as they do to wall time by taking the core) in ``first[i]["cpu_runs"]``."""
    a, b = [first[0][key]], [first[1][key]]
    for side in first:
        side["cpu_runs"] = [side["cpu_to_stop"]]
    for _ in range(repeats):
        for fit, out, ref in ((ours, a, first[0]), (theirs, b, first[1])):
            r = fit()
            if r["epochs"] != ref["epochs"]:
                raise SystemExit(f"a repeated fit stopped after {r['epochs']} epochs, the study's after {ref['epochs']}")
            out.append(r[key])
            ref["cpu_runs"].append(r["cpu_to_stop"])
    return a, b


def epoch_only(models: list[str], threads: int, seed: int, runs: int, repeats: int, precision: str = "float32") -> list[str]:
    """The per-epoch table alone: ours KvsAll against PyKEEN's LCWA, same work, per model."""
    lines = ["| model | ours KvsAll ms per epoch | PyKEEN LCWA ms per epoch | PyKEEN / ours |", "|---|---:|---:|---:|"]
    for name in models:
        pk_name = PYKEEN_MODEL[name]
        o, p = epoch_pair(Ours(name, threads, seed, precision).epoch_call(runs), PyKEEN(pk_name, seed).epoch_call(runs), repeats)
        against = f"{pk_name} " if pk_name != name else ""
        lines.append(f"| {name} | {o * 1000:.1f} | {against}{p * 1000:.1f} | {p / o:.1f}x |")
        print(lines[-1], flush=True)
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--models", default="analogy,complex")
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0, help="every trial's training seed")
    ap.add_argument("--sampler-seed", type=int, default=0)
    ap.add_argument("--epoch-runs", type=int, default=10)
    ap.add_argument("--epoch-repeats", type=int, default=3, help="timed calls per side; the fastest is kept")
    ap.add_argument("--stop-repeats", type=int, default=5,
                    help="fits of each side's chosen setting after the studies, timed to early stop, the sides "
                         "in turn; the fastest of these and the study's run is reported (0: the study's run)")
    ap.add_argument("--epoch-only", action="store_true", help="no studies: the per-epoch table alone")
    ap.add_argument("--out", type=Path, help="write every trial and the table as JSON here")
    ap.add_argument("--choose", default="best", choices=RULES,
                    help="how each side's setting is chosen on validation: best (the highest valid MRR) or 1se "
                         "(within one standard error of it, the fewest training batches to early stop)")
    ap.add_argument("--matmul-precision", default="float32", choices=("float32", "bfloat16"),
                    help="ours' [kge] matmul_precision (docs/kge.md, \"Mixed precision\"); PyKEEN's side is float32")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    models = [m for m in args.models.split(",") if m]
    unknown = [m for m in models if m not in PYKEEN_MODEL]
    if unknown:
        raise SystemExit(f"--models: unknown {unknown}; known: {sorted(PYKEEN_MODEL)}")
    if args.epoch_only:
        print(f"THOR_U, {args.threads} threads, per epoch at the same work (batch 128, {args.epoch_runs} epochs a call, "
              f"fastest of {args.epoch_repeats} calls a side), torch {torch.__version__}", flush=True)
        lines = epoch_only(models, args.threads, args.seed, args.epoch_runs, args.epoch_repeats, args.matmul_precision)
        print("\n" + "\n".join(lines))
        if args.out:
            args.out.write_text(json.dumps({"threads": args.threads, "table": lines}, indent=1) + "\n")
        return 0
    print(f"THOR_U, {args.threads} threads, {args.trials} Optuna trials a side (TPE seed {args.sampler_seed}), "
          f"trial seed {args.seed}, 200 floats per entity, ours' matmul precision {args.matmul_precision}, "
          f"setting chosen by rule {args.choose!r}, torch {torch.__version__}", flush=True)
    results: dict[str, Any] = {"threads": args.threads, "trials": args.trials, "seed": args.seed,
                               "sampler_seed": args.sampler_seed, "space": {k: list(v[1]) for k, v in SPACE.items()},
                               "choose": args.choose, "rows": {}}
    pk_done: dict[str, dict[str, Any]] = {}
    lines: list[str] = []
    cpu_lines: list[str] = []
    for name in models:
        ours = Ours(name, args.threads, args.seed, args.matmul_precision)
        n_queries = n_train_queries(ours.splits["train"])
        o = study(ours.fit, args.trials, args.sampler_seed, f"ours {name}", args.choose, n_queries)
        o_test = ours.test(o["best"])
        o_call = ours.epoch_call(args.epoch_runs)
        pk_name = PYKEEN_MODEL[name]
        if pk_name not in pk_done:
            pk = PyKEEN(pk_name, args.seed)
            p = study(pk.fit, args.trials, args.sampler_seed, f"PyKEEN {pk_name}", args.choose, n_queries)
            pk_done[pk_name] = {"study": p, "test": pk.test(p["best"]), "call": pk.epoch_call(args.epoch_runs),
                                "fit": pk.fit}
        p, p_test = pk_done[pk_name]["study"], pk_done[pk_name]["test"]
        pk_fit, o_params, p_params = pk_done[pk_name]["fit"], o["best"]["params"], p["best"]["params"]
        o_stops, p_stops = stop_pair(lambda: ours.fit(o_params), lambda: pk_fit(p_params), args.stop_repeats,
                                     (o["best"], p["best"]))
        o_epoch, p_epoch = epoch_pair(o_call, pk_done[pk_name]["call"], args.epoch_repeats)
        for run, st, te, ep, stops in ((f"ours {name} KvsAll", o, o_test, o_epoch, o_stops),
                                       (f"PyKEEN {pk_name} LCWA", p, p_test, p_epoch, p_stops)):
            b = st["best"]
            chosen = ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in b["params"].items())
            chosen += f" (trial {b['number']})"
            lines.append(f"| {name} | {run} | {chosen} | {b['valid_mrr']:.3f} | {te[0]:.3f} | {te[1]:.3f} | "
                         f"{min(stops):.3f} ({b['epochs']}) | {ep * 1000:.1f} ms |")
        lines.append(f"| {name} | PyKEEN / ours | | | | | {min(p_stops) / min(o_stops):.1f}x | "
                     f"{p_epoch / o_epoch:.1f}x |")
        print(f"  {name}: seconds to early stop, the study's run then the repeats: ours "
              f"{[round(x, 3) for x in o_stops]}, PyKEEN {[round(x, 3) for x in p_stops]}", flush=True)
        o_cpu, p_cpu = o["best"]["cpu_runs"], p["best"]["cpu_runs"]
        print(f"  {name}: CPU seconds to early stop (the process's), the same fits: ours "
              f"{[round(x, 3) for x in o_cpu]}, PyKEEN {[round(x, 3) for x in p_cpu]}; fastest against fastest "
              f"{min(p_cpu) / min(o_cpu):.1f}x", flush=True)
        cpu_lines.append(f"| {name} | {min(o_cpu):.3f} | {min(p_cpu):.3f} | {min(p_cpu) / min(o_cpu):.1f}x |")
        results["rows"][name] = {
            side: {"trials": st["trials"], "chosen": st["best"]["params"], "chosen_trial": st["best"]["number"],
                   "best_valid_trial": st["best"]["best_number"], "rule_floor": st["best"]["floor"],
                   "valid_se": st["best"]["valid_se"], "valid_mrr": st["best"]["valid_mrr"],
                   "test_mrr": te[0], "test_hits10": te[1], "to_stop_s": min(stops), "to_stop_runs_s": stops,
                   "cpu_to_stop_runs_s": list(st["best"]["cpu_runs"]),
                   "epochs": st["best"]["epochs"], "epoch_s_same_work": ep}
            for side, st, te, ep, stops in (("ours", o, o_test, o_epoch, o_stops),
                                            (f"pykeen_{pk_name}", p, p_test, p_epoch, p_stops))}
    print("\n| model | run | chosen on valid | valid MRR | test MRR | test Hits@10 | s to early stop (epochs) "
          "| ms per epoch, same work (batch 128) |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    print("\n".join(lines))
    print("\n| model | ours CPU s to early stop | PyKEEN CPU s to early stop | PyKEEN / ours |\n|---|---:|---:|---:|")
    print("\n".join(cpu_lines))
    if args.out:
        args.out.write_text(json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
