"""The continual session protocol (Daruna et al., RA-L 2021) on any knowledge graph.

:func:`split_sessions` cuts a graph's train / valid / test splits into learning sessions
(by triples, by entities -- later sessions bring new entities -- or by relations), seeded.
:func:`run_protocol` learns them one after another with a strategy and, after each, evaluates
the test split of every session seen so far: the lower-triangular matrices of MRR and
Hits@10, plus average MRR, backward transfer / forgetting, forward transfer and the learning
curves.  :func:`write_outputs` writes Markdown, CSV, JSON and PNG plots.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import random
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from bt_robot.errors import UserError
from bt_robot.kge import ContinualLearner, KGEConfig, SessionResult, Triple
from bt_robot.plotting import pyplot, save_figure

SPLITS = ("triples", "entities", "relations")


@dataclass
class Session:
    """One learning session's triples: what it trains on, validates on and is tested on."""

    train: list[Triple]
    valid: list[Triple]
    test: list[Triple]


@dataclass
class SessionStats:
    """A session's sizes, the entities and relations it brings first, and the share of all entities seen so far."""

    session: int
    train: int
    valid: int
    test: int
    new_entities: int
    new_relations: int
    entity_coverage: float


def _normalise_split(by: str) -> str:
    by = {"triple": "triples", "entity": "entities", "relation": "relations"}.get(by, by)
    if by not in SPLITS:
        raise UserError(f"split {by!r}: expected one of {', '.join(SPLITS)} (or entity, relation, triple)")
    return by


def split_sessions(train: Sequence[Triple], valid: Sequence[Triple], test: Sequence[Triple], n: int,
                   by: str = "entities", seed: int = 0) -> tuple[list[Session], list[SessionStats], int]:
    """Cut the splits into ``n`` sessions; return them, their statistics and the count of
    valid/test triples dropped because their entities never occur in any session's train."""
    by = _normalise_split(by)
    if n < 1:
        raise UserError(f"--sessions {n}: expected at least 1")
    if len(train) < n:
        raise UserError(f"cannot cut {len(train)} training triples into {n} sessions")
    rng = random.Random(seed)
    tr = list(train)

    def cut(seq: list[Triple]) -> list[list[Triple]]:
        ends = [round(i * len(seq) / n) for i in range(n + 1)]
        return [seq[ends[i]:ends[i + 1]] for i in range(n)]

    if by == "triples":
        rng.shuffle(tr)
        chunks = cut(tr)
    elif by == "entities":
        ents = sorted({x for h, _, t in tr for x in (h, t)})
        rng.shuffle(ents)
        pos = {e: i for i, e in enumerate(ents)}
        chunks = cut(sorted(tr, key=lambda x: (max(pos[x[0]], pos[x[2]]), rng.random())))
    else:
        rels = sorted({r for _, r, _ in tr})
        if len(rels) < n:
            raise UserError(f"cannot cut {len(rels)} relations into {n} sessions")
        rng.shuffle(rels)
        # greedy: give the next-largest relation to the session with the fewest triples
        sizes = Counter(r for _, r, _ in tr)
        group: dict[str, int] = {}
        load = [0] * n
        for r in sorted(rels, key=lambda r: -sizes[r]):
            i = load.index(min(load))
            group[r] = i
            load[i] += sizes[r]
        chunks = [[x for x in tr if group[x[1]] == i] for i in range(n)]
    first_e: dict[str, int] = {}
    first_r: dict[str, int] = {}
    for i, ch in enumerate(chunks):
        for h, r, t in ch:
            first_e.setdefault(h, i)
            first_e.setdefault(t, i)
            first_r.setdefault(r, i)
    sessions = [Session(list(ch), [], []) for ch in chunks]
    dropped = 0
    for split, attr in ((valid, "valid"), (test, "test")):
        for h, r, t in split:
            if h not in first_e or t not in first_e or r not in first_r:
                dropped += 1
                continue
            i = max(first_e[h], first_e[t], first_r[r])
            if by == "relations":
                i = max(i, group[r])
            getattr(sessions[i], attr).append((h, r, t))
    stats = []
    n_all = len(first_e)
    seen: set[str] = set()
    for i, s in enumerate(sessions):
        session_ents = {x for h, _, t in s.train for x in (h, t)}
        new_e = len(session_ents - seen)
        seen |= session_ents
        stats.append(SessionStats(i + 1, len(s.train), len(s.valid), len(s.test), new_e,
                                  sum(1 for v in first_r.values() if v == i), len(seen) / n_all))
    return sessions, stats, dropped


