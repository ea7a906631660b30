"""People who make mistakes: what the robot ends up holding true, by error rate and household size.

``bt-robot experiment mistakes`` runs the robot's long run (``--no-render``) for each error rate of
the simulated people and each household size, with the robot's belief model (bt_robot.belief),
plus two references that believe every answer (``[belief] model = "trust"``): error-free, and at
the middle error rate. Each run is then scored against the household truth (THOR_U's three
splits and the scene: what is true, whether or not a person may tell it):

- new facts held: the person-given facts in ``facts.jsonl`` at the end (what the robot holds true);
- false share: of those, the share the truth lacks;
- true facts: those the truth has, and their ratio to the error-free reference of the same seed;
- questions: the rows of qa.jsonl (every question that wanted an answer: yes/no, open, "Anything
  else?", a check-back), and their ratio to the error-free reference's;
- the home exam's filtered MRR after the last session (bt_robot.exam).

Every figure is a mean with its 95 % t interval over seeds (ratios: the mean of per-seed ratios).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from bt_robot.experiments.curve import Setting, run_grid

REFERENCE = "trust, error 0, 1 person"


@dataclass(frozen=True)
class RunScore:
    """One run, scored against the household truth."""

    new: int
    false: int
    questions: int
    home_mrr: float | None
    doubted: int
    retracted: int

    @property
    def true(self) -> int:
        """New facts the household truth has."""
        return self.new - self.false

    @property
    def false_share(self) -> float:
        """The share of the new facts held that are false (NaN: none held)."""
        return self.false / self.new if self.new else float("nan")


def household_truth(scene: str = "default") -> set[tuple[str, str, str]]:
    """Every true triple of the home: THOR_U's train, valid and test splits, and the scene's."""
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.world.scene import load_scene, resolve_scene

    truth: set[tuple[str, str, str]] = set()
    for split in ("train", "valid", "test"):
        truth |= set(load_tsv(THOR_U_DIR / f"{split}.tsv"))
    return truth | set(load_scene(resolve_scene(scene)).class_facts())


def score_run(run_dir: Path, truth: set[tuple[str, str, str]]) -> RunScore:
    """A finished run's figures (facts.jsonl, qa.jsonl, beliefs.jsonl, sessions.jsonl)."""
    from bt_robot.report import read_records

    facts = [json.loads(line) for line in (run_dir / "facts.jsonl").read_text().splitlines() if line.strip()]
    new = [(f["head"], f["relation"], f["tail"]) for f in facts if f["new"]]
    qa = [json.loads(line) for line in (run_dir / "qa.jsonl").read_text().splitlines() if line.strip()]
    beliefs_path = run_dir / "beliefs.jsonl"
    rows = [json.loads(line) for line in beliefs_path.read_text().splitlines() if line.strip()] \
        if beliefs_path.exists() else []
    records = read_records(run_dir)
    last = records[-1] if records else {}
    return RunScore(
        new=len(new), false=sum(1 for t in new if t not in truth),
        questions=len(qa),
        home_mrr=(last.get("home_exam") or {}).get("mrr"),
        doubted=sum(1 for r in rows if r.get("status") == "doubted"),
        retracted=sum(1 for r in rows if r.get("status") == "retracted"))


