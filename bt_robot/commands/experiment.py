"""``bt-robot experiment``: measured experiments, one sub-command each.

Add a sub-command by writing ``_add_X(parser)`` and ``_run_X(args) -> int`` and one entry in
:data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

NAME = "experiment"
HELP = ("run a measured experiment (sessions: continual KGE protocol; seed: the method's protocol; curve: learning "
        "curves of the relation rules; mistakes: people who answer wrongly; fleet: alone against in a fleet; supply: what a household leaves to learn)")


def _add_sessions(p: argparse.ArgumentParser) -> None:
    from bt_robot.commands.train import add_config_arguments

    p.add_argument("--dataset", default="thor_u",
                   help="thor_u (the bundled graph) or a folder with train.tsv, valid.tsv, test.tsv [all.tsv]")
    p.add_argument("--split", default="entities", help="cut sessions by triples, entities or relations (default entities)")
    p.add_argument("--sessions", type=int, default=6, help="number of sessions (default 6)")
    p.add_argument("--strategy", default=None,
                   help="finetune, offline, l2, ewc, distill, replay, a '+' combination (replay+ewc), or all "
                        "(default: KGEConfig's)")
    p.add_argument("--seed", type=int, default=0, help="seed of the split and of training (default 0)")
    p.add_argument("--seeds", type=int, default=1,
                   help="repeat with seeds seed..seed+N-1 (each in OUT/seedK) and write the mean table (default 1)")
    p.add_argument("--replay-size", type=int, default=None, help="replay buffer size (triples)")
    p.add_argument("--cl-weight", type=float, default=None, help="weight of the l2 / ewc / distill penalty")
    p.add_argument("--replay-per-epoch", type=int, default=None,
                   help="buffer triples replayed per epoch, a fresh sample each epoch (0: the whole buffer)")
    p.add_argument("--distill-queries", choices=("buffer", "random"), default=None,
                   help="distil on the replay buffer's own queries or on random earlier (entity, relation) pairs")
    p.add_argument("--distill-over", choices=("all", "earlier"), default=None,
                   help="distillation softmax over every entity (new ones at probability 0) or the earlier ones")
    p.add_argument("--distill-every", type=int, default=None,
                   help="one distillation batch per N training batches (--distill-mode batch)")
    p.add_argument("--distill-mode", choices=("merged", "batch"), default=None,
                   help="distil in the training batch's own rows (merged) or in a separate batch of buffer queries")
    p.add_argument("--warm-patience", type=int, default=None,
                   help="patience of sessions that start from the previous model (0: --patience)")
    p.add_argument("--warm-batch-size", type=int, default=None,
                   help="batch size of sessions that start from the previous model (0: --batch-size)")
    p.add_argument("--warm-eval-every", type=int, default=None,
                   help="validate every N epochs in sessions that start from the previous model (0: --eval-every)")
    p.add_argument("--session-lr-reset", type=float, default=None,
                   help="scale the optimiser state by 1 - this at each new session (1: restart it)")
    p.add_argument("--out", type=Path, default=Path("runs/kge_sessions"), help="output folder (default runs/kge_sessions)")
    p.add_argument("--quiet", action="store_true", help="no line per epoch")
    add_config_arguments(p)


def _dataset(name: str) -> tuple[Path, list, list, list, list]:
    from bt_robot.errors import UserError
    from bt_robot.kge import load_tsv
    from bt_robot.paths import THOR_U_DIR

    d = THOR_U_DIR if name.lower() in ("thor_u", "thor-u") else Path(name)
    if not d.is_dir():
        raise UserError(f"--dataset {name!r}: not 'thor_u' nor a folder with train.tsv, valid.tsv, test.tsv")
    tr, va, te = (load_tsv(d / f"{s}.tsv") for s in ("train", "valid", "test"))
    al = load_tsv(d / "all.tsv") if (d / "all.tsv").is_file() else tr + va + te
    return d, tr, va, te, al


def _run_sessions(args: argparse.Namespace) -> int:
    from bt_robot.experiments.sessions import write_mean_comparison

    if args.seeds < 1:
        from bt_robot.errors import UserError

        raise UserError(f"--seeds {args.seeds}: expected at least 1")
    data = _dataset(args.dataset)  # read once: every seed splits the same files
    if args.seeds == 1:
        _run_sessions_once(args, data, args.seed, args.out)
        return 0
    per_seed = []
    for k in range(args.seeds):
        per_seed.append(_run_sessions_once(args, data, args.seed + k, args.out / f"seed{args.seed + k}"))
    md = write_mean_comparison(per_seed, args.out)
    print(f"\nover {args.seeds} seeds (mean ± 95 % interval):\n" + md + f"\n\nwritten to {args.out}")
    return 0


def _run_sessions_once(args: argparse.Namespace, data: tuple[Path, list, list, list, list], seed: int,
                       out_dir: Path) -> dict[str, dict[str, float]]:
    from bt_robot.commands.train import config_from_args
    from bt_robot.experiments.sessions import (
        run_protocol,
        scratch_baseline,
        split_sessions,
        stats_table,
        write_comparison,
        write_outputs,
    )
    from bt_robot.kge import ALL_STRATEGIES, KGEConfig

    d, tr, va, te, al = data
    sessions, stats, dropped = split_sessions(tr, va, te, args.sessions, args.split, seed)
    print(f"{d}: {len(sessions)} sessions split by {args.split} (seed {seed})")
    print(stats_table(stats, dropped))
    default = KGEConfig().strategy
    names = list(ALL_STRATEGIES) if args.strategy == "all" else [args.strategy or default]
    extra: dict[str, object] = {"seed": seed}
    if args.replay_size is not None:
        extra["replay_size"] = args.replay_size
    for name in ("cl_weight", "replay_per_epoch", "distill_queries", "distill_over", "distill_every",
                 "distill_mode", "warm_patience", "warm_batch_size", "warm_eval_every", "session_lr_reset"):
        if getattr(args, name) is not None:
            extra[name] = getattr(args, name)
    summary: dict[str, dict[str, float]] = {}
    base = config_from_args(args, **extra)
    print("training one fresh model per session (the reference of forward transfer)...")
    scratch = scratch_baseline(sessions, base, al)
    print("scratch test MRR per session: " + "  ".join(f"{v:.3f}" for v in scratch))
    for name in names:
        cfg = config_from_args(args, strategy=name, **extra)
        print(f"\n=== strategy {name} ===")
        res = run_protocol(sessions, cfg, al, None if args.quiet else print, scratch)
        out = out_dir / name.replace("+", "_") if len(names) > 1 else out_dir
        met = write_outputs(res, out, stats, dropped)
        summary[name] = met
        print(f"[{name}] " + "  ".join(f"{k} {v:.4f}" for k, v in met.items()) + f"  -> {out}")
    if len(names) > 1:
        md = write_comparison(summary, out_dir)
        print("\n" + md + f"\n\nwritten to {out_dir}")
    return summary


SUBCOMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]] = {
    "sessions": ("continual KGE: learn sessions, evaluate every seen session's test split, compare strategies",
                 _add_sessions, _run_sessions),
    "seed": ("the method's protocol: a session the robot gathered, then five THOR_U sessions; finetune vs continual",
             lambda p: __import__("bt_robot.experiments.seed", fromlist=["x"]).add_arguments(p),
             lambda a: __import__("bt_robot.experiments.seed", fromlist=["x"]).run(a)),
    "curve": ("learning curves on the honest exams: each relation rule over seeds, exam MRR against questions asked",
              lambda p: __import__("bt_robot.experiments.curve", fromlist=["x"]).add_arguments(p),
              lambda a: __import__("bt_robot.experiments.curve", fromlist=["x"]).run(a)),
    "fleet": ("a home alone and in a fleet: questions to reach a home exam MRR, founders and homes that join "
              "(two fleets a seed on oxigraph serve)",
              lambda p: __import__("bt_robot.experiments.fleet", fromlist=["x"]).add_arguments(p),
              lambda a: __import__("bt_robot.experiments.fleet", fromlist=["x"]).run(a)),
    "mistakes": ("people who make mistakes: false facts held, true facts, questions and exam MRR by error rate and "
                 "household size, the belief model against trusting every answer",
                 lambda p: __import__("bt_robot.experiments.mistakes", fromlist=["x"]).add_arguments(p),
                 lambda a: __import__("bt_robot.experiments.mistakes", fromlist=["x"]).run(a)),
    "supply": ("what a household leaves to learn: per relation, the questions with something to find, with and "
               "without the prior",
               lambda p: __import__("bt_robot.experiments.supply", fromlist=["x"]).add_arguments(p),
               lambda a: __import__("bt_robot.experiments.supply", fromlist=["x"]).run(a)),
    "worth-prior": ("what questions bought in other homes: runs homes on seeds no report uses and writes the table "
                    "the gain rule's tallies start from ([run] worth_prior)",
                    lambda p: __import__("bt_robot.experiments.worth_prior", fromlist=["x"]).add_arguments(p),
                    lambda a: __import__("bt_robot.experiments.worth_prior", fromlist=["x"]).run(a)),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot experiment``."""
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", title="experiments")
    for name, (help_, add, run_) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_, description=help_, allow_abbrev=False)
        add(p)
        p.set_defaults(_experiment=run_)


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot experiment``; the exit code."""
    fn = getattr(args, "_experiment", None)
    if fn is None:
        print("bt-robot experiment: choose one of: " + ", ".join(SUBCOMMANDS))
        return 2
    return int(fn(args) or 0)