def stats_table(stats: Sequence[SessionStats], dropped: int = 0) -> str:
    """The sessions' statistics as a Markdown table, with the count of dropped valid / test triples."""
    lines = ["| session | train | valid | test | new entities | new relations | entity coverage |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for s in stats:
        lines.append(f"| {s.session} | {s.train} | {s.valid} | {s.test} | {s.new_entities} | {s.new_relations} "
                     f"| {s.entity_coverage:.1%} |")
    if dropped:
        lines.append(f"\n{dropped} valid/test triple(s) dropped: an entity of theirs is in no session's train.")
    return "\n".join(lines)


@dataclass
class ProtocolResult:
    """What the protocol measured with one strategy: the test matrices, the scratch baseline and each session's learning."""

    strategy: str
    mrr: np.ndarray          # (n, n): row i = after session i, column j = session j's test; NaN above diagonal
    hits10: np.ndarray
    scratch_mrr: list[float]  # MRR on session j's test of a fresh model trained on session j alone
    sessions: list[SessionResult] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)

    def metrics(self) -> dict[str, float]:
        """The continual metrics: average MRR (final, over seen sessions), final Hits@10, BWT, forgetting, FWT, seconds and triple-epochs per session."""
        n = self.mrr.shape[0]
        last = self.mrr[n - 1]
        acc = float(np.nanmean(last))
        seen_avg = float(np.mean([np.nanmean(self.mrr[i, : i + 1]) for i in range(n)]))
        if n > 1:
            bwt = float(np.mean([self.mrr[n - 1, j] - self.mrr[j, j] for j in range(n - 1)]))
            forget = float(np.mean([np.nanmax(self.mrr[j:n - 1, j]) - self.mrr[n - 1, j] for j in range(n - 1)]))
            pairs = [(self.mrr[j, j], b) for j, b in enumerate(self.scratch_mrr) if j > 0 and not math.isnan(b)]
            fwt = float(np.mean([a - b for a, b in pairs])) if pairs else float("nan")
        else:
            bwt = forget = fwt = float("nan")
        return {"avg_mrr_final": acc, "avg_mrr_seen": seen_avg,
                "avg_hits10_final": float(np.nanmean(self.hits10[n - 1])),
                "bwt": bwt, "forgetting": forget, "fwt": fwt,
                "seconds_per_session": float(np.mean(self.seconds)), "seconds_total": float(np.sum(self.seconds)),
                "triple_epochs_per_session": float(np.mean([s.triples_trained for s in self.sessions]))}


def scratch_baseline(sessions: Sequence[Session], config: KGEConfig, filter_triples: Sequence[Triple]) -> list[float]:
    """Per session j: test MRR of a fresh model trained on session j's train alone (the
    reference of forward transfer); entities of earlier sessions get untrained rows."""
    out = []
    names: list[str] = []
    relations = list(dict.fromkeys(r for x in sessions for _, r, _ in x.train))
    for s in sessions:
        names += [x for h, _, t in s.train for x in (h, t)]
        if not s.test:
            out.append(float("nan"))
            continue
        learner = ContinualLearner(dataclasses.replace(config, strategy="finetune"))
        learner.add_entities(dict.fromkeys(names))
        learner.add_relations(relations)
        learner.learn_session(s.train, s.valid, filter_triples)
        out.append(learner.evaluate(s.test, filter_triples).mrr)
    return out


def run_protocol(sessions: Sequence[Session], config: KGEConfig, filter_triples: Sequence[Triple],
                 progress: Callable[[str], None] | None = None,
                 scratch: list[float] | None = None) -> ProtocolResult:
    """Learn the sessions in order; after each, evaluate every seen session's test split.

    ``scratch`` (from :func:`scratch_baseline`) enables forward transfer.
    """
    n = len(sessions)
    learner = ContinualLearner(config)
    mrr = np.full((n, n), np.nan)
    h10 = np.full((n, n), np.nan)
    res = ProtocolResult(config.strategy, mrr, h10, list(scratch) if scratch else [])
    for i, s in enumerate(sessions):
        t0 = time.perf_counter()
        sr = learner.learn_session(s.train, s.valid, filter_triples, progress)
        res.seconds.append(time.perf_counter() - t0)
        res.sessions.append(sr)
        for j in range(i + 1):
            if sessions[j].test:
                m = learner.evaluate(sessions[j].test, filter_triples)
                mrr[i, j], h10[i, j] = m.mrr, m.hits10
        if progress:
            row = "  ".join(f"{v:.3f}" for v in mrr[i, : i + 1])
            progress(f"[{config.strategy}] after session {i + 1}: test MRR per seen session: {row}")
    return res