def settings_for(error_rates: Sequence[float], households: Sequence[int], sessions: int,
                 relation_rule: str | None = None) -> list[Setting]:
    """The belief settings, and the two references that trust every answer (``relation_rule``:
    every run's, else the run's default)."""
    base: dict = {"sessions": sessions, **({"relation_rule": relation_rule} if relation_rule else {})}
    out = [Setting(REFERENCE, {**base, "human_error_rate": 0.0, "belief": {"model": "trust"}})]
    mid = sorted(error_rates)[len(error_rates) // 2]
    if mid > 0:
        out.append(Setting(f"trust, error {mid:g}, 1 person", {**base, "human_error_rate": mid,
                                                              "belief": {"model": "trust"}}))
    for e in error_rates:
        for n in households:
            out.append(Setting(f"belief, error {e:g}, {n} {'person' if n == 1 else 'people'}",
                               {**base, "human_error_rate": e, "household": n}))
    return out


def bounds_table(dirs: dict[str, list[Path]], scores: dict[str, list[RunScore]]) -> tuple[str, dict]:
    """Each seed's floor (the prior alone) and ceiling (every teachable home fact, offline) of its
    home exam (:func:`bt_robot.experiments.bounds.bounds` of the reference's run of that seed;
    every setting's run of a seed has that seed's exam: checked by its digest), beside each
    setting's final home exam MRR and the share of the way from floor to ceiling it went, per seed."""
    from bt_robot.exam import read_exam
    from bt_robot.experiments.bounds import bounds
    from bt_robot.stats import mean_ci

    ref = dirs[REFERENCE]
    for label, ds in dirs.items():
        for d, r in zip(ds, ref):
            if read_exam(d / "exam").digest != read_exam(r / "exam").digest:
                raise ValueError(f"{d}: another exam than {r}'s; the floor and ceiling are the seed's")
    per_seed = [bounds(d) for d in ref]
    floor = [b["floor"] if b["floor"] is not None else float("nan") for b in per_seed]
    ceiling = [b["ceiling"] if b["ceiling"] is not None else float("nan") for b in per_seed]
    f_ci, c_ci = mean_ci(floor), mean_ci(ceiling)
    lines = ["| setting | floor: the prior alone | final home exam MRR | ceiling: every teachable home fact, offline "
             "| share of the way from floor to ceiling |", "|" + "---|" * 5]
    figures: dict[str, dict] = {"floor": {"mean": f_ci.mean, "per_seed": floor},
                                "ceiling": {"mean": c_ci.mean, "per_seed": ceiling}}
    for label, runs in scores.items():
        final = [r.home_mrr if r.home_mrr is not None else float("nan") for r in runs]
        way = mean_ci([(x - lo) / (hi - lo) if hi > lo else float("nan") for x, lo, hi in zip(final, floor, ceiling)])
        figures[label] = {"share_of_way": [way.mean, way.low, way.high]}
        lines.append(f"| {label} | {f_ci.fmt(3)} | {mean_ci(final).fmt(3)} | {c_ci.fmt(3)} | {way.fmt(2)} |")
    return "\n".join(lines), figures


def table(scores: dict[str, list[RunScore]]) -> tuple[str, dict]:
    """The measured table (markdown) and its figures (for JSON and the plot)."""
    from bt_robot.stats import mean_ci

    ref = scores[REFERENCE]
    head = ("| setting | new facts held | false share | true facts | true / error-free | questions | "
            "questions / error-free | home exam MRR | doubted at the end | retracted |")
    lines = [head, "|" + "---|" * 10]
    figures: dict[str, dict] = {}
    for label, runs in scores.items():
        true_ratio = [r.true / b.true if b.true else float("nan") for r, b in zip(runs, ref)]
        q_ratio = [r.questions / b.questions if b.questions else float("nan") for r, b in zip(runs, ref)]
        f = {"new": mean_ci([r.new for r in runs]), "false_share": mean_ci([r.false_share for r in runs]),
             "true": mean_ci([r.true for r in runs]), "true_ratio": mean_ci(true_ratio),
             "questions": mean_ci([r.questions for r in runs]), "question_ratio": mean_ci(q_ratio),
             "home_mrr": mean_ci([r.home_mrr if r.home_mrr is not None else float("nan") for r in runs]),
             "doubted": mean_ci([r.doubted for r in runs]), "retracted": mean_ci([r.retracted for r in runs])}
        figures[label] = f
        lines.append(f"| {label} | {f['new'].fmt(1)} | {f['false_share'].fmt(3)} | {f['true'].fmt(1)} | "
                     f"{f['true_ratio'].fmt(3)} | {f['questions'].fmt(0)} | {f['question_ratio'].fmt(3)} | "
                     f"{f['home_mrr'].fmt(3)} | {f['doubted'].fmt(1)} | {f['retracted'].fmt(1)} |")
    return "\n".join(lines), figures


def plot(figures: dict[str, dict], path: Path, title: str) -> Path:
    """Three panels: false share, questions / error-free, home exam MRR; a bar a setting with its interval."""
    from bt_robot.plotting import pyplot, save_figure

    plt = pyplot()
    labels = list(figures)
    fig, axes = plt.subplots(1, 3, figsize=(15, 0.45 * len(labels) + 2.2), sharey=True)
    for ax, (key, name) in zip(axes, (("false_share", "false share of the new facts held"),
                                      ("question_ratio", "questions / error-free trusting run"),
                                      ("home_mrr", "home exam MRR after the last session"))):
        means = [figures[k][key].mean for k in labels]
        errs = [figures[k][key].half if figures[k][key].n > 1 else 0 for k in labels]
        colors = ["#999999" if k.startswith("trust") else "#3b75af" for k in labels]
        ax.barh(range(len(labels)), means, xerr=errs, color=colors, capsize=3)
        ax.set_xlabel(name)
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(range(len(labels)), labels)
    axes[0].invert_yaxis()
    axes[0].axvline(0.02, color="#c44", ls="--", lw=1)
    axes[1].axvline(1.3, color="#c44", ls="--", lw=1)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path)


