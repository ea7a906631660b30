"""The run's report: Markdown tables and PNG plots from the per-session records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


def _f(v: Any, nd: int = 3) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def _get(rec: dict, part: str, key: str):
    d = rec.get(part) or {}
    return d.get(key)


def _left(r: dict) -> str:
    """'n / m': questions whose (class, relation) had nothing left to find, of those about a
    (class, relation) the simulated person knows any tail of (– with another kind of person, or
    for the prior)."""
    n, m = r.get("nothing_left_questions"), r.get("answerable_questions")
    return "–" if r.get("prior") or m is None else f"{n or 0} / {m}"


def _findable(r: dict) -> str:
    """'share (n)': the share confirmed of the questions that had something to find (the simulated
    person knew a tail the robot did not), and how many there were (–: another kind of person)."""
    n = r.get("findable_questions")
    return "–" if r.get("prior") or n is None else f"{_f(r.get('confirmed_of_findable'))} ({n})"


def main_table(records: list[dict]) -> str:
    """The per-session table of the report: questions, guesses confirmed, facts learnt, the exams, training."""
    rows = [
        "| session | questions | guesses confirmed | share confirmed | of all questions | of embedding guesses | of experience guesses "
        "| nothing left to find | of questions with something to find | facts learnt (new / known already) | home exam MRR | home Hits@10 | THOR_U test MRR | THOR_U Hits@10 "
        "| epochs | train s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        label = f"{r['session']} (prior)" if r.get("prior") else str(r["session"])
        learnt = f"{r.get('train_facts', '–')} / {r.get('affirmed', '–')}" if not r.get("prior") else f"{r.get('train_facts')} prior"
        confirmed = f"{r.get('confirmed', '–')} / {r.get('answered_yes_no', '–')}" if not r.get("prior") else "–"
        rows.append(
            f"| {label} | {r.get('questions', '–') if not r.get('prior') else '–'} | {confirmed} | {_f(r.get('confirmed_share'))} "
            f"| {_f(r.get('confirmed_of_asked'))} | {_f(r.get('embedding_confirmed_share'))} | {_f(r.get('experience_confirmed_share'))} "
            f"| {_left(r)} | {_findable(r)} | {learnt} | {_f(_get(r, 'home_exam', 'mrr'))} | {_f(_get(r, 'home_exam', 'hits10'))} "
            f"| {_f(_get(r, 'thor_u_test', 'mrr'))} | {_f(_get(r, 'thor_u_test', 'hits10'))} "
            f"| {r.get('epochs', '–')} | {_f(r.get('train_seconds'), 1)} |"
        )
    return "\n".join(rows)


def plot(run_dir: Path, records: list[dict]) -> list[Path]:
    """The report's plots (shares confirmed and exam scores per session; loss and validation MRR per epoch)
    into ``run_dir/plots``; their paths."""
    from bt_robot.plotting import pyplot

    plt = pyplot()

    out = []
    plots = run_dir / "plots"
    plots.mkdir(exist_ok=True)
    robot = [r for r in records if not r.get("prior")]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    s = [r["session"] for r in robot]
    axes[0].plot(s, [r.get("confirmed_share") or 0 for r in robot], "o-", color="tab:green", label="of yes / no")
    axes[0].plot(s, [r.get("confirmed_of_asked") or 0 for r in robot], "s--", color="tab:olive", label="of all asked")
    findable = [(r["session"], r["confirmed_of_findable"]) for r in robot if r.get("confirmed_of_findable") is not None]
    if findable:  # simulated person only
        axes[0].plot(*zip(*findable), "^:", color="tab:purple", label="of findable")
    axes[0].set(title="share of guesses confirmed", xlabel="session", ylim=(0, 1))
    axes[0].legend(fontsize=7)
    every = [r["session"] for r in records]  # the prior's session 0 included: where learning starts
    for part, style, name in (("home_exam", "o-", "home exam"), ("thor_u_test", "s--", "THOR_U test")):
        axes[1].plot(every, [_get(r, part, "mrr") or 0 for r in records], style, label=name)
        axes[2].plot(every, [_get(r, part, "hits10") or 0 for r in records], style, label=name)
    axes[1].set(title="filtered MRR on the exams", xlabel="after session (0: prior)", ylim=(0, 1))
    axes[2].set(title="filtered Hits@10 on the exams", xlabel="after session (0: prior)", ylim=(0, 1))
    axes[1].legend(fontsize=8)
    out.append(_save(fig, axes, plots / "sessions.png"))

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for r in records:
        lbl = f"S{r['session']}" + (" (prior)" if r.get("prior") else "")
        if r.get("loss"):
            axes[0].plot(range(1, len(r["loss"]) + 1), r["loss"], label=lbl)
        if r.get("valid_mrr"):
            axes[1].plot(range(1, len(r["valid_mrr"]) + 1), r["valid_mrr"], label=lbl)
    axes[0].set(title="training loss per epoch", xlabel="epoch")
    axes[1].set(title="validation MRR per epoch", xlabel="epoch")
    axes[0].legend(fontsize=7)
    out.append(_save(fig, axes, plots / "curves.png"))
    return out


def _save(fig, axes, path: Path) -> Path:
    for ax in axes:
        ax.grid(alpha=0.3)
    from bt_robot.plotting import save_figure

    return save_figure(fig, path, dpi=90)


def belief_section(records: list[dict], belief: dict) -> list[str]:
    """What the robot believes of what people said, and of the people, after each session
    (bt_robot.belief); nothing when it trusted every answer."""
    rows = [r for r in records if r.get("beliefs") is not None]
    if not rows:
        return []
    statuses = ("held", "doubted", "disbelieved", "retracted")
    out = ["## Belief in what people said", "",
           "Person-given triples by the robot's belief (docs/belief.md): held (a fact, trained on), doubted "
           "(kept as answers, asked again), disbelieved, retracted; and each person's estimated sensitivity "
           "(says it holds, of what is true) / specificity (says it does not, of what is false), with the "
           f"answers the estimate rests on. Model `{belief.get('model', 'dawid_skene')}`.", "",
           "| session | " + " | ".join(statuses) + " | people |", "|---|" + "---|" * (len(statuses) + 1)]
    for r in rows:
        people = "; ".join(f"{name} {p['sensitivity']:.2f} / {p['specificity']:.2f} ({p['answers']})"
                           for name, p in sorted((r.get("people") or {}).items()))
        out.append(f"| {r['session']} | " + " | ".join(str(r["beliefs"].get(k, 0)) for k in statuses) + f" | {people} |")
    return out + [""]


def write_report(run_dir: Path, config, records: list[dict]) -> Path:
    """Writes ``run_dir/report.md`` (settings, the per-session table, beliefs, plots); its path."""
    run_dir = Path(run_dir)
    pngs = plot(run_dir, records) if records else []
    c = config
    lines = [
        f"# bt-robot run: {run_dir.name}",
        "",
        f"Scene `{c.scene}`, prior knowledge `{_prior_label(vars(c))}`, human `{c.human}` (error rate {c.human_error_rate}, "
        f"don't-know rate {c.human_dont_know_rate}{', closed world' if getattr(c, 'human_closed_world', False) else ''}), training condition `{c.condition}`, relation rule "
        f"`{c.relation_rule}`, seed {c.seed}. Filtered ranking against every known true triple.",
        "",
        "## Per learning session",
        "",
        "Share confirmed: the robot's yes/no guesses that the person confirmed, of those answered yes or no "
        "(all; those the embedding made; those its own sightings gave, for the spatial relations), and of "
        "all questions asked (\"I don't know\" included). Nothing left to find (simulated person only): "
        "questions about a class and relation whose every tail the person knows the robot knew already, "
        "of the questions about one the person knows any tail of: they can only be answered no. Of questions "
        "with something to find (simulated person only; \"findable\" in the plot): the share confirmed of the questions about a class and "
        "relation of which the person knew a tail the robot did not (how many in brackets): how often it guessed "
        "right where guessing right was possible. Facts learnt: new facts people gave (all trained on), and "
        "answers that named a fact the robot already held (kept as answers, not stored or trained again). "
        f"Home exam: {c.exam_share:.0%} of this home's facts the prior lacks, held out (never told, never "
        "trained on); THOR_U test: the general exam, THOR_U's test split less what this home's scene shows "
        "(no person knows it). See docs/robot.md, \"The exams\".",
        "",
        main_table(records),
        "",
    ]
    lines += belief_section(records, getattr(c, "belief", {}) or {})
    for p in pngs:
        lines += [f"![{p.stem}](plots/{p.name})", ""]
    path = run_dir / "report.md"
    path.write_text("\n".join(lines))
    return path


def read_records(run_dir: Path) -> list[dict]:
    """A run's per-session records, the last one of each session (a resumed session may repeat;
    a line cut by a crash is skipped)."""
    import json

    by: dict[int, dict] = {}
    path = Path(run_dir) / "sessions.jsonl"
    if not path.exists():
        return []
    for line in path.read_text().splitlines():
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            continue
        by[r["session"]] = r
    return [by[k] for k in sorted(by)]


@dataclass(frozen=True)
class LoadedRun:
    """A run directory read once: its ``[run]`` settings and its per-session records."""

    path: Path
    settings: dict
    records: list[dict]

    @property
    def robot(self) -> list[dict]:
        """The robot's sessions (the prior's session 0 left out)."""
        return [r for r in self.records if not r.get("prior")]


def load_runs(run_dirs: list[Path]) -> list[LoadedRun]:
    """Each run's ``config.toml`` ``[run]`` table (empty if missing) and records, read once."""
    import tomllib

    out = []
    for d in map(Path, run_dirs):
        cfg = d / "config.toml"
        settings = tomllib.loads(cfg.read_text()).get("run", {}) if cfg.exists() else {}
        out.append(LoadedRun(d, settings, read_records(d)))
    return out