# -- outputs ---------------------------------------------------------------------------------
def matrix_markdown(m: np.ndarray, title: str) -> str:
    """A test matrix as a Markdown table (row: after session i; column: session j's test; blank where not measured)."""
    n = m.shape[0]
    lines = [f"**{title}** (row: after session i; column: session j's test split)", "",
             "| after \\ test | " + " | ".join(f"S{j + 1}" for j in range(n)) + " |",
             "|---|" + "---:|" * n]
    for i in range(n):
        cells = ["" if math.isnan(v) else f"{v:.3f}" for v in m[i]]
        lines.append(f"| S{i + 1} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _write_matrix_csv(path: Path, m: np.ndarray) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["after_session"] + [f"test_S{j + 1}" for j in range(m.shape[0])])
        for i in range(m.shape[0]):
            w.writerow([i + 1] + ["" if math.isnan(v) else f"{v:.4f}" for v in m[i]])


def write_outputs(res: ProtocolResult, out: Path, stats: Sequence[SessionStats] | None = None,
                  dropped: int = 0) -> dict[str, float]:
    """Write matrices (md, csv), metrics (json, md), learning curves and matrices (png)."""
    out.mkdir(parents=True, exist_ok=True)
    met = res.metrics()
    _write_matrix_csv(out / "matrix_mrr.csv", res.mrr)
    _write_matrix_csv(out / "matrix_hits10.csv", res.hits10)
    md = [f"# Continual sessions: strategy `{res.strategy}`", ""]
    if stats:
        md += ["## Sessions", "", stats_table(stats, dropped), ""]
    md += ["## Test matrices", "", matrix_markdown(res.mrr, "filtered MRR"), "",
           matrix_markdown(res.hits10, "filtered Hits@10"), "", "## Continual metrics", "",
           "| metric | value |", "|---|---:|"]
    md += [f"| {k} | {v:.4f} |" for k, v in met.items()]
    md += ["", "## Sessions learnt", "", "| session | epochs | best epoch | seconds | new entities | train triples |",
           "|---:|---:|---:|---:|---:|---:|"]
    md += [f"| {s.session} | {s.epochs_run} | {s.best_epoch} | {s.seconds:.2f} | {s.n_new_entities} | "
           f"{s.n_train_triples} |" for s in res.sessions]
    (out / "results.md").write_text("\n".join(md) + "\n")
    (out / "metrics.json").write_text(json.dumps(met, indent=2) + "\n")
    (out / "curves.json").write_text(json.dumps([asdict(s) for s in res.sessions]) + "\n")
    plot_curves(res, out / "curves.png")
    plot_matrices(res, out / "matrices.png")
    return met


def plot_curves(res: ProtocolResult, path: Path) -> None:
    """The loss and validation MRR / Hits@10 per epoch, sessions back to back, into a PNG."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    offset = 0
    for s in res.sessions:
        x = np.arange(offset + 1, offset + len(s.loss) + 1)
        axes[0].plot(x, s.loss, label=f"S{s.session}")
        if s.valid_mrr:
            xv = np.linspace(x[0], x[-1], len(s.valid_mrr)) if len(s.valid_mrr) != len(x) else x
            axes[1].plot(xv, s.valid_mrr)
            axes[2].plot(xv, s.valid_hits10)
        offset += len(s.loss)
        for a in axes:
            a.axvline(offset + 0.5, color="0.85", lw=0.8)
    for a, t in zip(axes, ("training loss", "valid MRR (validation of seen sessions)", "valid Hits@10")):
        a.set_title(t)
        a.set_xlabel("epoch (sessions back to back)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"learning curves: {res.strategy}")
    save_figure(fig, path, dpi=80)


def plot_matrices(res: ProtocolResult, path: Path) -> None:
    """The test MRR and Hits@10 matrices as heat maps, into a PNG."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    n = res.mrr.shape[0]
    for a, m, t in zip(axes, (res.mrr, res.hits10), ("test MRR", "test Hits@10")):
        im = a.imshow(np.ma.masked_invalid(m), vmin=0, vmax=1, cmap="viridis")
        for i in range(n):
            for j in range(i + 1):
                if not math.isnan(m[i, j]):
                    a.text(j, i, f"{m[i, j]:.2f}", ha="center", va="center", fontsize=8,
                           color="white" if m[i, j] < 0.6 else "black")
        a.set_xticks(range(n), [f"S{j + 1}" for j in range(n)])
        a.set_yticks(range(n), [f"S{i + 1}" for i in range(n)])
        a.set_xlabel("test split of session")
        a.set_ylabel("after session")
        a.set_title(t)
        fig.colorbar(im, ax=a, fraction=0.046)
    fig.suptitle(f"strategy {res.strategy}")
    save_figure(fig, path, dpi=80)


def _fmt(metric: str) -> str:
    """The table format of a metric: seconds to 0.01, triple counts whole, the rest to 4 places."""
    return ".2f" if "seconds" in metric else ".0f" if "triple" in metric else ".4f"


# The metrics a strategy comparison shows, in order (the mean-over-seeds table leaves out the
# total seconds, which only adds up the per-session figure).
COMPARISON_METRICS = ("avg_mrr_final", "avg_mrr_seen", "avg_hits10_final", "bwt", "forgetting", "fwt",
                      "seconds_per_session", "seconds_total", "triple_epochs_per_session")


def _md_table(names: Sequence[str], keys: Sequence[str], cell: Callable[[str, str], str],
              extra: tuple[str, Callable[[str], str]] | None = None) -> str:
    """A Markdown table, a row per strategy and a column per metric (``cell(name, key)``), plus
    an optional last column ``(header, cell(name))``."""
    lines = ["| strategy | " + " | ".join(keys) + (f" | {extra[0]} |" if extra else " |"),
             "|---|" + "---:|" * (len(keys) + (1 if extra else 0))]
    for name in names:
        cells = [cell(name, k) for k in keys] + ([extra[1](name)] if extra else [])
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_comparison(results: dict[str, dict[str, float]], out: Path) -> str:
    """One table comparing strategies (md + csv + png); returns the Markdown."""
    keys = list(COMPARISON_METRICS)
    off = results.get("offline", {}).get("avg_mrr_final")
    md = _md_table(list(results), keys, lambda name, k: f"{results[name][k]:{_fmt(k)}}",
                   ("final MRR vs offline", lambda name: f"{results[name]['avg_mrr_final'] / off:.1%}") if off else None)
    out.mkdir(parents=True, exist_ok=True)
    (out / "comparison.md").write_text("# Strategy comparison\n\n" + md + "\n")
    with (out / "comparison.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strategy"] + keys)
        for name, met in results.items():
            w.writerow([name] + [f"{met[k]:.4f}" for k in keys])
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    names = list(results)
    for a, k in zip(axes, ("avg_mrr_final", "forgetting", "seconds_per_session")):
        a.bar(names, [results[nm][k] for nm in names], color="tab:blue")
        a.set_title(k)
        a.tick_params(axis="x", rotation=40, labelsize=8)
    save_figure(fig, out / "comparison.png", dpi=80)
    return md


