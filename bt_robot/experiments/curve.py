"""The learning curve: what the robot knows of facts it was never told, against the questions it asked.

``bt-robot experiment curve`` runs the robot's long run (``--no-render``) for each setting (a
relation rule, with or without the prior) and seed, each in its own run directory (a run already
complete is read, not run again; a run that stopped is resumed), then, from the runs'
``sessions.jsonl`` and ``qa.jsonl`` (a question is a row of ``qa.jsonl``: anything the robot said
to a person that wanted an answer):

- a table per setting and session: questions asked so far, home exam MRR and Hits@10, THOR_U test
  MRR (the general exam), each a mean with its 95 % t interval over the seeds;
- what the questions bought, per setting: new facts per question, answers that named a fact the
  robot already held, the share of "I don't know";
- one PNG: the three exams against the number of questions asked, each seed's curve linearly
  interpolated between its session ends (session 0, before any question, included) on a common
  grid up to the fewest questions any seed of that setting asked (never extrapolated); mean and
  95 % band; on the home exam's panel each seed's floor (the prior alone) and ceiling (offline
  training on every teachable home fact, :mod:`bt_robot.experiments.bounds`);
- questions to reach a target: on each seed the reference setting's (``random``) final home exam
  MRR on that seed; each setting's questions to reach it from each seed's own curve
  (interpolated between session ends, never extrapolated; "not reached" when it does not), and
  its ratio to the reference's on the same seed: medians over seeds with paired bootstrap
  intervals; the reference is not compared with itself.

The exams (:mod:`bt_robot.exam`) hold facts no simulated person teaches. ``--held-out`` says the
seeds were never used to choose settings: give it only when that is so.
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
from dataclasses import dataclass, field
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
        from bt_robot.config import RunConfig

        rule = RunConfig().relation_rule  # the run's default rule, without prior knowledge
        out.append(Setting(f"{rule}, no prior", {"relation_rule": rule, "prior": "none"}))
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
    seconds = _run_to_end(cmd, d, sessions, d.parent / f"seed{seed}.log", f"{setting.label}, seed {seed}: the run")
    log(f"{setting.label}, seed {seed}: done in {seconds:.0f} s")
    return d


def _run_to_end(cmd: list[str], d: Path, sessions: int, log_path: Path, what: str) -> float:
    """Runs ``cmd`` (a ``bt-robot run`` of the run directory ``d``), its output appended to
    ``log_path``; its seconds. A RuntimeError naming ``what`` and the log when it fails or leaves
    ``d`` short of ``sessions`` (exit 3, stopped at ``max_ticks``, is an end)."""
    t0 = time.perf_counter()
    with log_path.open("a") as out:
        proc = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT)
    if proc.returncode not in (0, 3) or not _complete(d, sessions):
        raise RuntimeError(f"{what} failed (exit {proc.returncode}); see {log_path}")
    return time.perf_counter() - t0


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


def run_longer(dirs: dict[str, list[Path]], reference: str, extra: int, jobs: int,
               log: Callable[[str], None] = print) -> dict[str, list[Path]]:
    """Each run of the settings other than ``reference``, continued ``extra`` sessions past its end
    for the questions to a target only: copied to ``seed<k>+<extra>`` beside it and resumed with
    ``--sessions`` that many more (so its first sessions are the run's own, question for question;
    a run that ended its sessions early is continued as it is). A setting better per question
    than the reference ends its sessions with fewer questions, and below the target on a seed
    where it would cross it a few questions later: without this, such a seed reads "not reached"
    because the run stopped, not because the setting failed."""
    import shutil

    from bt_robot.config import load_config

    todo: list[tuple[Path, Path, int]] = []
    for label, ds in dirs.items():
        if label == reference:
            continue
        for d in ds:
            sessions = load_config(d / "config.toml").sessions + extra
            todo.append((d, d.with_name(f"{d.name}+{extra}"), sessions))
    log(f"{len(todo)} runs continued {extra} sessions, {jobs} at a time")

    def one(job: tuple[Path, Path, int]) -> Path:
        src, dst, sessions = job
        if _complete(dst, sessions):
            return dst
        if not (dst / "kb").exists():
            shutil.rmtree(dst, ignore_errors=True)
            shutil.copytree(src, dst)
        seconds = _run_to_end([sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--resume", str(dst),
                               "--sessions", str(sessions)], dst, sessions, dst.with_suffix(".log"),
                              f"{dst}: the continued run")
        log(f"{dst}: continued to {sessions} sessions in {seconds:.0f} s")
        return dst

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        done = list(pool.map(one, todo))
    out: dict[str, list[Path]] = {}
    k = 0
    for label, ds in dirs.items():
        if label != reference:
            out[label] = done[k:k + len(ds)]
            k += len(ds)
    return out


# ---- measuring ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class SeedCurve:
    """One run's exam figures at each session end: x = questions asked so far (0: session 0), a
    question being a row of its ``qa.jsonl`` (anything the robot said to a person that wanted an
    answer: a guess, its "then?" follow-up, a check-back); ``counts``: the run's totals."""

    questions: np.ndarray
    values: dict[str, np.ndarray]  # metric name -> value at each point
    counts: dict[str, float] = field(default_factory=dict)  # qa_rows, new_facts, affirmed, dont_know

    @classmethod
    def from_run(cls, run_dir: Path) -> "SeedCurve":
        """The curve of one run directory (its ``sessions.jsonl``, and its ``qa.jsonl`` for the
        questions; a run without one counts the records' yes/no questions)."""
        from bt_robot.report import read_records

        recs = read_records(run_dir)
        if not recs or recs[0].get("session") != 0:
            raise ValueError(f"{run_dir}: no session-0 record (the exams before any question)")
        qa_path = Path(run_dir) / "qa.jsonl"
        counts: dict[str, float] = {}
        if qa_path.exists():
            rows = [json.loads(line) for line in qa_path.read_text().splitlines() if line.strip()]
            per: dict[int, int] = {}
            for r in rows:
                per[int(r.get("session") or 0)] = per.get(int(r.get("session") or 0), 0) + 1
            q = np.cumsum([0 if r.get("prior") else per.get(int(r["session"]), 0) for r in recs]).astype(float)
            counts = {"qa_rows": float(len(rows)),
                      "dont_know": float(sum(1 for r in rows if r.get("outcome") == "unknown"))}
        else:
            q = np.cumsum([0 if r.get("prior") else int(r.get("questions") or 0) for r in recs]).astype(float)
        taught = [r for r in recs if not r.get("prior")]
        counts["new_facts"] = float(sum(int(r.get("train_facts") or 0) - int(r.get("fleet_facts") or 0) for r in taught))
        counts["affirmed"] = float(sum(int(r.get("affirmed") or 0) for r in taught))
        vals = {name: np.array([float((r.get(part) or {}).get(key, float("nan"))) for r in recs])
                for part, key, name in METRICS}
        return cls(q, vals, counts)

    def at(self, metric: str, grid: np.ndarray) -> np.ndarray:
        """``metric`` linearly interpolated at the grid's question counts (within the run's range:
        :func:`grid_for` never asks beyond the fewest questions a seed asked)."""
        return np.interp(grid, self.questions, self.values[metric])

    def questions_to(self, metric: str, target: float) -> float:
        """The questions after which this run's own curve first reaches ``target``, linearly
        interpolated between its session ends, never extrapolated (inf: not reached)."""
        q, v = self.questions, self.values[metric]
        for i in range(len(q)):
            if not math.isnan(v[i]) and v[i] >= target - 1e-12:
                if i == 0 or math.isnan(v[i - 1]) or v[i] == v[i - 1]:
                    return float(q[i])
                return float(q[i - 1] + (target - v[i - 1]) / (v[i] - v[i - 1]) * (q[i] - q[i - 1]))
        return math.inf


