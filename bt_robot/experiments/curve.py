"""The learning curve: what the robot knows of facts it was never told, against the questions it asked.

``bt-robot experiment curve`` runs the robot's long run (``--no-render``) for each setting (a
relation rule, with or without the prior) and seed, each in its own run directory (a run already
complete is read, not run again; a run that stopped is resumed), then, from the runs'
``sessions.jsonl``:

- a table per setting and session: questions asked so far, home exam MRR and Hits@10, THOR_U test
  MRR (the general exam), each a mean with its 95 % t interval over the seeds;
- one PNG: the three exams against the number of questions asked, each seed's curve linearly
  interpolated between its session ends (session 0, before any question, included) on a common
  grid up to the fewest questions any seed of that setting asked; mean and 95 % band;
- questions to reach a target: the reference setting's (``random``) final mean home exam MRR;
  for each setting, the first grid point at which its mean curve reaches the target, and its
  ratio to the reference's, with a bootstrap interval over seeds.

The exams (:mod:`bt_robot.exam`) hold facts no simulated person teaches; settings were chosen on
other seeds (docs/robot.md says which).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
import tomllib
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

METRICS = (("home_exam", "mrr", "home exam MRR"), ("home_exam", "hits10", "home exam Hits@10"),
           ("thor_u_test", "mrr", "THOR_U test MRR"))


@dataclass(frozen=True)
class Setting:
    """A setting of the comparison: its label and its ``[run]`` settings over the defaults."""

    label: str
    run: dict  # [run] settings over the defaults

    def config_toml(self, seed: int) -> str:
        """The run's config.toml for ``seed`` (render off)."""
        from bt_robot.config import load_config

        cfg = load_config(None, {**self.run, "seed": seed})
        cfg.world = {**cfg.world, "render": False}
        return cfg.to_toml()


def settings_for(rules: Sequence[str], no_prior: bool) -> list[Setting]:
    """One setting a rule, and the default rule without prior knowledge if asked."""
    out = [Setting(r, {"relation_rule": r}) for r in rules]
    if no_prior:
        out.append(Setting("least_known, no prior", {"relation_rule": "least_known", "prior": "none"}))
    return out


# ---- running ------------------------------------------------------------------------------------
def _complete(run_dir: Path, sessions: int) -> bool:
    """Whether the run ended: every session trained, or its sessions ended early when a round of
    exploration found nothing to ask and nothing was left to train on (``ended_early`` in its
    state.json), or its safety stop (``max_ticks``) reached first (its report is written either
    way)."""
    from bt_robot.report import read_records

    if not (run_dir / "report.md").exists():
        return False
    if any(r.get("session") == sessions for r in read_records(run_dir)):
        return True
    state = json.loads((run_dir / "state.json").read_text()) if (run_dir / "state.json").exists() else {}
    if state.get("ended_early"):
        return True
    cfg = tomllib.loads((run_dir / "config.toml").read_text()).get("run", {})
    return int(state.get("ticks", 0)) >= int(cfg.get("max_ticks", 400_000))


def run_one(setting: Setting, seed: int, runs: Path, log: Callable[[str], None]) -> Path:
    """One run of ``setting`` with ``seed`` in ``runs/<label>/seed<seed>`` (resumed if it stopped)."""
    from bt_robot.config import load_config

    d = runs / setting.label.replace(", ", "_").replace(" ", "_") / f"seed{seed}"
    sessions = load_config(None, setting.run).sessions
    if _complete(d, sessions):
        return d
    d.parent.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "bt_robot.cli", "run", "--no-render"]
    if (d / "kb").exists():
        cmd += ["--resume", str(d)]
    else:
        cfg = d.parent / f"seed{seed}.toml"
        cfg.write_text(setting.config_toml(seed))
        cmd += ["--config", str(cfg), "--run-dir", str(d)]
    t0 = time.perf_counter()
    with (d.parent / f"seed{seed}.log").open("a") as out:
        proc = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT)
    if proc.returncode not in (0, 3) or not _complete(d, sessions):  # 3: stopped at max_ticks
        raise RuntimeError(f"{setting.label}, seed {seed}: the run failed (exit {proc.returncode}); see {d.parent}/seed{seed}.log")
    log(f"{setting.label}, seed {seed}: done in {time.perf_counter() - t0:.0f} s")
    return d


