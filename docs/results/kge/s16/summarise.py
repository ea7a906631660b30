"""Summarise session 16's two-thread runs of bench/bench_kge_tuned.py (the text outputs beside this
script: ``t2_*.txt``, the studies; ``epoch_t2_*.txt``, the ``--epoch-only`` runs).

Per model and rule: every run's PyKEEN / ours ratios (wall and CPU seconds to early stop, each
side's fastest of its six fits; per epoch at the same work, each side's fastest call), their
minimum, median and maximum, each side's median seconds, and how many runs meet issue 21's goals
(a tenth of PyKEEN's wall time to early stop, 15x per epoch); with matplotlib, every run's ratio
as ``ratios.png``.

    .venv/bin/python docs/results/kge/s16/summarise.py [DIR] > docs/results/kge/s16/summary.md
"""

from __future__ import annotations

import re
import statistics
import sys
from pathlib import Path

GOAL_STOP, GOAL_EPOCH = 10.0, 15.0
ROW = re.compile(r"^\| (\w+) \| (.*?) \|")


def spread(xs: list[float]) -> str:
    """min / median / max of ``xs``, one decimal."""
    return f"{min(xs):.1f} / {statistics.median(xs):.1f} / {max(xs):.1f}" if xs else "-"


def cells(line: str) -> list[str]:
    """The cells of a markdown table row."""
    return [c.strip() for c in line.strip().strip("|").split("|")]


def read_study(text: str) -> tuple[str, dict[str, dict[str, object]]]:
    """(rule, {model: figures}) of one study run's printed tables."""
    rule = re.search(r"setting chosen by rule '(\w+)'", text)
    out: dict[str, dict[str, object]] = {}
    for line in text.splitlines():
        if not line.startswith("| ") or line.startswith("| model") or line.startswith("|---"):
            continue
        c = cells(line)
        m = out.setdefault(c[0], {})
        if len(c) == 8 and c[1].startswith("ours "):
            m["ours"] = (float(c[4]), float(c[5]), float(c[6].split()[0]), int(c[6].split("(")[1].rstrip(")")),
                         float(c[7].split()[0]))
        elif len(c) == 8 and c[1].startswith("PyKEEN ") and c[1] != "PyKEEN / ours":
            m["pykeen"] = (float(c[4]), float(c[5]), float(c[6].split()[0]), int(c[6].split("(")[1].rstrip(")")),
                           float(c[7].split()[0]))
        elif len(c) == 8 and c[1] == "PyKEEN / ours":
            m["stop"], m["epoch"] = float(c[6].rstrip("x")), float(c[7].rstrip("x"))
        elif len(c) == 4:
            m["cpu"] = float(c[3].rstrip("x"))
    return (rule.group(1) if rule else "?"), out


