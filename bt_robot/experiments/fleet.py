"""``bt-robot experiment fleet``: does a home learn with fewer questions in a fleet than alone?

For each seed k, two fleets on the same generated homes (home i: scene and run seed 10 k + i,
so no two seeds share a home):

- **in the fleet**: ``bt-robot fleet --homes N --join J --sessions S --serve``: N founding homes
  run their S sessions in step, each taking in the others' pooled general facts before each
  session; then J new homes join and run theirs with the whole pool from their first session;
- **alone**: the same command with ``--no-pool``: the same homes, each learning from its own
  people only (a home's run does not depend on the server, so this is ``bt-robot run`` per home).

Each home is examined on its own home exam (:mod:`bt_robot.exam`), which no pooled fact enters
(:mod:`bt_robot.fleet.pool`). The figure is the issue's: questions to reach a target home exam
MRR, the alone homes' final mean (:func:`bt_robot.experiments.curve.reach_table`), with
bootstrap intervals over homes, for the new homes and for the founders. A founder's first session
has no pool yet, so its first-session record must equal the alone run's: that is checked and
reported. Privacy is audited too: the shared graph holds no place fact, and no home holds a
pooled place fact.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Design:
    """The experiment's sizes."""

    homes: int = 3
    join: int = 2
    sessions: int = 3
    objects: int = 30
    facts_per_session: int | None = None  # each home's new facts a session; None: `bt-robot run`'s default

    def as_json(self) -> dict:
        """The sizes for fleet_exam.json (``facts_per_session`` only where it was given)."""
        return {k: v for k, v in self.__dict__.items() if not (k == "facts_per_session" and v is None)}


def fleet_seed(k: int) -> int:
    """The fleet seed of experiment seed ``k``: its homes are 10 k .. 10 k + 9."""
    return 10 * k


def run_pair(k: int, design: Design, runs: Path, log=print) -> dict[str, Path]:
    """The pooled fleet and the alone fleet of seed ``k`` (each skipped when its summary exists)."""
    from bt_robot.fleet.runner import FleetConfig, run_fleet

    out = {}
    for label, pool in (("fleet", True), ("alone", False)):
        d = runs / f"seed{k}" / label
        out[label] = d
        if (d / "summary.json").exists():
            continue
        if d.exists():  # a pair cut short: start it again (a fleet is not resumable half-way)
            import shutil

            shutil.rmtree(d)
        extra = [] if design.facts_per_session is None else ["--facts-per-session", str(design.facts_per_session)]
        cfg = FleetConfig(homes=design.homes, join=design.join, sessions=design.sessions, run_dir=d, serve=True,
                          no_render=True, seed=fleet_seed(k), objects=design.objects, pool=pool, run_args=extra)
        log(f"seed {k}: {label}: {design.homes} homes + {design.join} joining x {design.sessions} sessions in {d}")
        run_fleet(cfg, log=lambda m: None)
    return out


def homes_of(design: Design) -> dict[str, list[str]]:
    """The home names of each group: founders and the homes that joined."""
    from bt_robot.fleet.runner import home_name

    return {"founders": [home_name(i) for i in range(design.homes)],
            "new homes": [home_name(i) for i in range(design.homes, design.homes + design.join)]}


def audit(fleet_dir: Path) -> dict[str, int]:
    """Privacy: place facts in the shared store (0 wanted) and pooled place facts in any home's KB."""
    from bt_robot.kb import KnowledgeBase
    from bt_robot.ontology import shared_ontology

    onto = shared_ontology()
    pooled_place = pooled = 0
    for home in sorted(p for p in fleet_dir.glob("home_*") if (p / "kb").is_dir()):
        with KnowledgeBase.open(home / "kb", read_only=True) as kb:
            for h, r, t, src, s in kb.fact_rows(sources=["fleet"]):
                pooled += 1
                pooled_place += onto.relation(r).is_place
    shared_place = 0
    store = fleet_dir / "server" / "oxigraph"
    if store.exists():
        import pyoxigraph

        st = pyoxigraph.Store.read_only(str(store))
        for q in st.quads_for_pattern(None, None, None, None):
            rel = q.predicate.value.rsplit("#", 1)[-1]
            if rel in onto.relations and onto.relation(rel).is_place:
                shared_place += 1
    return {"pooled_facts_in_homes": pooled, "pooled_place_facts_in_homes": pooled_place,
            "place_quads_on_server": shared_place}


