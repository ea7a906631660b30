"""The floor and the ceiling of a run's home exam: what the prior alone gives, and what offline
training on every teachable home fact gives, with the run's own evaluator and exam.

- **floor**: the run's session-0 record (the embedding trained on the prior alone, before any
  question), read from its ``sessions.jsonl``;
- **ceiling**: a fresh embedding with the run's settings (:data:`bt_robot.robot.ROBOT_KGE_DEFAULTS`
  and its ``[kge]``, its seed) trained in one session on the prior and every teachable home fact
  (the household's facts about the home's classes, less the prior and the exams:
  :func:`bt_robot.exam.home_facts`), early-stopped on the run's valid exam as session 0 is, and
  examined on the run's home exam with the household's truth as the filter
  (:func:`bt_robot.exam.truth_filter`);
- **offline on the same facts**: the same, trained on the prior and the facts the run was taught
  (its ``facts.jsonl``'s new facts): does the robot learn what it was told as well as offline?

Each is written to ``RUN_DIR/bounds.json`` (with the exam's digest) and read from there again.
:func:`general_ceiling` (``RUN_DIR/bounds_general.json``) is the ceiling on the general facts
alone: what a fleet's pool could give a home at most.
"""

from __future__ import annotations

import json
from pathlib import Path

Triple = tuple[str, str, str]


def _offline(run_dir: Path, cfg, exam, prior: list[Triple], extra: list[Triple], known_true: set[Triple]) -> float | None:
    """Home exam MRR of a fresh embedding trained on ``prior + extra`` with the run's settings."""
    from bt_robot.builders import robot_kge_config
    from bt_robot.exam import truth_filter
    from bt_robot.kge import ContinualLearner
    from bt_robot.ontology import default_ontology
    from bt_robot.sessions import evaluate_known

    learner = ContinualLearner(robot_kge_config(cfg))
    onto = default_ontology()
    learner.add_relations(sorted(onto.relations))
    learner.add_entities(sorted(onto.entities))
    filt = sorted(truth_filter(known_true, exam))
    train = sorted(set(prior) | set(extra))
    if not train:
        return None
    learner.learn_session(train, valid=list(exam.valid), filter_triples=filt, progress=None)
    m = evaluate_known(learner, list(exam.home), filt)
    return m["mrr"] if m else None


def _cached(run_dir: Path, name: str, compute) -> dict[str, float | None]:
    """``compute(exam)``'s figures (``exam``: the run's, read once), kept in ``RUN_DIR/name`` with the
    exam's digest and read from there again while the exam is the same."""
    from bt_robot import atomic
    from bt_robot.exam import read_exam

    exam = read_exam(run_dir / "exam")
    digest = exam.digest
    cache = run_dir / name
    if cache.is_file():
        got = json.loads(cache.read_text())
        if got.get("digest") == digest:
            return {k: v for k, v in got.items() if k != "digest"}
    out = compute(exam)
    atomic.write_json(cache, {**out, "digest": digest})
    return out


def _inputs(run_dir: Path, exam):
    """(config, prior, teachable home facts, household truth) of one run whose exam is ``exam``."""
    from bt_robot.config import load_config
    from bt_robot.exam import home_facts
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.robot import prior_subset
    from bt_robot.world import load_scene
    from bt_robot.world.scene import resolve_scene

    cfg = load_config(run_dir / "config.toml")
    spec = load_scene(resolve_scene(cfg.scene))
    train = load_tsv(THOR_U_DIR / "train.tsv")
    prior = prior_subset(train, cfg.prior_share) if cfg.prior == "thor_u" else []
    scene = spec.class_facts()
    known_true = set(train) | scene
    teachable = sorted(home_facts({o.cls for o in spec.objects}, set(train) | scene) - set(prior) - exam.withheld)
    return cfg, prior, teachable, known_true


def general_ceiling(run_dir: Path) -> dict[str, float | None]:
    """``ceiling_general``: the home exam MRR of offline training on the prior and every teachable
    *general* home fact (what a fleet's pool could give the home at most: places are never pooled,
    bt_robot.fleet.shared.is_general), and ``teachable_general``, how many; cached in
    ``RUN_DIR/bounds_general.json``."""
    from bt_robot.fleet.shared import is_general

    run_dir = Path(run_dir)

    def compute(exam) -> dict[str, float | None]:
        cfg, prior, teachable, known_true = _inputs(run_dir, exam)
        general = [t for t in teachable if is_general(t[1])]
        return {"ceiling_general": _offline(run_dir, cfg, exam, prior, general, known_true),
                "teachable_general": float(len(general))}

    return _cached(run_dir, "bounds_general.json", compute)


def bounds(run_dir: Path) -> dict[str, float | None]:
    """``floor``, ``ceiling`` and ``offline_same_facts`` home exam MRR of one run (cached in
    ``RUN_DIR/bounds.json``), and ``teachable``: how many teachable home facts the ceiling had."""
    run_dir = Path(run_dir)
    return _cached(run_dir, "bounds.json", lambda exam: _bounds(run_dir, exam))


def _bounds(run_dir: Path, exam) -> dict[str, float | None]:
    from bt_robot.report import read_records

    cfg, prior, teachable, known_true = _inputs(run_dir, exam)
    taught = []
    facts = run_dir / "facts.jsonl"
    if facts.is_file():
        taught = [(f["head"], f["relation"], f["tail"]) for f in map(json.loads, facts.read_text().splitlines())
                  if f.get("new")]
    recs = read_records(run_dir)
    floor = (recs[0].get("home_exam") or {}).get("mrr") if recs else None
    return {"floor": floor, "ceiling": _offline(run_dir, cfg, exam, prior, teachable, known_true),
            "offline_same_facts": _offline(run_dir, cfg, exam, prior, taught, known_true),
            "teachable": float(len(teachable)), "taught": float(len(taught))}