def run_grid(settings: Sequence[Setting], seeds: Sequence[int], runs: Path, jobs: int,
             log: Callable[[str], None] = print) -> dict[str, list[Path]]:
    """Every setting with every seed, ``jobs`` runs at a time; the run directories by label."""
    todo = [(s, k) for s in settings for k in seeds]
    log(f"{len(todo)} runs ({len(settings)} settings x {len(seeds)} seeds), {jobs} at a time, in {runs}")
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        dirs = list(pool.map(lambda sk: run_one(sk[0], sk[1], runs, log), todo))
    out: dict[str, list[Path]] = {}
    for (s, _), d in zip(todo, dirs):
        out.setdefault(s.label, []).append(d)
    return out


# ---- measuring ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class SeedCurve:
    """One run's exam figures at each session end: x = questions asked so far (0: session 0)."""

    questions: np.ndarray
    values: dict[str, np.ndarray]  # metric name -> value at each point

    @classmethod
    def from_run(cls, run_dir: Path) -> "SeedCurve":
        """The curve of one run directory (its ``sessions.jsonl``)."""
        from bt_robot.report import read_records

        recs = read_records(run_dir)
        if not recs or recs[0].get("session") != 0:
            raise ValueError(f"{run_dir}: no session-0 record (the exams before any question)")
        q = np.cumsum([0 if r.get("prior") else int(r.get("questions") or 0) for r in recs]).astype(float)
        vals = {name: np.array([float((r.get(part) or {}).get(key, float("nan"))) for r in recs])
                for part, key, name in METRICS}
        return cls(q, vals)

    def at(self, metric: str, grid: np.ndarray) -> np.ndarray:
        """``metric`` linearly interpolated at the grid's question counts."""
        return np.interp(grid, self.questions, self.values[metric])


def grid_for(curves: Sequence[SeedCurve], step: float = 5.0) -> np.ndarray:
    """0 to the most questions any of ``curves`` asked, every ``step`` questions. A seed's curve
    is held at its last value after its last session (:meth:`SeedCurve.at`: what it knew when
    its run ended), so the mean curve's last point is the mean of the seeds' final figures."""
    end = max(float(c.questions[-1]) for c in curves)
    return np.append(np.arange(0.0, end, step), end)


def mean_curve(curves: Sequence[SeedCurve], metric: str, grid: np.ndarray) -> np.ndarray:
    """The seeds' mean of ``metric`` on the grid."""
    return np.mean([c.at(metric, grid) for c in curves], axis=0)


def questions_to_reach(curves: Sequence[SeedCurve], metric: str, target: float, grid: np.ndarray) -> float:
    """The first grid point where the mean curve reaches ``target`` (inf: not within the grid)."""
    m = mean_curve(curves, metric, grid)
    hit = np.nonzero(m >= target - 1e-12)[0]
    return float(grid[hit[0]]) if len(hit) else math.inf


@dataclass(frozen=True)
class CurveResult:
    """One setting's figures: per session, and on the question grid with a 95 % band."""

    label: str
    runs: int
    per_session: list[dict]  # session -> {"questions": Interval, metric: Interval}
    grid: np.ndarray
    mean: dict[str, np.ndarray]
    low: dict[str, np.ndarray]
    high: dict[str, np.ndarray]


def measure(curves: dict[str, list[SeedCurve]]) -> list[CurveResult]:
    """Per setting: the per-session means and the grid's mean curves with intervals."""
    from bt_robot.stats import mean_ci

    out = []
    for label, cs in curves.items():
        n_points = min(len(c.questions) for c in cs)
        per = []
        for i in range(n_points):
            row = {"session": i, "questions": mean_ci([float(c.questions[i]) for c in cs])}
            for _, _, name in METRICS:
                row[name] = mean_ci([float(c.values[name][i]) for c in cs])
            per.append(row)
        grid = grid_for(cs)
        mean, low, high = {}, {}, {}
        for _, _, name in METRICS:
            ivs = [mean_ci(list(col)) for col in np.array([c.at(name, grid) for c in cs]).T]
            mean[name] = np.array([iv.mean for iv in ivs])
            low[name] = np.array([iv.low for iv in ivs])
            high[name] = np.array([iv.high for iv in ivs])
        out.append(CurveResult(label, len(cs), per, grid, mean, low, high))
    return out