def first_session_same(fleet_home: Path, alone_home: Path) -> bool:
    """Whether a founder's session 0 and 1 records equal its alone run's (no pool yet: they must)."""
    from bt_robot.report import read_records

    def strip(r: dict) -> dict:
        return {k: v for k, v in r.items() if k != "train_seconds"}

    a, b = read_records(fleet_home), read_records(alone_home)
    return len(a) > 1 and len(b) > 1 and [strip(r) for r in a[:2]] == [strip(r) for r in b[:2]]


def paired_table(pairs: dict, seeds: list[int], groups: dict[str, list[str]], design: Design) -> str:
    """Per group and session: home exam MRR in the fleet minus alone, the same home (mean ± 95 %
    t interval over homes), and the questions asked in both."""
    from bt_robot.report import read_records
    from bt_robot.stats import mean_ci

    rows = ["| homes | after session | home exam MRR alone | in the fleet | fleet − alone | questions alone | in the fleet |"
            " pooled facts taken in |", "|---|---|---|---|---|---|---|---|"]
    for group, names in groups.items():
        recs = [(read_records(pairs[k]["alone"] / h), read_records(pairs[k]["fleet"] / h)) for k in seeds for h in names]
        for s in range(design.sessions + 1):
            got = [(a[s], f[s]) for a, f in recs if len(a) > s and len(f) > s]
            if not got:
                continue
            a_m = [float((a.get("home_exam") or {}).get("mrr", float("nan"))) for a, _ in got]
            f_m = [float((f.get("home_exam") or {}).get("mrr", float("nan"))) for _, f in got]
            qa = [float(a.get("questions") or 0) for a, _ in got]
            qf = [float(f.get("questions") or 0) for _, f in got]
            pooled = [float(f.get("fleet_facts") or 0) for _, f in got]
            rows.append(f"| {group} | {s} | {mean_ci(a_m).fmt(3)} | {mean_ci(f_m).fmt(3)} | "
                        f"{mean_ci([y - x for x, y in zip(a_m, f_m)]).fmt(3)} | {mean_ci(qa).fmt(0)} | {mean_ci(qf).fmt(0)} | "
                        f"{mean_ci(pooled).fmt(1)} |")
    return "\n".join(rows)


def exam_parts(home: Path, scene: Path) -> list[dict[str, float | None]]:
    """Per session checkpoint of one home's run: its home exam's filtered MRR on the general
    facts and on the place facts apart. The filter: the THOR_U training split, the scene's
    class-level facts, the exams and what the home's KB holds at the end (the same for a home
    alone and in the fleet, so the two compare; it may differ slightly from the run's own)."""
    from bt_robot.exam import Exam
    from bt_robot.fleet.shared import is_general
    from bt_robot.integrity import load_checkpoint
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.sessions import evaluate_known
    from bt_robot.world import load_scene

    exam = Exam.read_split(home / "exam", "home")
    parts = {"general": [t for t in exam if is_general(t[1])], "places": [t for t in exam if not is_general(t[1])]}
    with KnowledgeBase.open(home / "kb", read_only=True) as kb:
        held = {(h, r, t) for h, r, t, _, _ in kb.fact_rows()}
    filt = list(held | set(load_tsv(THOR_U_DIR / "train.tsv")) | load_scene(scene).class_facts()
                | {t for name in ("home", "general", "valid") for t in Exam.read_split(home / "exam", name)})
    out: list[dict[str, float | None]] = []
    for n in range(100):
        d = home / "model" / f"session_{n}"
        if not d.exists():
            break
        learner = load_checkpoint(d)
        row: dict[str, float | None] = {"session": float(n)}
        for name, triples in parts.items():
            m = evaluate_known(learner, triples, filt)
            row[name] = m["mrr"] if m else None
        out.append(row)
    return out


