"""cover.py RUNS HOME [HOME ...]: for each home that joined a fleet of `experiment fleet --runs RUNS` (seeds
100-109; HOME: the joining homes' names, home_3 home_4 with 3 founders, home_6 home_7 with 6), the pool it read
(pooled.jsonl), how much of it is among its teachable general facts, among its exam (left out at intake,
bt_robot.fleet.pool.take_pooled), about its classes; means ± 95 % t over the homes.

exam_s15/cover.txt: `cover.py /tmp/fleet15/fl home_3 home_4`; exam_6founders/cover.txt: `cover.py /tmp/fleet15/fl6 home_6 home_7`."""
import json, sys
from pathlib import Path
from bt_robot.exam import read_exam
from bt_robot.experiments.bounds import _inputs
from bt_robot.fleet.shared import is_general
from bt_robot.stats import mean_ci
rows = []
for k in range(100, 110):
    for h in sys.argv[2:]:
        d = Path(sys.argv[1]) / f"seed{k}" / "fleet" / h
        exam = read_exam(d / "exam")
        cfg, prior, teachable, known_true = _inputs(d, exam)
        tg = {t for t in teachable if is_general(t[1])}
        recs = [json.loads(l) for l in (d / "sessions.jsonl").read_text().splitlines()]
        pooled = [json.loads(l) for l in (d / "pooled.jsonl").read_text().splitlines()] if (d / "pooled.jsonl").exists() else []
        pool = {(p["head"], p["relation"], p["tail"]) for p in pooled}
        heads = {o.cls for o in __import__("bt_robot.world", fromlist=["load_scene"]).load_scene(d / ".." / "scenes" / f"{h}.yaml").objects} if (d / ".." / "scenes" / f"{h}.yaml").exists() else set()
        exam_g = {t for t in exam.home if is_general(t[1])}
        rows.append({"pool": len(pool), "pool_teachable": len(pool & tg), "pool_exam": len(pool & exam_g), "teachable_general": len(tg),
                     "pool_about_its_classes": len({t for t in pool if t[0] in heads})})
for key in rows[0]:
    print(f"{key:25s} {mean_ci([r[key] for r in rows]).fmt(1)}")
