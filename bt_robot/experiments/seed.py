"""The method's own protocol (Bartoli et al.): one session the robot gathered through its loop,
then five sessions derived from THOR_U, learnt with finetune ("classical") and with a continual
strategy; writes the paper's Table 1 (Hits@10 matrix) and Table 2 (MRR matrix) for both, and its
loss / MRR / Hits@10 figures.
"""

from __future__ import annotations

import json
import random
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # torch is imported by the functions only, so `bt-robot --help` stays fast
    import numpy as np

    from bt_robot.experiments.sessions import Session
    from bt_robot.kge import KGEConfig

Triple = tuple[str, str, str]


def robot_facts(run_dir: Path) -> list[Triple]:
    """The human-given facts a robot run stored (every session)."""
    from bt_robot.errors import UserError
    from bt_robot.kb import KnowledgeBase

    kb_dir = Path(run_dir) / "kb"
    if not kb_dir.exists():
        raise UserError(f"{run_dir}: no kb/ here; give a run directory made by `bt-robot run`")
    with KnowledgeBase.open(kb_dir) as kb:
        return sorted(set(kb.general_facts(sources=["human-confirmed", "human-corrected"])))


def robot_exam(run_dir: Path) -> list[Triple]:
    """The home exam of a robot run (``exam/home.tsv``): facts of its home no person told it."""
    from bt_robot.errors import UserError
    from bt_robot.exam import Exam

    folder = Path(run_dir) / "exam"
    if not (folder / "home.tsv").exists():
        raise UserError(f"{run_dir}: no exam/home.tsv here; give a run directory made by this version of `bt-robot run`")
    return Exam.read_split(folder, "home")


def robot_session(facts: Sequence[Triple], exam: Sequence[Triple], seed: int, valid_share: float = 0.1) -> "Session":
    """The robot's session: its facts as train / valid (a seeded ``valid_share``), and as test the
    run's home exam (facts of that home no person told it), each limited to what train knows."""
    from bt_robot.experiments.sessions import Session

    facts = sorted(set(facts))
    random.Random(seed).shuffle(facts)
    n_va = max(1, int(len(facts) * valid_share))
    valid, train = facts[:n_va], facts[n_va:]
    seen = {x for h, _, t in train for x in (h, t)}
    rels = {r for _, r, _ in train}
    keep = lambda ts: [t for t in ts if t[0] in seen and t[2] in seen and t[1] in rels]  # noqa: E731
    return Session(train, keep(valid), keep(sorted(set(exam) - set(facts))))


def disjoint(sessions: Sequence["Session"]) -> tuple[list["Session"], int]:
    """The sessions with every training triple that is some session's valid or test triple
    removed (no session trains on another's exam); returns them and how many were removed."""
    from bt_robot.experiments.sessions import Session

    held = {t for s in sessions for t in (*s.valid, *s.test)}
    out, removed = [], 0
    for s in sessions:
        train = [t for t in s.train if t not in held]
        removed += len(s.train) - len(train)
        out.append(Session(train, list(s.valid), list(s.test)))
    return out, removed


def seed_sessions(facts: Sequence[Triple], exam: Sequence[Triple], thor: tuple[list, list, list], seed: int,
                  n_thor: int = 5, split: str = "entities") -> tuple[list["Session"], int]:
    """S1 the robot's, S2.. THOR_U's split ``split``; no session trains on another's valid or test."""
    from bt_robot.experiments.sessions import Session, split_sessions

    first = robot_session(facts, exam, seed)
    rest, _, _ = split_sessions(*thor, n_thor, split, seed)
    sessions, removed = disjoint([first, *rest])
    # removing training triples can leave an entity of a valid / test triple untrained: such a
    # triple is dropped (an embedding ranks only what it was trained on)
    seen: set[str] = set()
    rels: set[str] = set()
    out = []
    for s in sessions:
        seen |= {x for h, _, t in s.train for x in (h, t)}
        rels |= {r for _, r, _ in s.train}
        keep = lambda ts: [t for t in ts if t[0] in seen and t[2] in seen and t[1] in rels]  # noqa: E731
        out.append(Session(s.train, keep(s.valid), keep(s.test)))
    return out, removed


