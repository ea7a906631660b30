"""What a household leaves a robot to learn: per relation, how many of the (class, relation)
questions the robot could ask about the scene's objects have a tail the simulated person knows and
the robot does not ("something to find"), with prior knowledge and without.

It explains the share of confirmed guesses a run measures: a question with nothing to find can
only be answered no (or "I don't know"), whatever the robot guesses. With THOR_U's training split
as the prior, most of what the person knows is known already, and of the pairs the prior knows
nothing about, most are pairs the person knows nothing about either.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

Triple = tuple[str, str, str]


@dataclass(frozen=True)
class SupplyRow:
    """For one relation: the (class, relation) questions, and how many have something to find with the prior and without."""

    relation: str
    pairs: int  # (object class of the scene, relation) pairs
    findable_none: int  # something to find without prior knowledge: the person knows some tail
    known_prior: int  # the prior knows some tail
    findable_prior: int  # something to find with the prior
    unknown_prior: int  # the prior knows no tail ...
    findable_unknown_prior: int  # ... and of those, something to find


def supply(classes: Iterable[str], relations: Iterable[str], truth, prior: Iterable[Triple]) -> list[SupplyRow]:
    """One row per relation over ``classes`` (a scene's object classes); ``truth`` a
    :class:`bt_robot.hri.truth.HouseholdTruth`, ``prior`` the prior knowledge's triples."""
    known: dict[tuple[str, str], set[str]] = {}
    for h, r, t in prior:
        known.setdefault((h, r), set()).add(t)
    classes = sorted(set(classes))
    rows = []
    for r in relations:
        cells = [(truth.tails(c, r), known.get((c, r), set())) for c in classes]
        rows.append(SupplyRow(
            relation=r, pairs=len(cells),
            findable_none=sum(1 for true, _ in cells if true),
            known_prior=sum(1 for _, k in cells if k),
            findable_prior=sum(1 for true, k in cells if true - k),
            unknown_prior=sum(1 for _, k in cells if not k),
            findable_unknown_prior=sum(1 for true, k in cells if not k and true),
        ))
    return rows


def supply_table(rows: list[SupplyRow]) -> str:
    """The rows as a Markdown table, with a last row for all relations."""
    head = ("| relation | (class, relation) pairs | something to find, no prior | prior knows some tail "
            "| something to find, with the prior | prior knows no tail | of those, something to find |")
    out = [head, "|---|---|---|---|---|---|---|"]

    def line(name: str, rs: list[SupplyRow]) -> str:
        s = {f: sum(getattr(x, f) for x in rs) for f in SupplyRow.__dataclass_fields__ if f != "relation"}
        return (f"| {name} | {s['pairs']} | {s['findable_none']} | {s['known_prior']} | {s['findable_prior']} "
                f"| {s['unknown_prior']} | {s['findable_unknown_prior']} |")

    out += [line(r.relation, [r]) for r in rows]
    out.append(line("**all**", rows))
    return "\n".join(out)


def supply_plot(rows: list[SupplyRow], path: Path, title: str = "") -> Path:
    """Per relation, the (class, relation) questions with something to find without the prior,
    with it, and of those the prior knows nothing of (bars), against all the pairs (outline)."""
    from bt_robot.plotting import pyplot

    plt = pyplot()
    import numpy as np

    x = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(9, 3.8))
    ax.bar(x, [r.pairs for r in rows], 0.8, color="none", edgecolor="grey", label="(class, relation) pairs")
    for i, (field, name, color) in enumerate((("findable_none", "something to find, no prior", "tab:blue"),
                                              ("findable_prior", "something to find, with the prior", "tab:orange"),
                                              ("findable_unknown_prior", "... where the prior knows no tail", "tab:red"))):
        ax.bar(x + (i - 1) * 0.25, [getattr(r, field) for r in rows], 0.25, color=color, label=name)
    ax.set_xticks(x, [r.relation for r in rows], rotation=20)
    ax.set(ylabel="questions", title=title, ylim=(0, 1.45 * max((r.pairs for r in rows), default=1)))
    ax.legend(fontsize=8, loc="upper center", ncol=2)
    from bt_robot.plotting import save_figure

    return save_figure(fig, path)


def add_arguments(p) -> None:
    """The options of ``bt-robot experiment supply``."""
    p.add_argument("--scene", default="default", help="scene file or name in scenes/ (default: default)")
    from bt_robot.config import RunConfig

    p.add_argument("--household", type=Path, default=None,
                   help="the person's household graph, head<TAB>relation<TAB>tail (default: THOR_U train.tsv)")
    p.add_argument("--prior", type=Path, default=None,
                   help="the prior knowledge's triples (default: THOR_U train.tsv, what --prior thor_u loads)")
    p.add_argument("--prior-share", type=float, default=RunConfig.prior_share,
                   help=f"the share of the prior the robot knows, as run.prior_share (default {RunConfig.prior_share})")
    p.add_argument("--seed", type=int, default=0, help="the run's seed, which draws its home exam (default 0)")
    p.add_argument("--exam-share", type=float, default=RunConfig.exam_share,
                   help=f"as run.exam_share: the share of the home's facts held out (default {RunConfig.exam_share}; "
                        "0: no home exam)")
    p.add_argument("-o", "--out", type=Path, default=None, help="also write the table to this Markdown file")
    p.add_argument("--plot", type=Path, default=None, help="also draw the table into this PNG")


def run(args) -> int:
    """Run ``bt-robot experiment supply``: prints the table (and writes it, and its plot, when asked); the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.exam import build_exam
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.kge.triples import load_tsv
    from bt_robot.ontology import default_ontology
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.robot import prior_subset
    from bt_robot.world.scene import load_scene, resolve_scene

    spec = load_scene(resolve_scene(args.scene))
    prior_path = args.prior if args.prior is not None else THOR_U_DIR / "train.tsv"
    if not 0.0 < args.prior_share <= 1.0:
        raise UserError(f"--prior-share must be above 0 and at most 1, got {args.prior_share}")
    if not 0.0 <= args.exam_share < 1.0:
        raise UserError(f"--exam-share must be at least 0 and below 1, got {args.exam_share}")
    prior = prior_subset(load_tsv(prior_path), args.prior_share)
    thor = {s: load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test")}
    exam = build_exam({o.cls for o in spec.objects}, spec.class_facts(), thor["train"], thor["valid"], thor["test"],
                      prior, args.exam_share, args.seed)
    truth = HouseholdTruth.household(spec, args.household, withheld=exam.withheld)  # as a run's person knows it
    onto = default_ontology()
    rels = [r.name for r in onto.relations_with_domain("o")]
    classes = {o.cls for o in spec.objects}
    rows = supply(classes, rels, truth, prior)
    table = supply_table(rows)
    total = sum(r.pairs for r in rows)
    text = (f"Scene {spec.name!r}: {len(classes)} object classes, {total} (class, relation) "
            f"pairs; prior {prior_path.name} ({len(prior)} triples"
            + (f", {args.prior_share:.0%} of it" if args.prior_share < 1 else "") + f"); the person knows "
            f"neither exam (seed {args.seed}: {exam.summary()}).\n\n{table}")
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    if args.plot is not None:
        print(f"plot: {supply_plot(rows, args.plot, f'{spec.name}: what is left to find')}")
    return 0