def write_mean_comparison(per_seed: Sequence[dict[str, dict[str, float]]], out: Path) -> str:
    """Mean ± 95 % t interval over seeds of each strategy's metrics, and its average MRR over seen
    sessions as a share of offline's in the same seed (md + csv); returns the Markdown."""
    from bt_robot.stats import mean_ci

    keys = [k for k in COMPARISON_METRICS if k != "seconds_total"]
    names = list(per_seed[0])

    def values(name: str, k: str) -> list[float]:
        return [float(r[name][k]) for r in per_seed]

    def cell(name: str, k: str) -> str:
        iv, fmt = mean_ci(values(name, k)), _fmt(k)
        return f"{iv.mean:{fmt}} ± {iv.half:{fmt}}" if iv.n > 1 else f"{iv.mean:{fmt}}"

    def vs_offline(name: str):
        return mean_ci([r[name]["avg_mrr_seen"] / r["offline"]["avg_mrr_seen"] for r in per_seed])

    has_off = all("offline" in r for r in per_seed)
    md = _md_table(names, keys, cell, ("avg MRR seen vs offline (paired by seed)",
                                       lambda name: f"{vs_offline(name).mean:.1%} ± {vs_offline(name).half:.1%}")
                   if has_off else None)
    rows = [[name] + [f"{v:.4f}" for k in keys for v in (mean_ci(values(name, k)).mean, mean_ci(values(name, k)).half)]
            for name in names]
    out.mkdir(parents=True, exist_ok=True)
    (out / "comparison_seeds.md").write_text(
        f"# Strategy comparison, mean ± 95 % interval over {len(per_seed)} seeds\n\n{md}\n")
    with (out / "comparison_seeds.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strategy"] + [f"{k}_{s}" for k in keys for s in ("mean", "ci95")])
        w.writerows(rows)
    return md
