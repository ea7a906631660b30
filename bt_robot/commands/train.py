"""``bt-robot train``: train an embedding model (ANALOGY by default) on any knowledge graph in TSV and print filtered test metrics."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from bt_robot.kge.config import KGEConfig

NAME = "train"
HELP = "train embeddings (ANALOGY by default, --model) on TSV triples and print filtered MRR / Hits@k on the test split"
DESCRIPTION = (
    "Train knowledge-graph embeddings (ANALOGY by default; --model complex, distmult, rescal) on head<TAB>relation<TAB>tail files (the layout PyKEEN reads), early-stopping "
    "on the validation split's filtered MRR, and print filtered MRR, MR and Hits@1/3/10 on the test split, "
    "head and tail, overall and per relation. See docs/kge.md."
)

_CONFIG_OPTIONS = ("model", "dim", "lr", "optimiser", "training", "loss", "label_smoothing", "neg_samples", "regulariser",
                   "reg_weight", "dropout", "batch_size", "epochs", "patience", "init_scale", "threads",
                   "ensemble", "matmul_precision")
_CHOICE_OPTIONS = ("model", "matmul_precision")  # options with a list of choices, added by hand


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    """The KGEConfig settings as --options (defaults from KGEConfig)."""
    from bt_robot.kge.config import KGEConfig

    g = parser.add_argument_group("model and training (defaults: KGEConfig)")
    defaults = KGEConfig()
    for name in _CONFIG_OPTIONS:
        if name in _CHOICE_OPTIONS:  # below, with their choices
            continue
        value = getattr(defaults, name)
        g.add_argument("--" + name.replace("_", "-"), dest=name, type=type(value), default=None,
                       help=f"default {value}")
    from bt_robot.kge.models import MODEL_NAMES

    g.add_argument("--model", dest="model", choices=MODEL_NAMES, default=None,
                   help=f"the score function (bt_robot/kge/models/; default {defaults.model})")
    g.add_argument("--no-reciprocal", action="store_true", help="no inverse relations (score heads directly)")
    from bt_robot.kge.config import MATMUL_PRECISIONS

    g.add_argument("--matmul-precision", dest="matmul_precision", choices=MATMUL_PRECISIONS, default=None,
                   help="operands of the 1-N / KvsAll fast path's matrix products "
                        f"(default {defaults.matmul_precision}; docs/kge.md, \"Mixed precision\")")


def config_from_args(args: argparse.Namespace, **extra: object) -> KGEConfig:
    """The :class:`KGEConfig` of the command's options (``extra`` overrides them)."""
    from bt_robot.kge.config import KGEConfig

    kw = {n: getattr(args, n) for n in _CONFIG_OPTIONS if getattr(args, n, None) is not None}
    if getattr(args, "no_reciprocal", False):
        kw["reciprocal"] = False
    kw.update(extra)
    return dataclasses.replace(KGEConfig(), **kw)