def parts_of(pairs: dict, seeds: list[int], names: list[str]) -> list[tuple[list, list]]:
    """:func:`exam_parts` of each named home of each seed: (alone, in the fleet)."""
    out = []
    for k in seeds:
        for h in names:
            scene = pairs[k]["fleet"] / "scenes" / f"{h}.yaml"
            out.append((exam_parts(pairs[k]["alone"] / h, scene), exam_parts(pairs[k]["fleet"] / h, scene)))
    return out


def parts_table(got: dict[str, list[tuple[list, list]]]) -> tuple[str, dict]:
    """The home exam split into its general facts (the pool can teach their like) and its place
    facts (it never can): per group and session, alone, in the fleet, and the paired difference
    (``got``: :func:`parts_of` by group)."""
    from bt_robot.stats import mean_ci

    rows = ["| homes | after session | part | alone | in the fleet | fleet − alone |", "|---|---|---|---|---|---|"]
    data: dict = {}
    for group, homes in got.items():
        for s in range(min(min(len(a), len(f)) for a, f in homes)):
            for part in ("general", "places"):
                pairs_s = [(x, y) for a, f in homes if (x := a[s][part]) is not None and (y := f[s][part]) is not None]
                if len(pairs_s) < 2:
                    continue
                al, fl = [x for x, _ in pairs_s], [y for _, y in pairs_s]
                diff = mean_ci([y - x for x, y in zip(al, fl)])
                data.setdefault(group, {}).setdefault(part, []).append([diff.mean, diff.low, diff.high])
                rows.append(f"| {group} | {s} | {part} | {mean_ci(al).fmt(3)} | {mean_ci(fl).fmt(3)} | {diff.fmt(3)} |")
    return "\n".join(rows), data


def reach_json(reach: dict) -> dict:
    """:func:`bt_robot.experiments.curve.reach_table`'s figures as JSON lists [mean, low, high]."""
    rows = {lab: v for lab, v in reach.items() if isinstance(v, dict)}  # the settings compared with the reference
    return {"questions": {lab: [v["questions"].mean, v["questions"].low, v["questions"].high] for lab, v in rows.items()},
            "ratio": {lab: [v["ratio"].mean, v["ratio"].low, v["ratio"].high] for lab, v in rows.items()}}


def general_reach(pairs: dict, seeds: list[int], names: list[str], got: list[tuple[list, list]]) -> tuple[str, dict]:
    """Questions to reach the alone homes' final mean MRR on the general part of the home exam
    (``got``: :func:`parts_of` of the same homes); its table and its figures."""
    import numpy as np

    from bt_robot.experiments.curve import SeedCurve, reach_table

    metric = "home exam MRR, general facts"
    curves: dict[str, list[SeedCurve]] = {"alone": [], "in the fleet": []}
    runs = [(pairs[k], h) for k in seeds for h in names]
    for (pair, h), (alone, fleet) in zip(runs, got):
        for label, key, parts in (("alone", "alone", alone), ("in the fleet", "fleet", fleet)):
            q = SeedCurve.from_run(pair[key] / h).questions
            n = min(len(q), len(parts))
            vals = np.array([float(p["general"]) if p["general"] is not None else float("nan") for p in parts[:n]])
            curves[label].append(SeedCurve(q[:n], {metric: vals}))
    md, reach = reach_table(curves, "alone", metric=metric)
    return md, {"target": reach["target"], **reach_json(reach)}


def add_arguments(p) -> None:
    """The command's options."""
    from bt_robot.commands._bounds import integer

    p.add_argument("--seed", type=int, default=100, help="first seed (default 100; seeds below 100 are never reported)")
    p.add_argument("--seeds", type=int, default=5, help="number of seeds (default 5)")
    p.add_argument("--homes", type=int, default=Design.homes, help="founding homes per fleet (default 3)")
    p.add_argument("--join", type=int, default=Design.join, help="homes that join each fleet later (default 2)")
    p.add_argument("--sessions", type=int, default=Design.sessions, help="sessions per home (default 3)")
    p.add_argument("--objects", type=integer(1, 1000), default=Design.objects,
                   help="objects per generated home (default 30; fewer make a quicker, smaller experiment)")
    p.add_argument("--facts-per-session", type=integer(1, 10_000), default=None, metavar="N",
                   help="each home's new facts per session (default: bt-robot run's, 15)")
    p.add_argument("--no-bounds", action="store_true",
                   help="leave out the floor and ceiling (they train three embeddings offline per home)")
    p.add_argument("--runs", type=Path, default=Path("runs/fleet_exam"), help="where the fleets go")
    p.add_argument("--out", type=Path, default=Path("runs/fleet_exam/results"), help="tables, JSON and plot")