def grid_for(curves: Sequence[SeedCurve], step: float = 5.0) -> np.ndarray:
    """0 to the fewest questions any of ``curves`` asked, every ``step`` questions: where every
    seed's curve is measured or interpolated, never held beyond its end."""
    end = min(float(c.questions[-1]) for c in curves)
    return np.append(np.arange(0.0, end, step), end) if end > 0 else np.array([0.0])


def mean_curve(curves: Sequence[SeedCurve], metric: str, grid: np.ndarray) -> np.ndarray:
    """The seeds' mean of ``metric`` on the grid."""
    return np.mean([c.at(metric, grid) for c in curves], axis=0)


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


def _fmt(v: float, nd: int) -> str:
    return "not reached" if math.isinf(v) or math.isnan(v) else f"{v:.{nd}f}"


def reach_table(curves: dict[str, list[SeedCurve]], reference: str, metric: str = "home exam MRR",
                longer: dict[str, list[SeedCurve]] | None = None) -> tuple[str, dict]:
    """Questions each setting needs to reach, on each seed, the reference's final ``metric`` on
    that seed (every seed has its own exam), from each seed's own curve
    (:meth:`SeedCurve.questions_to`: interpolated between session ends, never extrapolated, inf
    when not reached), and its ratio to the questions the reference needed on the same seed.
    The lists of ``curves`` pair by position (seed). Each figure is the median over seeds (a
    seed that does not reach the target counts as infinitely many questions, so the median says
    "not reached" only when half the seeds miss it), with a paired bootstrap percentile interval
    (:func:`bt_robot.stats.paired_bootstrap`: the seeds resampled together for both settings).
    The reference is not compared with itself. ``longer``: for a setting it names, the curves of
    its runs continued past their end (:func:`run_longer`), whose crossing is read instead; the
    final columns stay the runs' own."""
    from bt_robot.stats import paired_bootstrap

    ref = curves[reference]
    targets = [float(c.values[metric][-1]) for c in ref]
    q_ref = np.array([c.questions_to(metric, t) for c, t in zip(ref, targets)])
    asked_ref = np.array([float(c.questions[-1]) for c in ref])
    rows = [f"Target: on each seed, `{reference}`'s final {metric} on that seed (mean {np.mean(targets):.3f}); "
            f"`{reference}` reaches it after a median of {np.median(q_ref):.0f} questions (it asked "
            f"{np.median(asked_ref):.0f}). Medians over seeds, paired bootstrap 95 % intervals.", "",
            "| setting | seeds | final mean (questions asked) | seeds that reach the target | questions to reach it "
            f"| ratio to `{reference}`'s on the same seed | interval excludes 1 |", "|---|---|---|---|---|---|---|"]
    found: dict = {}
    for label, cs in curves.items():
        if label == reference:
            continue
        if len(cs) != len(ref):
            raise ValueError(f"{label}: {len(cs)} seeds, {reference}: {len(ref)}; they pair by seed")
        cross = (longer or {}).get(label, cs)
        if len(cross) != len(cs):
            raise ValueError(f"{label}: {len(cross)} continued runs for {len(cs)} seeds")
        q = np.array([c.questions_to(metric, t) for c, t in zip(cross, targets)])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(q_ref > 0, q / np.where(q_ref > 0, q_ref, 1.0), np.where(q == 0, 1.0, math.inf))
        q_iv = paired_bootstrap([list(q)], lambda a: float(np.median(a)), seed=1)
        r_iv = paired_bootstrap([list(ratio)], lambda a: float(np.median(a)), seed=2)
        found[label] = {"questions": q_iv, "ratio": r_iv, "per_seed_questions": [float(x) for x in q],
                        "per_seed_ratio": [float(x) for x in ratio]}
        final = np.mean([c.values[metric][-1] for c in cs])
        asked = np.mean([c.questions[-1] for c in cs])
        rows.append(f"| {label} | {len(cs)} | {final:.3f} ({asked:.0f}) | {int(np.isfinite(q).sum())} of {len(q)} "
                    f"| {_fmt(q_iv.mean, 0)} [{_fmt(q_iv.low, 0)}, {_fmt(q_iv.high, 0)}] "
                    f"| {_fmt(r_iv.mean, 2)} [{_fmt(r_iv.low, 2)}, {_fmt(r_iv.high, 2)}] "
                    f"| {'yes' if r_iv.excludes(1.0) else 'no'} |")
    return "\n".join(rows), {"target": float(np.mean(targets)), "targets": targets,
                             "reference_questions": [float(x) for x in q_ref], **found}