def _say_size(cfg: KGEConfig, train: list, entities: set, relations: set) -> None:
    """One line before training: the graph's size and about what the model and a batch's scores
    will hold (ANALOGY: 2 x dim floats per entity and relation, with Adam's two moments and the
    gradient; 1-N / KvsAll score each batch row against every entity, forward and backward)."""
    n_e, n_r = len(entities), len(relations)
    floats = 4  # bytes
    model_mb = (n_e + 2 * n_r) * 2 * cfg.dim * floats * 4 / 1e6
    scores_mb = cfg.batch_size * n_e * floats * 3 / 1e6 if cfg.training in ("1n", "kvsall") else 0.0
    print(f"training on {len(train):,} triples, {n_e:,} entities, {n_r:,} relations: the model needs about "
          f"{model_mb:,.0f} MB (dim {cfg.dim}), a batch's scores about {scores_mb:,.0f} MB "
          f"({cfg.training}, batch {cfg.batch_size})", flush=True)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot train``."""
    parser.add_argument("--train", type=Path, required=True, help="training triples (TSV)")
    parser.add_argument("--valid", type=Path, help="validation triples for early stopping (TSV)")
    parser.add_argument("--test", type=Path, help="test triples (TSV)")
    parser.add_argument("--filter", type=Path, action="append", default=[],
                        help="extra known true triples to filter (TSV); train/valid/test always are")
    parser.add_argument("--model-dir", type=Path, help="save the trained model here")
    parser.add_argument("--unseen", choices=("error", "skip", "embed"), default="error",
                        help="test/valid triples naming entities absent from --train: error (default), skip "
                             "them, or give those entities (untrained) rows, like a vocabulary built on all splits")
    parser.add_argument("--type-constrained", action="store_true",
                        help="also report metrics with candidates limited to each relation's range/domain kind")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--seeds", type=int, default=1, help="repeat with seeds seed..seed+N-1, report mean and std")
    parser.add_argument("--per-relation", action="store_true", help="print the per-relation table")
    parser.add_argument("--quiet", action="store_true", help="no line per epoch")
    parser.add_argument("--tune", type=int, default=0, metavar="N",
                        help="first choose the settings by an Optuna study of N trials on the validation split only "
                             "(bt_robot/kge/tuning.py; needs the tune extra), then train the chosen one on --seeds "
                             "and evaluate the test split once per seed")
    parser.add_argument("--tune-out", type=Path, help="write the study (every trial, the choice, the test figures) "
                                                     "to this JSON file")
    parser.add_argument("--tune-seed", type=int, default=0, help="the study's sampler seed (default 0)")
    add_config_arguments(parser)


def check_model_dir(d: Path) -> None:
    """A one-line UserError when ``d`` cannot hold a saved model: a file is there or above it, or
    the directory (or the nearest one above it that exists, where it would be made) cannot be
    written: a read-only directory or file system, or a name too long. Nothing is left behind.
    (``os.path`` asks: it says False, where pathlib raises, for a name too long to look up.)"""
    import os
    import tempfile

    from bt_robot.errors import UserError

    if os.path.exists(d) and not os.path.isdir(d):
        raise UserError(f"--model-dir {d}: a file is there; give a directory (new or holding a saved model)")
    if any(os.path.exists(p) and not os.path.isdir(p) for p in d.parents):
        raise UserError(f"--model-dir {d}: {next(p for p in d.parents if os.path.exists(p) and not os.path.isdir(p))} "
                        "is a file, so no directory can be made under it")
    base = next(p for p in (d, *d.parents) if os.path.exists(p))
    try:
        limit = os.pathconf(base, "PC_NAME_MAX")
        long = next((part for part in d.relative_to(base).parts if len(os.fsencode(part)) > limit), None)
        if long is not None:
            raise UserError(f"--model-dir {d}: the name {long[:40]}... is longer than {limit} bytes; give a shorter name")
        os.rmdir(tempfile.mkdtemp(prefix=".bt-robot-write-check-", dir=base))
    except OSError as exc:
        where = "" if base == d else f" (it would be made in {base})"
        raise UserError(f"--model-dir {d}: cannot write there{where}: {exc.strerror}; "
                        "give a directory this user can write") from None


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot train``; the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.kge import ContinualLearner, load_tsv

    if args.model_dir is not None:  # before any training: a place that cannot hold the model is said now
        check_model_dir(args.model_dir)
    train = load_tsv(args.train)
    valid = load_tsv(args.valid) if args.valid else []
    test = load_tsv(args.test) if args.test else []
    known_e = {x for h, _, t in train for x in (h, t)}
    known_r = {r for _, r, _ in train}
    extra_e: list[str] = []
    for path, split in ((args.valid, valid), (args.test, test)):
        bad = [(i, x) for i, x in enumerate(split) if x[0] not in known_e or x[2] not in known_e or x[1] not in known_r]
        if not bad:
            continue
        names = sorted({n for _, x in bad for n in (x[0], x[2]) if n not in known_e})
        rels = sorted({x[1] for _, x in bad if x[1] not in known_r})
        if rels or args.unseen == "error":
            what = f"{len(names)} entit{'y' if len(names) == 1 else 'ies'} (e.g. {', '.join(map(repr, names[:5]))})"
            if rels:
                what += f" and relation(s) {', '.join(map(repr, rels[:5]))}"
            raise UserError(f"{path}: {len(bad)} triple(s) name {what} never seen in {args.train}; "
                            "use --unseen skip or --unseen embed" + ("" if not rels else " (relations cannot be embedded untrained)"))
        if args.unseen == "skip":
            drop = {i for i, _ in bad}
            split[:] = [x for i, x in enumerate(split) if i not in drop]
            print(f"{path}: skipped {len(drop)} triple(s) with unseen entities")
        else:
            extra_e += names
    filt = list(train) + valid + test
    for p in args.filter:
        filt += load_tsv(p)
    results, valid_results = [], []
    chosen: dict[str, object] = {}
    study: dict[str, object] | None = None
    if args.tune:
        from bt_robot.kge.tuning import tune

        base = config_from_args(args, seed=args.tune_seed, strategy="finetune")
        study = tune(base, train, valid, filt, sorted(known_e) + sorted(set(extra_e)), args.tune,
                     args.tune_seed, None if args.quiet else print)
        chosen = dict(study["best"]["params"])  # type: ignore[index]
        print(f"chosen on valid (trial {study['best']['number']}, valid MRR {study['best']['valid_mrr']:.4f}): "  # type: ignore[index]
              f"{chosen}")
    _say_size(config_from_args(args, seed=args.seed, strategy="finetune", **chosen), train, known_e | set(extra_e), known_r)
    for k in range(args.seeds):
        cfg = config_from_args(args, seed=args.seed + k, strategy="finetune", **chosen)
        learner = ContinualLearner(cfg)
        learner.add_entities(sorted(known_e) + sorted(set(extra_e)))
        progress = None if args.quiet else print
        sr = learner.learn_session(train, valid or None, filt, progress=progress)
        print(f"seed {cfg.seed}: trained {sr.epochs_run} epochs (best {sr.best_epoch}) in {sr.seconds:.2f} s")
        if valid:  # the split model selection sees: reported beside test, never instead of it
            mv = learner.evaluate(valid, filt)
            print(f"seed {cfg.seed}: valid (filtered, both sides): {mv.line()}")
            valid_results.append(mv)
        if test:
            m = learner.evaluate(test, filt)
            print(f"seed {cfg.seed}: test (filtered, both sides): {m.line()}")
            assert m.tail is not None and m.head is not None  # evaluate() ranks both sides
            print(f"    tail: MRR {m.tail.mrr:.4f} Hits@10 {m.tail.hits10:.4f}   head: MRR {m.head.mrr:.4f} Hits@10 {m.head.hits10:.4f}")
            if args.per_relation:
                print("    | relation | n | MRR | Hits@1 | Hits@10 |")
                for name, s in m.per_relation.items():
                    print(f"    | {name} | {s.n} | {s.mrr:.4f} | {s.hits1:.4f} | {s.hits10:.4f} |")
            if args.type_constrained:
                cand = {r: learner.range_candidates(r, "tail") for r in learner.relations}
                hcand = {r: learner.range_candidates(r, "head") for r in learner.relations}
                mt = learner.evaluate(test, filt, candidates_by_relation=cand, head_candidates_by_relation=hcand)
                print(f"seed {cfg.seed}: test type-constrained (range/domain kinds): {mt.line()}")
            results.append(m)
        if args.model_dir:
            d = args.model_dir if args.seeds == 1 else args.model_dir / f"seed{cfg.seed}"
            learner.save(d)
            print(f"saved model to {d}")
    from bt_robot.stats import mean_ci

    for name, found in (("valid", valid_results), ("test", results)):
        if len(found) > 1:
            cells = {key: mean_ci([getattr(m, key) for m in found]).fmt(4) for key in ("mrr", "hits1", "hits3", "hits10")}
            print(f"{name}, over {len(found)} seeds (mean ± 95 % interval): MRR {cells['mrr']}  Hits@1 {cells['hits1']}  "
                  f"Hits@3 {cells['hits3']}  Hits@10 {cells['hits10']}")
    if study is not None and args.tune_out:
        import json

        study["evaluated"] = {"seeds": [args.seed + k for k in range(args.seeds)],
                              "valid": [m.as_dict() for m in valid_results], "test": [m.as_dict() for m in results]}
        args.tune_out.parent.mkdir(parents=True, exist_ok=True)
        args.tune_out.write_text(json.dumps(study, indent=1) + "\n")
        print(f"wrote the study to {args.tune_out}")
    return 0