def sizes(design: Design) -> str:
    """What the homes were given other than the defaults, as words for the report ('' on the defaults)."""
    given = ([f"{design.objects} objects a home"] if design.objects != Design.objects else []) + \
        ([f"{design.facts_per_session} new facts a session"] if design.facts_per_session is not None else [])
    return f" but {' and '.join(given)}" if given else ""


def bounds_section(pairs: dict, seeds: list[int], names: list[str], curves: dict, data: dict,
                   general: bool) -> list[str]:
    """The group's floor and ceiling (:mod:`bt_robot.experiments.bounds`, one row a setting), and
    with ``general`` the ceiling on general facts alone, the most a pool could give a home: how
    many homes it brings to their alone run's final with no question asked. Fills ``data``."""
    from bt_robot.experiments.bounds import bounds, general_ceiling
    from bt_robot.experiments.curve import bounds_table
    from bt_robot.report import read_records
    from bt_robot.stats import mean_ci

    dirs = {"alone": [pairs[k]["alone"] / h for k in seeds for h in names],
            "in the fleet": [pairs[k]["fleet"] / h for k in seeds for h in names]}
    table, per = bounds_table(curves, {label: [bounds(d) for d in ds] for label, ds in dirs.items()}, unit="homes",
                              floor="session 0")
    data["bounds"] = {label: {k: v.mean for k, v in row.items()} for label, row in per.items()}
    out = [f"### {'New homes' if general else 'Founders'}: floor and ceiling", "",
           "Floor: the home's session 0 (in the fleet: the prior and the pool taken in). Ceiling: offline "
           "training on the prior and every teachable home fact. Offline on the same facts: the prior and the "
           "facts the home was taught (bt_robot.experiments.bounds). Mean ± 95 % t interval over homes.", "",
           table, ""]
    if general:
        finals = [float(c.values["home exam MRR"][-1]) for c in curves["alone"]]
        got = [general_ceiling(d) for d in dirs["alone"]]
        ceil = [float(g["ceiling_general"]) if g["ceiling_general"] is not None else float("nan") for g in got]
        reach = sum(1 for c, f in zip(ceil, finals) if c >= f)
        n_general = mean_ci([float(g["teachable_general"] or 0) for g in got])
        pooled = mean_ci([float((read_records(d) or [{}])[0].get("fleet_facts") or 0) for d in dirs["in the fleet"]])
        data["ceiling_general"] = {"mrr": mean_ci(ceil).mean, "teachable_general": n_general.mean,
                                   "homes_reaching_alone_final": reach, "homes": len(ceil)}
        out += ["The most a pool could give: offline training on the prior and every teachable *general* fact of "
                f"the home ({n_general.fmt(1)} facts; places are never pooled): home exam MRR {mean_ci(ceil).fmt(3)}, "
                f"against the alone run's final {mean_ci(finals).fmt(3)}. It reaches that final on {reach} of "
                f"{len(ceil)} homes with no question asked" + ("; on the others the home must be asked about its "
                                                                 "places" if reach < len(ceil) else "")
                + f" (the pool these homes took in at their first session: {pooled.fmt(1)} facts).", ""]
    return out