def reach_table(curves: dict[str, list[SeedCurve]], reference: str, metric: str = "home exam MRR") -> tuple[str, dict]:
    """Questions each setting needs to reach the reference's final mean ``metric``, and the ratio
    to the questions the reference needs (its mean curve's first crossing), with bootstrap
    intervals over seeds (each setting's seeds resampled)."""
    from bt_robot.stats import bootstrap

    ref = curves[reference]

    def target_of(cs) -> float:
        return float(np.mean([c.values[metric][-1] for c in cs]))

    target = target_of(ref)

    def q_of(cs, goal: float = target) -> float:
        return questions_to_reach(cs, metric, goal, grid_for(cs, step=1.0))

    q_ref = q_of(ref)
    rows = [f"Target: `{reference}`'s final mean {metric}, **{target:.3f}**; `{reference}`'s mean curve "
            f"reaches it after {q_ref:.0f} questions.", "",
            "| setting | runs | final mean (questions asked) | questions to reach the target (95 % bootstrap interval) "
            f"| ratio to `{reference}`'s | interval excludes 1 |", "|---|---|---|---|---|---|"]
    found = {}

    def fmt(v: float, nd: int) -> str:
        return "not reached" if math.isinf(v) or math.isnan(v) else f"{v:.{nd}f}"

    for label, cs in curves.items():
        q = bootstrap([cs], q_of, seed=1)
        def ratio_of(a, b) -> float:
            goal = target_of(b)  # the resampled reference's own final mean, which it reaches by construction
            qa, qb = q_of(a, goal), q_of(b, goal)
            if math.isinf(qb):
                return math.nan
            if qb == 0:  # the resampled reference's start already reaches its own final mean
                return 1.0 if qa == 0 else math.inf
            return qa / qb

        ratio = bootstrap([cs, ref], ratio_of, seed=2)
        found[label] = {"questions": q, "ratio": ratio}
        final = np.mean([c.values[metric][-1] for c in cs])
        asked = np.mean([c.questions[-1] for c in cs])
        rows.append(f"| {label} | {len(cs)} | {final:.3f} ({asked:.0f}) | {fmt(q.mean, 0)} [{fmt(q.low, 0)}, {fmt(q.high, 0)}] "
                    f"| {fmt(ratio.mean, 2)} [{fmt(ratio.low, 2)}, {fmt(ratio.high, 2)}] "
                    f"| {'yes' if ratio.excludes(1.0) else 'no'} |")
    return "\n".join(rows), {"target": target, **found}


def session_table(results: Sequence[CurveResult], unit: str = "seeds") -> str:
    """The per-session table (Markdown), each cell a mean ± 95 % interval."""
    head = f"| setting | {unit} | after session | questions asked | " + " | ".join(n for _, _, n in METRICS) + " |"
    rows = [head, "|---|---|---|---|" + "---|" * len(METRICS)]
    for r in results:
        for row in r.per_session:
            rows.append(f"| {r.label} | {r.runs} | {row['session']} | {row['questions'].fmt(0)} | "
                        + " | ".join(row[n].fmt(3) for _, _, n in METRICS) + " |")
    return "\n".join(rows)


def curve_plot(results: Sequence[CurveResult], path: Path, title: str = "", unit: str = "seeds") -> Path:
    """The exams against the questions asked, one line and band a setting (PNG)."""
    from bt_robot.plotting import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(1, len(METRICS), figsize=(5 * len(METRICS), 4))
    for r in results:
        for ax, (_, _, name) in zip(axes, METRICS):
            line, = ax.plot(r.grid, r.mean[name], "-", label=f"{r.label} ({r.runs} {unit})")
            ax.fill_between(r.grid, r.low[name], r.high[name], color=line.get_color(), alpha=0.15)
            xs = [row["questions"].mean for row in r.per_session]
            ax.plot(xs, [row[name].mean for row in r.per_session], "o", color=line.get_color(), ms=3)
    for ax, (_, _, name) in zip(axes, METRICS):
        ax.set(title=name, xlabel="questions asked")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    return save_figure(fig, path, dpi=90)