def add_arguments(p) -> None:
    """The command's options."""
    p.add_argument("--error-rates", default="0,0.1,0.2", help="error rates of the simulated people (default 0,0.1,0.2)")
    p.add_argument("--households", default="1,3", help="household sizes (default 1,3)")
    p.add_argument("--sessions", type=int, default=3, help="learning sessions a run (default 3)")
    p.add_argument("--seed", type=int, default=100, help="first seed (default 100: seeds below 100 chose the settings)")
    p.add_argument("--seeds", type=int, default=10, help="number of seeds (default 10)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--runs", type=Path, default=Path("runs/mistakes"), help="where the runs go (default runs/mistakes)")
    p.add_argument("--out", type=Path, default=Path("runs/mistakes/results"), help="table and plot")
    p.add_argument("--relation-rule", default=None, help="every run's relation rule (default: the run's default)")
    p.add_argument("--held-out", action="store_true",
                   help="say in the results that these seeds were never used to choose settings (say it only if true)")
    p.add_argument("--no-bounds", action="store_true",
                   help="leave out each seed's floor and ceiling (the ceiling trains one embedding offline a seed)")


def run(args) -> int:
    """Runs the grid, then writes the tables, JSON and plot."""
    from bt_robot.errors import UserError

    try:
        rates = [float(x) for x in args.error_rates.split(",") if x.strip()]
        sizes = [int(x) for x in args.households.split(",") if x.strip()]
    except ValueError:
        raise UserError(f"--error-rates {args.error_rates!r} / --households {args.households!r}: expected "
                        "comma-separated numbers, e.g. 0,0.1,0.2 and 1,3") from None
    if not rates or not sizes or any(not 0 <= e <= 1 for e in rates) or any(n < 1 for n in sizes):
        raise UserError("--error-rates must be numbers in [0, 1] and --households integers >= 1")
    if args.seeds < 2:
        raise UserError(f"--seeds {args.seeds}: an interval needs at least 2 seeds")
    seeds = list(range(args.seed, args.seed + args.seeds))
    if args.relation_rule is not None:
        from bt_robot.tree.rules import RELATION_RULES

        RELATION_RULES.check(args.relation_rule, "--relation-rule", "bt-robot experiment mistakes")
    settings = settings_for(rates, sizes, args.sessions, args.relation_rule)
    dirs = run_grid(settings, seeds, args.runs, args.jobs)
    truth = household_truth()
    scores = {label: [score_run(d, truth) for d in ds] for label, ds in dirs.items()}
    md_table, figures = table(scores)
    bounds_md, bounds_figures = ("", {}) if args.no_bounds else bounds_table(dirs, scores)
    args.out.mkdir(parents=True, exist_ok=True)
    png = plot(figures, args.out / "mistakes.png", f"seeds {seeds[0]}-{seeds[-1]}, {args.sessions} sessions; "
                                                     "mean and 95 % interval over seeds")
    cmd = "bt-robot experiment mistakes " + " ".join(sys.argv[3:])
    md = ["# People who make mistakes: what the robot holds true", "",
          f"Seeds {seeds[0]}-{seeds[-1]}{' (never used to choose settings)' if args.held_out else ''}, "
          f"{args.sessions} learning sessions of `bt-robot run --no-render` on the defaults but for the setting named"
          f"{f' (relation rule {args.relation_rule})' if args.relation_rule else ''}; mean ± 95 % t interval over "
          "seeds. False: not in the household truth (THOR_U's three splits and the scene). Ratios are per seed, "
          f"against the {REFERENCE!r} run of the same seed.", "", "```", cmd.strip(), "```", "",
          md_table, "", f"![mistakes]({png.name})", ""]
    if bounds_md:
        md += ["## Floor and ceiling", "",
               "Floor: each seed's session 0 (the prior alone). Ceiling: offline training on the prior and every "
               "teachable home fact, one session with the run's settings, the same exam and evaluator "
               "(bt_robot.experiments.bounds; each seed's from its error-free trusting run, whose exam every "
               "setting of the seed shares). The share of the way: (final - floor) / (ceiling - floor), per seed.",
               "", bounds_md, ""]
    (args.out / "mistakes.md").write_text("\n".join(md))
    (args.out / "mistakes.json").write_text(json.dumps(
        {"seeds": seeds, "sessions": args.sessions,
         "settings": {k: {m: [v.mean, v.low, v.high] for m, v in f.items()} for k, f in figures.items()},
         "bounds": bounds_figures,
         "runs": {k: [s.__dict__ for s in v] for k, v in scores.items()}}, indent=1, default=float) + "\n")
    print("\n".join(md))
    print(f"written to {args.out}")
    return 0
