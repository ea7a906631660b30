"""bt-robot check: the integrity check of a run directory."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "check"
HELP = "check a run directory: answer records whole, facts' provenance, nothing doubled, sessions and checkpoints agree"
DESCRIPTION = (
    "Verifies a run directory without changing it (the KB is opened read-only): each answer "
    "record has one question, one answer and one time; each person-given fact's provenance names "
    "the answer that gave it; no fact is stored twice; sessions.jsonl, the model checkpoints and "
    "the KB's current session agree. Exit status 0 when whole, 1 when a problem was found "
    "(each is printed), 2 when RUN_DIR is not a run directory."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot check``."""
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a directory made by `bt-robot run`")
    from bt_robot.commands._bounds import integer

    p.add_argument("--limit", type=integer(0, 10**9), default=20, help="problems printed per kind (default 20)")


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot check``; the exit code."""
    from bt_robot.integrity import check_run

    res = check_run(args.run_dir)
    print("\n".join(res.lines(limit=max(args.limit, 0))))
    return 0 if res.ok else 1