# ---- the command: bt-robot experiment curve -------------------------------------------------------
def add_arguments(p) -> None:
    """The command's options."""
    from bt_robot.config import RELATION_RULES

    p.add_argument("--rules", default=",".join(RELATION_RULES),
                   help=f"relation rules to compare, comma-separated (default: all: {', '.join(RELATION_RULES)})")
    p.add_argument("--no-prior", action="store_true", help="also the default rule without prior knowledge")
    p.add_argument("--seed", type=int, default=100, help="first seed (default 100: seeds below 100 chose the settings)")
    p.add_argument("--seeds", type=int, default=10, help="number of seeds (default 10)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--reference", default="random", help="the setting whose final home exam MRR is the target")
    p.add_argument("--runs", type=Path, default=Path("runs/curve"), help="where the runs go (default runs/curve)")
    p.add_argument("--out", type=Path, default=Path("runs/curve/results"), help="tables and plot (default runs/curve/results)")


def run(args) -> int:
    """Runs the comparison, then writes its tables, JSON and plot."""
    from bt_robot.config import RELATION_RULES
    from bt_robot.errors import UserError

    rules = [r.strip() for r in args.rules.split(",") if r.strip()]
    for r in rules:
        if r not in RELATION_RULES:
            raise UserError(f"--rules: {r!r} is not a relation rule; known: {', '.join(RELATION_RULES)}")
    if args.seeds < 2:
        raise UserError(f"--seeds {args.seeds}: an interval needs at least 2 seeds")
    settings = settings_for(rules, args.no_prior)
    if args.reference not in {s.label for s in settings}:
        raise UserError(f"--reference {args.reference!r} is not among the settings run: "
                        + ", ".join(s.label for s in settings))
    seeds = list(range(args.seed, args.seed + args.seeds))
    dirs = run_grid(settings, seeds, args.runs, args.jobs)
    curves = {label: [SeedCurve.from_run(d) for d in ds] for label, ds in dirs.items()}
    results = measure(curves)
    reach_md, reach = reach_table(curves, args.reference)
    args.out.mkdir(parents=True, exist_ok=True)
    png = curve_plot(results, args.out / "learning_curve.png",
                     f"seeds {seeds[0]}-{seeds[-1]}; mean and 95 % interval over seeds")
    md = ["# Learning curves on the honest exams", "",
          f"Seeds {seeds[0]}-{seeds[-1]} (never used to choose settings), `bt-robot run --no-render` on the defaults "
          "but for the setting named. Mean ± 95 % t interval over seeds.", "",
          "```", "bt-robot experiment curve " + " ".join(sys.argv[3:]) if len(sys.argv) > 3 else "bt-robot experiment curve", "```", "",
          "## Per session", "", session_table(results), "",
          "## Questions to reach a target", "", reach_md, "",
          f"![learning curve]({png.name})", ""]
    (args.out / "curve.md").write_text("\n".join(md))
    (args.out / "curve.json").write_text(json.dumps({
        "seeds": seeds, "target": reach["target"],
        "settings": {r.label: {"runs": r.runs, "per_session": [
            {k: (v if isinstance(v, int) else [v.mean, v.low, v.high]) for k, v in row.items()} for row in r.per_session],
            "questions_to_target": [reach[r.label]["questions"].mean, reach[r.label]["questions"].low,
                                    reach[r.label]["questions"].high],
            "ratio_to_reference": [reach[r.label]["ratio"].mean, reach[r.label]["ratio"].low,
                                   reach[r.label]["ratio"].high]} for r in results}}, indent=1, default=float) + "\n")
    print("\n".join(md))
    print(f"written to {args.out}")
    return 0