def asking_table(curves: dict[str, list[SeedCurve]]) -> tuple[str, dict]:
    """Per setting, what its questions bought (rows of qa.jsonl): new facts per question, answers
    that named a fact the robot already held, and the share of "I don't know"; means ± 95 % t
    intervals over seeds."""
    from bt_robot.stats import mean_ci

    rows = ["| setting | seeds | questions (qa.jsonl rows) | new facts | new facts per question "
            "| answers that named a known fact | \"I don't know\" share |", "|---|---|---|---|---|---|---|"]
    out: dict = {}
    for label, cs in curves.items():
        got = [c.counts for c in cs if c.counts.get("qa_rows")]
        if not got:
            continue
        per = {"questions": mean_ci([g["qa_rows"] for g in got]), "new_facts": mean_ci([g["new_facts"] for g in got]),
               "facts_per_question": mean_ci([g["new_facts"] / g["qa_rows"] for g in got]),
               "affirmed": mean_ci([g["affirmed"] for g in got]),
               "dont_know_share": mean_ci([g["dont_know"] / g["qa_rows"] for g in got])}
        out[label] = per
        rows.append(f"| {label} | {len(got)} | {per['questions'].fmt(0)} | {per['new_facts'].fmt(1)} "
                    f"| {per['facts_per_question'].fmt(3)} | {per['affirmed'].fmt(1)} | {per['dont_know_share'].fmt(3)} |")
    return "\n".join(rows), out