def main() -> int:
    """Print the tables (markdown) and write ratios.png."""
    d = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    studies: dict[tuple[str, str], dict[str, list]] = {}
    epochs: dict[str, list[float]] = {}
    for f in sorted(d.glob("t2_*.txt")):
        rule, rows = read_study(f.read_text())
        for model, m in rows.items():
            s = studies.setdefault((model, rule), {"stop": [], "cpu": [], "epoch": [], "mrr": set(), "secs": [], "ms": []})
            o, p = m["ours"], m["pykeen"]
            s["stop"].append(m["stop"])
            s["cpu"].append(m["cpu"])
            s["epoch"].append(m["epoch"])
            s["mrr"].add((o[0], o[1], p[0], p[1], o[3], p[3]))  # type: ignore[index]
            s["secs"].append((o[2], p[2]))  # type: ignore[index]
            s["ms"].append((o[4], p[4]))  # type: ignore[index]
            epochs.setdefault(model, []).append(m["epoch"])  # type: ignore[arg-type]
    for f in sorted(d.glob("epoch_t2_*.txt")):
        seen = set()
        for line in f.read_text().splitlines():
            if ROW.match(line) and not line.startswith("| model") and line not in seen:
                seen.add(line)  # each table is printed twice: as it goes, and at the end
                c = cells(line)
                epochs.setdefault(c[0], []).append(float(c[3].rstrip("x")))
    print("Two threads, session 16: every `t2_*.txt` study run and every `epoch_t2_*.txt` per-epoch run in this folder.\n")
    print("| model | rule | runs | test MRR (Hits@10) ours / PyKEEN | epochs to stop ours / PyKEEN | wall to early stop, "
          "PyKEEN / ours: min / median / max | runs >= 10x | CPU to early stop | per epoch (these runs) |")
    print("|---|---|---:|---|---|---|---:|---|---|")
    for (model, rule), s in sorted(studies.items()):
        mrr = "; ".join(f"{a:.3f} ({b:.3f}) / {c:.3f} ({e:.3f})" for a, b, c, e, _, _ in sorted(s["mrr"]))
        ep = "; ".join(f"{o} / {p}" for *_, o, p in sorted(s["mrr"]))
        met = sum(x >= GOAL_STOP for x in s["stop"])
        print(f"| {model} | {rule} | {len(s['stop'])} | {mrr} | {ep} | {spread(s['stop'])} | {met} of {len(s['stop'])} | "
              f"{spread(s['cpu'])} | {spread(s['epoch'])} |")
    print("\nEach side's median over the runs of its fastest seconds to early stop and of its ms per epoch:\n")
    print("| model | rule | ours s to early stop | PyKEEN s | ours ms per epoch | PyKEEN ms |\n|---|---|---:|---:|---:|---:|")
    for (model, rule), s in sorted(studies.items()):
        med = [statistics.median(x) for x in zip(*s["secs"])] + [statistics.median(x) for x in zip(*s["ms"])]
        print(f"| {model} | {rule} | {med[0]:.3f} | {med[1]:.3f} | {med[2]:.1f} | {med[3]:.1f} |")
    print("\nPer epoch at the same work, 2 threads, every run (the studies' and the --epoch-only runs'):\n")
    print("| model | runs | PyKEEN / ours: min / median / max | runs >= 15x |\n|---|---:|---|---:|")
    for model, xs in sorted(epochs.items()):
        print(f"| {model} | {len(xs)} | {spread(xs)} | {sum(x >= GOAL_EPOCH for x in xs)} of {len(xs)} |")
    plot(studies, epochs, d / "ratios.png")
    return 0


def plot(studies: dict[tuple[str, str], dict[str, list]], epochs: dict[str, list[float]], out: Path) -> None:
    """Every run's ratio as a dot, per model (and rule), with the goal as a line; saved to ``out``."""
    try:
        import matplotlib
    except ImportError:
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    keys = sorted(studies)
    for i, k in enumerate(keys):
        ys = studies[k]["stop"]
        a.scatter([i] * len(ys), ys, color="tab:blue" if k[1] == "1se" else "tab:orange", alpha=0.6)
    a.set_xticks(range(len(keys)), [f"{m}\n{r}" for m, r in keys], fontsize=8)
    a.axhline(GOAL_STOP, color="k", ls="--", lw=1, label="goal: a tenth of PyKEEN's time")
    a.set_yscale("log")
    a.set_ylabel("PyKEEN / ours, wall seconds to early stop")
    a.set_title("Time to early stop (each dot a run; blue 1se, orange best)", fontsize=9)
    a.legend(fontsize=8)
    models = sorted(epochs)
    for i, m in enumerate(models):
        b.scatter([i] * len(epochs[m]), epochs[m], color="tab:green", alpha=0.6)
    b.set_xticks(range(len(models)), models)
    b.axhline(GOAL_EPOCH, color="k", ls="--", lw=1, label="goal: 15x")
    b.set_yscale("log")
    b.set_ylabel("PyKEEN / ours, seconds per epoch at the same work")
    b.set_title("Per epoch, KvsAll against LCWA (each dot a run)", fontsize=9)
    b.legend(fontsize=8)
    fig.suptitle("bt-robot against PyKEEN on THOR_U, 2 threads, both tuned on validation (20 TPE trials; RESCAL 6)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
