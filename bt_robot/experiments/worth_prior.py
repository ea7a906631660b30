"""``bt-robot experiment worth-prior``: the table of what questions bought in other homes.

Runs the robot's long run (``--no-render``, the defaults but ``[run] worth_prior = "none"``, so
that no table feeds the next) on ``--seeds`` seeds from ``--seed``, each in its own run directory
under ``--runs`` (a run already complete is read, not run again), rebuilds each run's tallies of
what its questions bought from its KB's answers (:meth:`bt_robot.tree.dialogue.DialogueMemory.from_kb`,
as a resumed run does), sums them key by key and writes the table ``[run] worth_prior`` reads
(:mod:`bt_robot.tree.worth_prior`) to ``--out``, with a line a key on stdout.

The table the defaults read, ``data/worth_prior/homes.json``, was made by::

    bt-robot experiment worth-prior --seed 201 --seeds 16 --runs /tmp/worth-prior --out data/worth_prior/homes.json

Seeds 201-216 are used by no report: tuning uses 1-8 and the reported curves 100-109.

It was made at commit f10c152, on the seventh pass's defaults. The eighth pass's defaults
(``[run] besides_at_most = 6``, ``[belief] contradicts = ["ObjInRoom"]``) ask other questions, so
this command on today's code writes another table; the shipped one is kept as it is, since every
figure reported since was measured with it (docs/robot.md, the eighth pass).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bt_robot.experiments.curve import Setting, run_grid


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot experiment worth-prior``."""
    p.add_argument("--seed", type=int, default=201, help="the first home's seed (default 201)")
    p.add_argument("--seeds", type=int, default=16, help="how many homes, seeds from --seed on (default 16)")
    p.add_argument("--sessions", type=int, default=None, help="sessions a run (default: the run's default)")
    p.add_argument("--runs", type=Path, required=True, help="the runs' directory (a complete run is read, not run again)")
    p.add_argument("--out", type=Path, required=True, help="where to write the table (JSON)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")


def tallies(run_dir: Path):
    """The tallies of what a finished run's questions bought (:class:`~bt_robot.tree.dialogue.Worth`),
    rebuilt from its KB's answers."""
    from bt_robot.kb import KnowledgeBase
    from bt_robot.tree.dialogue import DialogueMemory

    kb = KnowledgeBase.open(run_dir / "kb", create=False, read_only=True)
    try:
        return DialogueMemory.from_kb(kb).worth
    finally:
        kb.close()


def run(args: argparse.Namespace) -> int:
    """Run the homes, write the table; the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.tree.worth_prior import parse, table

    if args.seeds < 1:
        raise UserError(f"--seeds {args.seeds}: at least one home")
    if args.jobs < 1:
        raise UserError(f"--jobs {args.jobs}: at least one run at a time")
    overrides: dict = {"worth_prior": "none"}
    if args.sessions is not None:
        if args.sessions < 1:
            raise UserError(f"--sessions {args.sessions}: at least one session")
        overrides["sessions"] = args.sessions
    seeds = list(range(args.seed, args.seed + args.seeds))
    dirs = run_grid([Setting("homes", overrides)], seeds, args.runs, args.jobs)["homes"]
    data = table((tallies(d) for d in dirs),
                 about=f"what the gain rule's questions bought in {len(seeds)} homes, seeds {seeds[0]}-{seeds[-1]} "
                       f"(bt-robot experiment worth-prior --seed {args.seed} --seeds {args.seeds}"
                       + (f" --sessions {args.sessions}" if args.sessions is not None else "") + "; [asked, paid])")
    parse(data, str(args.out), 1.0)  # what is written reads back
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    for name in ("opened", "followed", "guessed"):
        for key, value in data[name].items():
            for sub, (asked, paid) in (value.items() if name == "opened" else [("", value)]):
                label = f"{key} ({sub})" if sub else key
                print(f"{name:8s} {label:24s} {paid:5d} of {asked:5d}  {paid / asked if asked else 0:.3f}")
    print(f"wrote {args.out}")
    return 0