def session_table(results: Sequence[CurveResult], unit: str = "seeds") -> str:
    """The per-session table (Markdown), each cell a mean ± 95 % interval."""
    head = f"| setting | {unit} | after session | questions asked | " + " | ".join(n for _, _, n in METRICS) + " |"
    rows = [head, "|---|---|---|---|" + "---|" * len(METRICS)]
    for r in results:
        for row in r.per_session:
            rows.append(f"| {r.label} | {r.runs} | {row['session']} | {row['questions'].fmt(0)} | "
                        + " | ".join(row[n].fmt(3) for _, _, n in METRICS) + " |")
    return "\n".join(rows)


def bounds_table(curves: dict[str, list[SeedCurve]], bounds: dict[str, list[dict]],
                 metric: str = "home exam MRR", unit: str = "seeds", floor: str = "the prior alone") -> tuple[str, dict]:
    """Per setting: the floor (the prior alone), its final figure, the ceiling (offline training on
    every teachable home fact) and offline training on the facts the run was taught
    (:mod:`bt_robot.experiments.bounds`), each a mean ± 95 % t interval over seeds, and the paired
    difference final − offline on the same facts. ``unit``: what a row's runs are (seeds, homes);
    ``floor``: what the floor is."""
    from bt_robot.stats import mean_ci

    rows = [f"| setting | {unit} | floor: {floor} | final {metric} | ceiling: every teachable home fact, offline "
            "| offline on the facts it was taught | final − offline on the same facts (paired) |",
            "|---|---|---|---|---|---|---|"]
    out: dict = {}

    def col(bs: list[dict], key: str) -> list[float]:
        return [float(b[key]) if b.get(key) is not None else float("nan") for b in bs]

    for label, cs in curves.items():
        bs = bounds.get(label) or []
        if len(bs) != len(cs):
            continue
        final = [float(c.values[metric][-1]) for c in cs]
        same = col(bs, "offline_same_facts")
        per = {"floor": mean_ci(col(bs, "floor")), "final": mean_ci(final), "ceiling": mean_ci(col(bs, "ceiling")),
               "offline_same_facts": mean_ci(same), "final_minus_offline": mean_ci([f - o for f, o in zip(final, same)])}
        out[label] = per
        rows.append(f"| {label} | {len(cs)} | " + " | ".join(per[k].fmt(3) for k in per) + " |")
    return "\n".join(rows), out