def run(args) -> int:
    """Runs the pairs of fleets, then writes the tables, JSON and plot."""
    from bt_robot.errors import UserError
    from bt_robot.exam import Exam
    from bt_robot.experiments.curve import SeedCurve, curve_plot, measure, reach_table, session_table

    if args.seeds < 2:
        raise UserError(f"--seeds {args.seeds}: an interval needs at least 2 seeds")
    if args.join < 1:
        raise UserError(f"--join {args.join}: the figure is about homes that join; give at least 1")
    design = Design(args.homes, args.join, args.sessions, args.objects, args.facts_per_session)
    seeds = list(range(args.seed, args.seed + args.seeds))
    pairs = {}
    for k in seeds:
        pairs[k] = run_pair(k, design, args.runs)
    groups = homes_of(design)
    args.out.mkdir(parents=True, exist_ok=True)
    md = ["# A home alone and in a fleet: questions to reach a home exam MRR", "",
          f"Seeds {seeds[0]}-{seeds[-1]}; per seed {design.homes} founding homes and {design.join} that join after "
          f"the founders' {design.sessions} sessions, each run {design.sessions} sessions on the defaults{sizes(design)} "
          "(`bt-robot run --no-render`), in a fleet with `oxigraph serve` and alone (`--no-pool`). Each home's "
          "exam is its own home exam, which no pooled fact enters. Means ± 95 % t intervals over homes; "
          "bootstrap intervals over homes.", "", "```",
          "bt-robot experiment fleet " + " ".join(sys.argv[3:]), "```", ""]
    data: dict = {"seeds": seeds, "design": design.as_json(), "groups": {}}
    for group, names in groups.items():
        curves = {"alone": [SeedCurve.from_run(pairs[k]["alone"] / h) for k in seeds for h in names],
                  "in the fleet": [SeedCurve.from_run(pairs[k]["fleet"] / h) for k in seeds for h in names]}
        results = measure(curves)
        reach_md, reach = reach_table(curves, "alone")
        png = curve_plot(results, args.out / f"fleet_{group.replace(' ', '_')}.png",
                         f"{group}: seeds {seeds[0]}-{seeds[-1]}, {len(curves['alone'])} homes; mean and 95 % interval",
                         unit="homes")
        md += [f"## {group.capitalize()} ({len(curves['alone'])} homes)", "", session_table(results, unit="homes"), "", reach_md, "",
               f"![{group}]({png.name})", ""]
        figures = reach_json(reach)
        data["groups"][group] = {"homes": len(curves["alone"]), "target": reach["target"],
                                 "questions_to_target": figures["questions"], "ratio_to_alone": figures["ratio"]}
        if not args.no_bounds:
            md += bounds_section(pairs, seeds, names, curves, data["groups"][group], group == "new homes")
    md += ["## Paired: the same home in the fleet minus alone", "", paired_table(pairs, seeds, groups, design), ""]
    got = {group: parts_of(pairs, seeds, names) for group, names in groups.items()}
    parts_md, parts = parts_table(got)
    reach_md, data["general_reach"] = general_reach(pairs, seeds, groups["new homes"], got["new homes"])
    exam_triples = sum(len(Exam.read_split(pairs[k]["alone"] / h / "exam", "home")) for k in seeds for h in groups["new homes"])
    md += ["## The home exam's two parts: general facts and places", "",
           "A pooled fact is a general fact: places are never shared. The home exam's filtered MRR on "
           "its general facts and on its place facts apart, from each session's checkpoint "
           f"({exam_triples} exam triples over the new homes). Mean ± 95 % t interval over homes.", "", parts_md, "",
           "On the general part alone, for the new homes: ", "", reach_md, ""]
    data["parts"] = parts
    same = {f"seed{k}/{h}": first_session_same(pairs[k]["fleet"] / h, pairs[k]["alone"] / h)
            for k in seeds for h in groups["founders"]}
    audits = {f"seed{k}": audit(pairs[k]["fleet"]) for k in seeds}
    pooled_in = {f"seed{k}": json.loads((pairs[k]["fleet"] / "summary.json").read_text())["pooled_in"] for k in seeds}
    data.update({"founders_first_session_as_alone": same, "audit": audits, "pooled_in": pooled_in})
    md += ["## Checks", "",
           f"- A founder's sessions 0-1 (before any pool) equal its alone run's: {sum(same.values())} of {len(same)} homes.",
           "- Privacy: place facts (a relation into a room or a location) on the server: "
           f"{sum(a['place_quads_on_server'] for a in audits.values())}; pooled place facts in any home's KB: "
           f"{sum(a['pooled_place_facts_in_homes'] for a in audits.values())} (of "
           f"{sum(a['pooled_facts_in_homes'] for a in audits.values())} pooled facts held).", ""]
    (args.out / "fleet_exam.md").write_text("\n".join(md))
    (args.out / "fleet_exam.json").write_text(json.dumps(data, indent=1, default=float) + "\n")
    print("\n".join(md))
    print(f"written to {args.out}")
    return 0
