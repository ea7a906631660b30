"""The method's protocol on small data: one robot session, then THOR_U sessions; both strategies."""

import json

from bt_robot.experiments.seed import disjoint, robot_session, run_seed_experiment
from bt_robot.kge import KGEConfig
from bt_robot.kge.triples import load_tsv as read_tsv
from bt_robot.paths import THOR_U_DIR


def test_seed_protocol_writes_both_tables_and_figures(tmp_path):
    thor = tuple(read_tsv(THOR_U_DIR / f"{s}.tsv")[:n] for s, n in (("train", 400), ("valid", 40), ("test", 40)))
    robot = [t for t in read_tsv(THOR_U_DIR / "all.tsv") if t[1] in ("ObjInRoom", "ObjOnLoc")][:60]
    robot += [("toothbrush.o", "ObjInRoom", "bathroom.r"), ("toothbrush.o", "ObjOnLoc", "sinkbasin.l")]
    exam = [t for t in read_tsv(THOR_U_DIR / "train.tsv")[:400] if t[1] == "ObjInRoom"][:30]
    cfg = KGEConfig(dim=16, epochs=3, patience=2)
    metrics = run_seed_experiment(robot, exam, tmp_path, ["finetune", "replay"], cfg, thor, read_tsv(THOR_U_DIR / "all.tsv"),
                                  seed=0, progress=None)
    assert set(metrics) == {"finetune", "replay"}
    text = (tmp_path / "tables.md").read_text()
    assert "## Table 1: Hits@10" in text and "## Table 2: MRR" in text
    assert text.count("\n| S6 |") == 4  # a row "after S6" for each strategy, in each table
    assert (tmp_path / "seed_curves.png").stat().st_size > 5000
    assert (tmp_path / "finetune" / "matrix_mrr.csv").exists()
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert written == json.loads(json.dumps(metrics))  # the file holds what the run measured
    assert all(0.0 < m["avg_mrr_seen"] <= 1.0 and "forgetting" in m for m in written.values())


def test_robot_session_keeps_valid_and_test_to_what_train_knows():
    facts = [("a.o", "ObjInRoom", "kitchen.r"), ("b.o", "ObjInRoom", "kitchen.r")] * 5 + [("z.o", "HasMat", "wood.m")]
    exam = [("a.o", "ObjInRoom", "bedroom.r"), ("x3.o", "ObjInRoom", "bathroom.r"), ("q.o", "HasMat", "wood.m")]
    s = robot_session(sorted(set(facts)) + [(f"x{i}.o", "ObjInRoom", "kitchen.r") for i in range(20)], exam, seed=1)
    seen = {x for h, _, t in s.train for x in (h, t)}
    assert all(h in seen and t in seen for h, _, t in s.valid + s.test)
    assert ("q.o", "HasMat", "wood.m") not in s.test  # q.o is in no training triple
    assert set(s.test) <= set(exam) and not set(s.test) & set(s.train)


def test_no_session_trains_on_another_sessions_valid_or_test():
    from bt_robot.experiments.sessions import Session

    a, b, c, d = (("a.o", "ObjInRoom", "kitchen.r"), ("b.o", "ObjInRoom", "kitchen.r"),
                  ("c.o", "ObjInRoom", "kitchen.r"), ("d.o", "ObjInRoom", "kitchen.r"))
    sessions, removed = disjoint([Session([a, b], [], [c]), Session([c, d], [b], [])])
    assert removed == 2 and sessions[0].train == [a] and sessions[1].train == [d]
    assert sessions[0].test == [c] and sessions[1].valid == [b]