def compare_runs(runs: list[LoadedRun]) -> str:
    """One row a run: first and last robot session's share confirmed, home exam MRR, THOR_U test MRR."""
    rows = ["| run | prior | rule | seed | share confirmed, first -> last | confirmed of all questions, first -> last "
            "| embedding guesses confirmed, first -> last | of questions with something to find, first -> last "
            "| home exam MRR, first -> last | home Hits@10 last | THOR_U test MRR, prior -> last | questions |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for run in runs:
        recs, cfg = run.robot, run.settings
        if not recs:
            continue
        prior_rec = [r for r in run.records if r.get("prior")]
        first, last = recs[0], recs[-1]
        thor0 = _get(prior_rec[0], "thor_u_test", "mrr") if prior_rec else _get(first, "thor_u_test", "mrr")
        rows.append(
            f"| {run.path.name} | {_prior_label(cfg)} | {cfg.get('relation_rule', '?')} | {cfg.get('seed', '?')} "
            f"| {_f(first.get('confirmed_share'))} -> {_f(last.get('confirmed_share'))} "
            f"| {_f(first.get('confirmed_of_asked'))} -> {_f(last.get('confirmed_of_asked'))} "
            f"| {_f(first.get('embedding_confirmed_share'))} -> {_f(last.get('embedding_confirmed_share'))} "
            f"| {_f(first.get('confirmed_of_findable'))} -> {_f(last.get('confirmed_of_findable'))} "
            f"| {_f(_get(first, 'home_exam', 'mrr'))} -> {_f(_get(last, 'home_exam', 'mrr'))} | {_f(_get(last, 'home_exam', 'hits10'))} "
            f"| {_f(thor0)} -> {_f(_get(last, 'thor_u_test', 'mrr'))} | {sum(r.get('questions', 0) for r in recs)} |"
        )
    return "\n".join(rows)


# ---- several runs of the same settings: means over seeds -----------------------------------------
GROUP_METRICS = (("confirmed_share", "share confirmed (yes / no answers)"),
                 ("confirmed_of_asked", "share confirmed (all questions)"),
                 ("confirmed_of_findable", "share confirmed (questions with something to find)"),
                 ("home_mrr", "home exam MRR"),
                 ("thor_mrr", "THOR_U test MRR"))
_NESTED = {"home_mrr": ("home_exam", "mrr"), "thor_mrr": ("thor_u_test", "mrr")}


def _metric(rec: dict, key: str) -> float | None:
    return _get(rec, *_NESTED[key]) if key in _NESTED else rec.get(key)


def _knows_general(settings: dict) -> bool:
    """Whether a run's prior is general knowledge (bt_robot.config.PRIOR_KNOWLEDGE; a name no
    longer registered counts as one)."""
    from bt_robot.config import PRIOR_KNOWLEDGE

    known = PRIOR_KNOWLEDGE.get(str(settings.get("prior", "?")))
    return known is None or known.general


def _prior_label(settings: dict) -> str:
    """'thor_u', 'none', or 'thor_u 50%' for a run that knew only part of the prior."""
    prior, share = str(settings.get("prior", "?")), float(settings.get("prior_share", 1.0))
    return f"{prior} {share:.0%}" if _knows_general(settings) and share < 1 else prior


def run_groups(runs: list[LoadedRun]) -> dict[tuple[str, str], list[list[dict]]]:
    """The runs' robot-session records grouped by (prior, relation rule): one list per run."""
    groups: dict[tuple[str, str], list[list[dict]]] = {}
    for run in runs:
        if run.robot:
            key = (_prior_label(run.settings), str(run.settings.get("relation_rule", "?")))
            groups.setdefault(key, []).append(run.robot)
    return groups


def _per_session(runs: list[list[dict]], key: str) -> list[tuple[int, float, float, int]]:
    """(session, mean, std, runs) of ``key`` over the runs, for each session some run has."""
    import numpy as np

    by: dict[int, list[float]] = {}
    for recs in runs:
        for r in recs:
            v = _metric(r, key)
            if v is not None:
                by.setdefault(int(r["session"]), []).append(float(v))
    return [(s, float(np.mean(v)), float(np.std(v)), len(v)) for s, v in sorted(by.items())]


def group_table(runs: list[LoadedRun]) -> str:
    """Per (prior, rule): each metric per session as mean ± std over the runs (seeds)."""
    groups = run_groups(runs)
    if not groups:
        return "(no robot session in these runs)"
    n_s = max(len(recs) for group in groups.values() for recs in group)
    head = "| prior | rule | runs | metric | " + " | ".join(f"session {i}" for i in range(1, n_s + 1)) + " |"
    rows = [head, "|" + "---|" * (4 + n_s)]
    for (prior, rule), group in sorted(groups.items()):
        for key, name in GROUP_METRICS:
            cells = {s: f"{m:.2f} ± {sd:.2f}" for s, m, sd, _ in _per_session(group, key)}
            rows.append(f"| {prior} | {rule} | {len(group)} | {name} | "
                        + " | ".join(cells.get(i, "–") for i in range(1, n_s + 1)) + " |")
        q = [sum(r.get("questions", 0) for r in recs) for recs in group]
        rows.append(f"| {prior} | {rule} | {len(group)} | questions in the run | {sum(q) / len(q):.0f} (mean) |"
                    + " |" * (n_s - 1))
    return "\n".join(rows)


def group_plot(runs: list[LoadedRun], path: Path) -> Path | None:
    """One line per (prior, rule) for each metric of :data:`GROUP_METRICS`, mean over the runs
    with a band of one standard deviation."""
    groups = run_groups(runs)
    if not groups:
        return None
    from bt_robot.plotting import pyplot

    plt = pyplot()
    general = {_prior_label(run.settings) for run in runs if _knows_general(run.settings)}
    fig, axes = plt.subplots(1, len(GROUP_METRICS), figsize=(4.4 * len(GROUP_METRICS), 3.6))
    for (prior, rule), group in sorted(groups.items()):
        for ax, (key, name) in zip(axes, GROUP_METRICS):
            pts = _per_session(group, key)
            if not pts:
                continue
            s = [p[0] for p in pts]
            m = [p[1] for p in pts]
            sd = [p[2] for p in pts]
            line, = ax.plot(s, m, "o-" if prior in general else "s--", label=f"{prior}, {rule} ({len(group)})")
            ax.fill_between(s, [a - b for a, b in zip(m, sd)], [a + b for a, b in zip(m, sd)],
                            color=line.get_color(), alpha=0.12)
            ax.set(title=name, xlabel="session", ylim=(0, 1))
    axes[0].legend(fontsize=7)
    from bt_robot.plotting import save_figure

    return save_figure(fig, path)
