"""How much of a home's exam gain can general facts alone give (issue 20's fleet goal, session 15).

A fleet pools general facts only (bt_robot.fleet.shared.is_general); a home's places are never
shared. For each run given (a `gain` run of `experiment curve`), this trains a fresh embedding
offline with the run's settings (bt_robot.experiments.bounds._offline, one session, early-stopped
on the run's valid exam) on the prior plus:

- nothing (floor), the run's taught general facts, its taught place facts, all it was taught;
- every teachable general fact of the home (the most any pool could give it), every teachable
  fact (the ceiling);

and prints the home exam MRR of each, on the whole exam and on its general and place parts,
beside the run's own final and its questions by kind of relation.

    python docs/results/robot/fleet_bound/bound.py RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main(runs: list[str]) -> None:
    from bt_robot.config import load_config
    from bt_robot.exam import home_facts, read_exam, truth_filter
    from bt_robot.fleet.shared import is_general
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.report import read_records
    from bt_robot.sessions import evaluate_known
    from bt_robot.robot import prior_subset
    from bt_robot.world import load_scene
    from bt_robot.world.scene import resolve_scene

    rows = []
    for rd in map(Path, runs):
        exam = read_exam(rd / "exam")
        cfg = load_config(rd / "config.toml")
        spec = load_scene(resolve_scene(cfg.scene))
        train = load_tsv(THOR_U_DIR / "train.tsv")
        prior = prior_subset(train, cfg.prior_share)
        scene = spec.class_facts()
        known_true = set(train) | scene
        teachable = sorted(home_facts({o.cls for o in spec.objects}, set(train) | scene) - set(prior) - exam.withheld)
        taught = [(f["head"], f["relation"], f["tail"]) for f in map(json.loads, (rd / "facts.jsonl").read_text().splitlines())
                  if f.get("new")]
        gen = [t for t in taught if is_general(t[1])]
        plc = [t for t in taught if not is_general(t[1])]
        tgen = [t for t in teachable if is_general(t[1])]
        parts = {"all": list(exam.home), "general": [t for t in exam.home if is_general(t[1])],
                 "places": [t for t in exam.home if not is_general(t[1])]}
        filt = sorted(truth_filter(known_true, exam))
        scored = {}

        def offline(extra):  # the three parts of the exam, one training
            got = {}
            from bt_robot.builders import robot_kge_config
            from bt_robot.kge import ContinualLearner
            from bt_robot.ontology import default_ontology

            learner = ContinualLearner(robot_kge_config(cfg))
            onto = default_ontology()
            learner.add_relations(sorted(onto.relations))
            learner.add_entities(sorted(onto.entities))
            learner.learn_session(sorted(set(prior) | set(extra)), valid=list(exam.valid), filter_triples=filt, progress=None)
            for name, trip in parts.items():
                m = evaluate_known(learner, trip, filt)
                got[name] = m["mrr"] if m else None
            return got

        for name, extra in (("floor", []), ("taught general", gen), ("taught places", plc), ("all taught", taught),
                            ("every teachable general", tgen), ("every teachable (ceiling)", teachable)):
            scored[name] = offline(extra)
        recs = read_records(rd)
        from bt_robot.kb import KnowledgeBase

        with KnowledgeBase.open(rd / "kb", read_only=True) as kb:
            qa = kb.answers()
        q_gen = sum(1 for a in qa if a.relation and is_general(a.relation))
        final = (recs[-1].get("home_exam") or {}).get("mrr")
        row = {"run": str(rd), "final": final, "questions": len(qa), "questions_general": q_gen,
               "taught_general": len(gen), "taught_places": len(plc), "teachable_general": len(tgen),
               "teachable": len(teachable), "exam_general": len(parts["general"]), "exam_places": len(parts["places"]),
               **{f"{k} | {p}": v for k, d in scored.items() for p, v in d.items()}}
        rows.append(row)
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