def write_splits(sessions: Sequence["Session"], folder: Path) -> None:
    """``S<i>_train.tsv``, ``_valid.tsv``, ``_test.tsv``: what each session trained and was examined on."""
    from bt_robot.tsv import write_tsv

    for i, s in enumerate(sessions, 1):
        for name in ("train", "valid", "test"):
            write_tsv(folder / f"S{i}_{name}.tsv", getattr(s, name))


def run_seed_experiment(facts: Sequence[Triple], exam: Sequence[Triple], out: Path, strategies: Sequence[str],
                        config: "KGEConfig", thor: tuple[list, list, list], thor_all: list, seed: int = 0,
                        split: str = "entities", progress: Callable[[str], None] | None = print) -> dict[str, dict[str, float]]:
    """The protocol learnt with each of ``strategies``: writes the splits, tables, matrices and figures
    into ``out``; returns each strategy's continual metrics."""
    import dataclasses

    from bt_robot.experiments.sessions import matrix_markdown, run_protocol, write_outputs

    out.mkdir(parents=True, exist_ok=True)
    sessions, removed = seed_sessions(facts, exam, thor, seed, split=split)
    write_splits(sessions, out / "splits")
    filter_triples = list(set(thor_all) | set(facts) | set(exam))
    if progress:
        sizes = ", ".join(f"S{i + 1}: {len(s.train)}/{len(s.valid)}/{len(s.test)}" for i, s in enumerate(sessions))
        progress(f"sessions (train/valid/test): {sizes} (S1 gathered by the robot; {removed} training triples "
                 "that are another session's valid or test removed)")
    results, metrics = {}, {}
    for name in strategies:
        cfg = dataclasses.replace(config, strategy=name, seed=seed)
        res = run_protocol(sessions, cfg, filter_triples, progress)
        metrics[name] = write_outputs(res, out / name.replace("+", "_"))
        results[name] = res
    label = {s: ("classical (finetune)" if s == "finetune" else f"continual ({s})") for s in strategies}
    md = ["# The method's protocol: a robot-gathered session, then five THOR_U sessions", "",
          f"S1 was gathered by the robot through its loop ({len(facts)} human-given facts; its test split is the run's "
          f"home exam, facts of that home no person told it); S2-S6 are THOR_U split by {split} (seed {seed}). No "
          f"session trains on another's valid or test triples ({removed} removed). Filtered ranking against every "
          "known true triple.", "",
          "## Table 1: Hits@10", ""]
    for s in strategies:
        md += [matrix_markdown(results[s].hits10, f"Hits@10, {label[s]}"), ""]
    md += ["## Table 2: MRR", ""]
    for s in strategies:
        md += [matrix_markdown(results[s].mrr, f"MRR, {label[s]}"), ""]
    md += ["## Continual metrics", "", "| strategy | avg MRR (seen) | avg MRR final | avg Hits@10 final | forgetting | BWT | s / session |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for s in strategies:
        m = metrics[s]
        md.append(f"| {label[s]} | {m['avg_mrr_seen']:.3f} | {m['avg_mrr_final']:.3f} | {m['avg_hits10_final']:.3f} | "
                  f"{m['forgetting']:.3f} | {m['bwt']:.3f} | {m['seconds_per_session']:.2f} |")
    md += ["", "Figures: " + ", ".join(f"[{s}]({s.replace('+', '_')}/curves.png)" for s in strategies), ""]
    (out / "tables.md").write_text("\n".join(md))
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    np_save = {s: {"mrr": results[s].mrr.tolist(), "hits10": results[s].hits10.tolist()} for s in strategies}
    (out / "matrices.json").write_text(json.dumps(np_save) + "\n")
    _plot_side_by_side(results, strategies, out / "seed_curves.png")
    return metrics


def _plot_side_by_side(results, strategies, path: Path) -> None:
    import numpy as np

    from bt_robot.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for s in strategies:
        r = results[s]
        n = r.mrr.shape[0]
        axes[0].plot(range(1, n + 1), [np.nanmean(r.mrr[i, : i + 1]) for i in range(n)], "o-", label=s)
        axes[1].plot(range(1, n + 1), [np.nanmean(r.hits10[i, : i + 1]) for i in range(n)], "o-", label=s)
        losses = [x for sr in r.sessions for x in sr.loss]
        axes[2].plot(range(1, len(losses) + 1), losses, label=s)
    axes[0].set(title="MRR over seen sessions", xlabel="after session", ylim=(0, 1))
    axes[1].set(title="Hits@10 over seen sessions", xlabel="after session", ylim=(0, 1))
    axes[2].set(title="training loss (epochs, all sessions)", xlabel="epoch")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    from bt_robot.plotting import save_figure

    save_figure(fig, path, dpi=90)


# -- the command: bt-robot experiment seed ---------------------------------------------------------
# A preset: the robot's [run] / [kge] settings (a config file under configs/) and the THOR_U split.
PRESETS = {"default": (None, "entities"), "paper": ("paper.toml", "triples")}


def preset_config(name: str) -> tuple[Path | None, str]:
    """(config file or None, THOR_U split) of a preset."""
    from bt_robot.paths import ROOT

    file, split = PRESETS[name]
    return (ROOT / "configs" / file if file else None), split


def gather(run_dir: Path, preset: str, scene: str, facts: int, seed: int) -> Path:
    """The robot's session for the protocol: one session of ``facts`` human-given facts, no prior
    knowledge, ``--no-render`` (run once; a run already there is reused)."""
    from bt_robot.config import load_config
    from bt_robot.report import read_records
    from bt_robot.robot import run_robot

    if not any(r.get("session") == 1 for r in read_records(run_dir)):
        if (run_dir / "kb").exists():
            import shutil

            shutil.rmtree(run_dir)  # a gathering that stopped: gather again from the start
        cfg_file, _ = preset_config(preset)
        cfg = load_config(cfg_file, {"scene": scene, "sessions": 1, "prior": "none", "facts_per_session": facts,
                                     "seed": seed})
        cfg.world = {**cfg.world, "render": False}
        print(f"gathering the robot's session ({facts} facts, no prior knowledge, preset {preset}) in {run_dir}")
        run_robot(cfg, run_dir, log=lambda _s: None)
    return run_dir


def kge_config(preset: str) -> "KGEConfig":
    """The protocol's embedding settings: KGEConfig's defaults with the preset's [kge] table."""
    import tomllib

    from bt_robot.kge import KGEConfig

    cfg_file, _ = preset_config(preset)
    table = tomllib.loads(cfg_file.read_text()).get("kge", {}) if cfg_file else {}
    return KGEConfig.from_dict({**KGEConfig().as_dict(), **table})


def add_arguments(p) -> None:
    """The options of ``bt-robot experiment seed``."""
    p.add_argument("--from-run", type=Path, default=None,
                   help="take the robot's session from this run directory (default: run the robot for one session now)")
    p.add_argument("--facts", type=int, default=80, help="facts the robot gathers for its session when it runs now (default 80)")
    p.add_argument("--scene", default="default", help="scene for the robot's session (default: default)")
    p.add_argument("--strategy", default=None, help="the continual strategy to compare with finetune (default: KGEConfig's)")
    p.add_argument("--preset", choices=[*PRESETS, "both"], default="default",
                   help="default: the project's settings; paper: as the method's paper (configs/paper.toml: random "
                        "relation, the embedding's top guess, patience 50, THOR_U split by triples); both: side by side")
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument("--seeds", type=int, default=1, help="seeds seed..seed+N-1; with more than one, means and 95 %% intervals")
    p.add_argument("--out", type=Path, default=Path("runs/experiment_seed"), help="output folder")
    p.add_argument("--quiet", action="store_true", help="no line per epoch")


def _one(args, preset: str, seed: int, out: Path) -> dict[str, dict[str, float]]:
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR

    run_dir = args.from_run or gather(out / "robot_run", preset, args.scene, args.facts, seed)
    facts, exam = robot_facts(run_dir), robot_exam(run_dir)
    thor = (load_tsv(THOR_U_DIR / "train.tsv"), load_tsv(THOR_U_DIR / "valid.tsv"), load_tsv(THOR_U_DIR / "test.tsv"))
    cfg = kge_config(preset)
    best = args.strategy or cfg.strategy
    _, split = preset_config(preset)
    return run_seed_experiment(facts, exam, out, ["finetune", best], cfg, thor,
                               load_tsv(THOR_U_DIR / "all.tsv"), seed, split, None if args.quiet else print)


SUMMARY_METRICS = (("avg_mrr_seen", "avg MRR (seen)"), ("avg_mrr_final", "avg MRR final"),
                   ("avg_hits10_final", "avg Hits@10 final"), ("forgetting", "forgetting"), ("bwt", "BWT"))


def summary_table(per_preset: dict[str, list[dict[str, dict[str, float]]]]) -> str:
    """Per preset and strategy: each continual metric as mean ± 95 % interval over the seeds."""
    from bt_robot.stats import mean_ci

    rows = ["| preset | strategy | seeds | " + " | ".join(n for _, n in SUMMARY_METRICS) + " |",
            "|---|---|---|" + "---:|" * len(SUMMARY_METRICS)]
    for preset, runs in per_preset.items():
        for strategy in runs[0]:
            cells = [mean_ci([r[strategy][k] for r in runs]).fmt(3) for k, _ in SUMMARY_METRICS]
            rows.append(f"| {preset} | {strategy} | {len(runs)} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def mean_matrices(folders: list[Path]) -> dict[str, dict[str, "np.ndarray"]]:
    """The seeds' MRR and Hits@10 matrices, averaged per strategy."""
    import numpy as np

    loaded = [json.loads((f / "matrices.json").read_text()) for f in folders]
    return {s: {k: np.nanmean([np.array(m[s][k], dtype=float) for m in loaded], axis=0) for k in ("mrr", "hits10")}
            for s in loaded[0]}


def run(args) -> int:
    """Run ``bt-robot experiment seed`` (each preset and seed; with more than one, their means); the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.experiments.sessions import matrix_markdown

    if args.seeds < 1:
        raise UserError(f"--seeds {args.seeds}: expected at least 1")
    if args.from_run is not None and args.seeds > 1:
        raise UserError("--from-run gives one robot session: use it with --seeds 1")
    presets = list(PRESETS) if args.preset == "both" else [args.preset]
    per_preset: dict[str, list] = {}
    folders: dict[str, list[Path]] = {}
    for preset in presets:
        for seed in range(args.seed, args.seed + args.seeds):
            out = args.out / preset / f"seed{seed}" if (len(presets) > 1 or args.seeds > 1) else args.out
            metrics = _one(args, preset, seed, out)
            per_preset.setdefault(preset, []).append(metrics)
            folders.setdefault(preset, []).append(out)
            for name, m in metrics.items():
                print(f"[{preset} seed {seed} {name}] avg MRR (seen) {m['avg_mrr_seen']:.3f}  final {m['avg_mrr_final']:.3f}  "
                      f"Hits@10 final {m['avg_hits10_final']:.3f}  forgetting {m['forgetting']:.3f}")
    if len(presets) == 1 and args.seeds == 1:
        print(f"tables: {args.out / 'tables.md'}")
        return 0
    seeds = f"seeds {args.seed}-{args.seed + args.seeds - 1}" if args.seeds > 1 else f"seed {args.seed}"
    md = ["# The method's protocol, presets side by side", "",
          f"{seeds}; per seed the robot gathers its own session ({args.facts} facts, no prior) and S2-S6 are THOR_U "
          "split by the preset's split. Tables 1 and 2: the matrices' means over the seeds.", "",
          "## Continual metrics (mean ± 95 % interval over seeds)", "", summary_table(per_preset), ""]
    for table, key in (("Table 1: Hits@10", "hits10"), ("Table 2: MRR", "mrr")):
        md += [f"## {table}", ""]
        for preset in presets:
            for strategy, mats in mean_matrices(folders[preset]).items():
                md += [matrix_markdown(mats[key], f"{preset} preset, {strategy}, mean over {len(folders[preset])} seed(s)"), ""]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "side_by_side.md").write_text("\n".join(md))
    print("\n".join(md))
    return 0
