"""Benchmark: does a new class that starts near its kind know more right after its first session?

For each seed, two runs of the ``changing`` scene (things of classes the prior lacks arrive at
the start of sessions 2-6; some are in the home from the start), the same in everything but
``[run] new_class_init``: ``random`` (today's default) and ``resemblance`` (the new row starts
at the weighted mean of the classes it resembles, :mod:`bt_robot.tree.resemble`; the idea of
Daruna et al.'s ISI, which reports +41 % immediate query performance).

For every class a run's embedding did not have after session 0 (the prior), the checkpoint of the
session in which it first appears (``RUN_DIR/model/session_k``) is examined on the home exam's
triples whose head is that class: filtered MRR with the household's truth as the filter, the
run's own evaluator (:func:`bt_robot.sessions.evaluate_known`). Per seed the classes both runs
saw are pooled (MRR over their exam triples); the two settings are paired by seed (mean ± 95 %
Student's t interval of the difference, :func:`bt_robot.stats.mean_ci`).

    PYTHONPATH=$PWD .venv/bin/python bench/bench_new_class.py [--seeds 100 101 102 103 104] [--sessions 3]

Writes ``docs/results/robot/new_class/{table.md,results.json,paired.png}``; the runs stay in
``--work`` (default ``/tmp/bench_new_class``) and a finished run is not run again.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

ARMS = ("random", "resemblance")
OUT = Path(__file__).resolve().parent.parent / "docs" / "results" / "robot" / "new_class"


def run(work: Path, arm: str, seed: int, sessions: int) -> tuple[Path, float]:
    """One run of the changing scene with ``new_class_init = arm`` (skipped when done); its wall seconds."""
    d = work / f"{arm}-{seed}"
    if (d / "report.md").is_file():
        return d, float("nan")
    cfg = work / f"{arm}.toml"
    cfg.write_text(f'[run]\nnew_class_init = "{arm}"\n')
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bt_robot.cli", "run", "--config", str(cfg), "--no-render", "--seed",
                    str(seed), "--sessions", str(sessions), "--scene", "changing", "--run-dir", str(d)],
                   check=True, stdout=subprocess.DEVNULL)
    return d, time.perf_counter() - t0


def first_session_scores(run_dir: Path) -> dict[str, dict]:
    """Per class new to the embedding: the session it first appears in, and the home exam's
    filtered MRR on its triples (``sum_rr``, ``n``) at that session's checkpoint."""
    from bt_robot.config import load_config
    from bt_robot.exam import read_exam, truth_filter
    from bt_robot.kge import ContinualLearner
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.sessions import evaluate_known
    from bt_robot.world import load_scene
    from bt_robot.world.scene import resolve_scene

    exam = read_exam(run_dir / "exam")
    cfg = load_config(run_dir / "config.toml")
    spec = load_scene(resolve_scene(cfg.scene))
    filt = sorted(truth_filter(set(load_tsv(THOR_U_DIR / "train.tsv")) | spec.class_facts(), exam))
    checkpoints = sorted((run_dir / "model").glob("session_*"), key=lambda p: int(p.name.split("_")[1]))
    seen = set(ContinualLearner.load(checkpoints[0]).entities)
    out: dict[str, dict] = {}
    for ck in checkpoints[1:]:
        learner = ContinualLearner.load(ck)
        for cls in sorted(set(learner.entities) - seen):
            triples = [t for t in exam.home if t[0] == cls]
            m = evaluate_known(learner, triples, filt) if triples else None
            if m is not None and cls.endswith(".o"):
                out[cls] = {"session": int(ck.name.split("_")[1]), "mrr": m["mrr"], "n": m["n"]}
        seen |= set(learner.entities)
    return out


def main() -> None:
    """Runs both settings on each seed, one run at a time, and writes the table."""
    from bt_robot.stats import mean_ci

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[100, 101, 102, 103, 104])
    ap.add_argument("--sessions", type=int, default=3)
    ap.add_argument("--work", type=Path, default=Path("/tmp/bench_new_class"))
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    rows = []
    for seed in args.seeds:
        got = {}
        for arm in ARMS:
            d, secs = run(args.work, arm, seed, args.sessions)
            got[arm] = first_session_scores(d)
            print(f"seed {seed} {arm}: {len(got[arm])} new classes examined ({secs:.0f} s)", flush=True)
        both = sorted(set(got["random"]) & set(got["resemblance"]))
        row = {"seed": seed, "classes": len(both)}
        for arm in ARMS:
            n = sum(got[arm][c]["n"] for c in both)
            row[arm] = sum(got[arm][c]["mrr"] * got[arm][c]["n"] for c in both) / n if n else float("nan")
            row[f"{arm}_n"] = n
        row["per_class"] = {c: {a: got[a][c] for a in ARMS} for c in both}
        rows.append(row)
    diff = mean_ci([r["resemblance"] - r["random"] for r in rows])
    rnd, res = mean_ci([r["random"] for r in rows]), mean_ci([r["resemblance"] for r in rows])
    ratio = res.mean / rnd.mean - 1
    OUT.mkdir(parents=True, exist_ok=True)
    lines = ["# A new class starts near its kind: MRR on its exam facts right after its first session", "",
             f"`changing` scene, `--sessions {args.sessions}`, `--no-render`, seeds {', '.join(map(str, args.seeds))}; "
             "per seed the classes both settings saw, pooled over their home-exam triples (filtered MRR, "
             "household truth as filter), each at the checkpoint of the session it first appeared in.", "",
             "| seed | classes | exam triples | random | resemblance | difference |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['seed']} | {r['classes']} | {r['random_n']} | {r['random']:.3f} | {r['resemblance']:.3f} "
                     f"| {r['resemblance'] - r['random']:+.3f} |")
    lines += ["", f"- random start: {rnd.fmt(3)}", f"- resemblance start: {res.fmt(3)}",
              f"- paired difference (resemblance - random): {diff.fmt(3)} (95 % interval {diff.low:+.3f} to {diff.high:+.3f}; "
              f"{'excludes' if diff.excludes(0) else 'includes'} 0)",
              f"- relative change of the mean: {ratio:+.1%} (Daruna et al.'s ISI reports +41 % immediate query performance)",
              "", f"Command: `PYTHONPATH=$PWD .venv/bin/python bench/bench_new_class.py --seeds {' '.join(map(str, args.seeds))} "
              f"--sessions {args.sessions}`"]
    (OUT / "table.md").write_text("\n".join(lines) + "\n")
    (OUT / "results.json").write_text(json.dumps({"rows": rows, "difference": [diff.mean, diff.low, diff.high]}, indent=1) + "\n")
    _plot(rows, OUT / "paired.png")
    print("\n".join(lines))


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    for r in rows:
        ax.plot([0, 1], [r["random"], r["resemblance"]], "o-", color="tab:blue", alpha=0.7)
        ax.annotate(str(r["seed"]), (1.03, r["resemblance"]), fontsize=7)
    ax.set_xticks([0, 1], ["random start", "resemblance start"])
    ax.set_xlim(-0.3, 1.3)
    ax.set_ylabel("new classes' home-exam MRR\nafter their first session")
    ax.set_title("paired by seed", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
