"""bt-robot report: rewrite a run's report, or compare several runs in one table."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "report"
HELP = "rewrite a run's report.md and plots, or compare several runs in one table"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot report``."""
    p.add_argument("runs", nargs="+", type=Path, help="run directories")
    p.add_argument("-o", "--out", type=Path, help="with several runs: write the comparison tables here too")
    p.add_argument("--plot", type=Path, help="with several runs: a PNG of each metric per session, mean over the "
                   "runs of the same prior and relation rule")


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot report``; the exit code."""
    from bt_robot.config import load_config
    from bt_robot.errors import UserError
    from bt_robot.report import compare_runs, group_plot, group_table, load_runs, read_records, write_report

    for d in args.runs:
        if not (d / "sessions.jsonl").exists():
            raise UserError(f"{d}: no sessions.jsonl; not a run directory made by `bt-robot run`")
    if len(args.runs) == 1:
        from bt_robot.integrity import check_run

        d = args.runs[0]
        checked = check_run(d)  # the integrity check runs with every report
        print("\n".join(checked.lines()))
        path = write_report(d, load_config(d / "config.toml"), read_records(d))
        print(f"report: {path}")
        return 0 if checked.ok else 1
    runs = load_runs(args.runs)
    table = compare_runs(runs)
    groups = group_table(runs)
    text = (table + "\n\nMean ± standard deviation over the runs of the same prior and rule:\n\n" + groups)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    if args.plot:
        print(f"plot: {group_plot(runs, args.plot)}")
    return 0