def curve_plot(results: Sequence[CurveResult], path: Path, title: str = "", unit: str = "seeds",
               bounds: Sequence[dict] | None = None) -> Path:
    """The exams against the questions asked, one line and band a setting (PNG); with ``bounds``
    (one dict a seed, :func:`bt_robot.experiments.bounds.bounds`), each seed's floor and ceiling
    drawn on the home exam's panel, thin, and their means in black."""
    from bt_robot.plotting import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(1, len(METRICS), figsize=(5 * len(METRICS), 4))
    for r in results:
        for ax, (_, _, name) in zip(axes, METRICS):
            line, = ax.plot(r.grid, r.mean[name], "-", label=f"{r.label} ({r.runs} {unit})")
            ax.fill_between(r.grid, r.low[name], r.high[name], color=line.get_color(), alpha=0.15)
            xs = [row["questions"].mean for row in r.per_session]
            ax.plot(xs, [row[name].mean for row in r.per_session], "o", color=line.get_color(), ms=3)
    if bounds:
        ax = axes[0]
        for key, style, what in (("ceiling", "--", "ceiling: every teachable home fact, offline"),
                                 ("floor", ":", "floor: the prior alone")):
            vals = [float(b[key]) for b in bounds if b.get(key) is not None]
            for v in vals:
                ax.axhline(v, ls=style, color="0.6", lw=0.6)
            if vals:
                ax.axhline(float(np.mean(vals)), ls=style, color="k", lw=1.2, label=f"{what} (mean; grey: each seed)")
    for ax, (_, _, name) in zip(axes, METRICS):
        ax.set(title=name, xlabel="questions asked (rows of qa.jsonl)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 0.9))  # below the ceiling, above the curves
    if title:
        fig.suptitle(title, fontsize=9)
    return save_figure(fig, path, dpi=90)


# ---- the command: bt-robot experiment curve -------------------------------------------------------
def add_arguments(p) -> None:
    """The command's options."""
    from bt_robot.tree.rules import RELATION_RULES

    p.add_argument("--rules", default=",".join(RELATION_RULES),
                   help=f"relation rules to compare, comma-separated (default: all: {', '.join(RELATION_RULES)})")
    p.add_argument("--no-prior", action="store_true", help="also the default rule without prior knowledge")
    p.add_argument("--seed", type=int, default=100, help="first seed (default 100: seeds below 100 chose the settings)")
    p.add_argument("--seeds", type=int, default=10, help="number of seeds (default 10)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--reference", default="random", help="the setting whose final home exam MRR is the target")
    p.add_argument("--runs", type=Path, default=Path("runs/curve"), help="where the runs go (default runs/curve)")
    p.add_argument("--out", type=Path, default=Path("runs/curve/results"), help="tables and plot (default runs/curve/results)")
    p.add_argument("--held-out", action="store_true",
                   help="say in the results that these seeds were never used to choose settings (say it only if true)")
    p.add_argument("--longer", type=int, default=0, metavar="K",
                   help="for the questions to the target only, continue each run of the other settings K sessions "
                        "past its end (copies resumed; the other tables are the runs' own; default 0)")
    p.add_argument("--no-bounds", action="store_true",
                   help="leave out the floor and ceiling (the ceiling trains one embedding offline per run)")


def run(args) -> int:
    """Runs the comparison, then writes its tables, JSON and plot."""
    from bt_robot.errors import UserError
    from bt_robot.tree.rules import RELATION_RULES

    rules = [r.strip() for r in args.rules.split(",") if r.strip()]
    for r in rules:
        if r not in RELATION_RULES:
            raise UserError(f"--rules: {r!r} is not a relation rule; known: {', '.join(RELATION_RULES)}")
    if args.seeds < 2:
        raise UserError(f"--seeds {args.seeds}: an interval needs at least 2 seeds")
    if args.longer < 0:
        raise UserError(f"--longer {args.longer}: the sessions to continue must be 0 or more")
    settings = settings_for(rules, args.no_prior)
    if args.reference not in {s.label for s in settings}:
        raise UserError(f"--reference {args.reference!r} is not among the settings run: "
                        + ", ".join(s.label for s in settings))
    seeds = list(range(args.seed, args.seed + args.seeds))
    dirs = run_grid(settings, seeds, args.runs, args.jobs)
    curves = {label: [SeedCurve.from_run(d) for d in ds] for label, ds in dirs.items()}
    results = measure(curves)
    longer = None
    if args.longer:
        longer = {label: [SeedCurve.from_run(d) for d in ds]
                  for label, ds in run_longer(dirs, args.reference, args.longer, args.jobs).items()}
    reach_md, reach = reach_table(curves, args.reference, longer=longer)
    if longer:
        reach_md = (f"The other settings' crossings are read from their runs continued {args.longer} sessions past "
                    f"their end (`--longer {args.longer}`: each run copied and resumed, so its first sessions are "
                    f"the run's own); `{args.reference}`'s target and every other table are the runs' own.\n\n"
                    + reach_md)
    asking_md, asking = asking_table(curves)
    bounds_md, per_seed = "", None
    bounds_data: dict = {}
    if not args.no_bounds:
        from bt_robot.experiments.bounds import bounds

        got = {label: [bounds(d) for d in ds] for label, ds in dirs.items()}
        bounds_md, bounds_data = bounds_table(curves, got)
        per_seed = got[args.reference]
    args.out.mkdir(parents=True, exist_ok=True)
    png = curve_plot(results, args.out / "learning_curve.png",
                     f"seeds {seeds[0]}-{seeds[-1]}; mean and 95 % interval over seeds", bounds=per_seed)
    chosen = " (never used to choose settings)" if args.held_out else ""
    md = ["# Learning curves on the honest exams", "",
          f"Seeds {seeds[0]}-{seeds[-1]}{chosen}, `bt-robot run --no-render` on the defaults "
          "but for the setting named. A question is a row of the run's qa.jsonl (anything the robot said "
          "to a person that wanted an answer). Mean ± 95 % t interval over seeds.", "",
          "```", "bt-robot experiment curve " + " ".join(sys.argv[3:]) if len(sys.argv) > 3 else "bt-robot experiment curve", "```", "",
          "## Per session", "", session_table(results), "",
          "## What the questions bought", "", asking_md, "",
          "## Questions to reach a target", "", reach_md, ""]
    if bounds_md:
        md += ["## Floor and ceiling", "",
               "Floor: the run's session 0 (the prior alone). Ceiling: offline training on the prior and every "
               "teachable home fact (the household's facts about the home's classes less the prior and the exams), "
               "one session with the run's settings, the same exam and evaluator. Offline on the same facts: the "
               "prior and the facts the run was taught (bt_robot.experiments.bounds).", "", bounds_md, ""]
    md += [f"![learning curve]({png.name})", ""]
    (args.out / "curve.md").write_text("\n".join(md))

    def iv(x) -> list[float]:
        return [x.mean, x.low, x.high]

    (args.out / "curve.json").write_text(json.dumps({
        "seeds": seeds, "reference": args.reference, "target": reach["target"], "targets": reach["targets"],
        "reference_questions_to_target": reach["reference_questions"], "held_out": bool(args.held_out),
        "longer": args.longer,
        "settings": {r.label: {"runs": r.runs, "per_session": [
            {k: (v if isinstance(v, int) else iv(v)) for k, v in row.items()} for row in r.per_session],
            **({"questions_to_target": iv(reach[r.label]["questions"]), "ratio_to_reference": iv(reach[r.label]["ratio"]),
                "per_seed_questions_to_target": reach[r.label]["per_seed_questions"],
                "per_seed_ratio": reach[r.label]["per_seed_ratio"]} if r.label in reach else {}),
            **({"asking": {k: iv(v) for k, v in asking[r.label].items()}} if r.label in asking else {}),
            **({"bounds": {k: iv(v) for k, v in bounds_data[r.label].items()}} if r.label in bounds_data else {}),
            } for r in results},
        "per_seed_bounds": per_seed}, indent=1, default=float) + "\n")
    print("\n".join(md))
    print(f"written to {args.out}")
    return 0
