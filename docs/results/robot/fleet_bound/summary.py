"""Means ± 95 % t intervals of bound.py's rows (python summary.py bound_gain.jsonl)."""

import json
import sys

from bt_robot.stats import mean_ci

rows = [json.loads(line) for line in open(sys.argv[1])]
keys = [k for k in rows[0] if k != "run"]
print(f"{len(rows)} runs: {', '.join(r['run'].rsplit('/', 1)[-1] for r in rows)}")
for k in keys:
    print(f"{k:45s} {mean_ci([float(r[k]) for r in rows]).fmt()}")
for k in ("every teachable general | all", "taught general | all", "all taught | all"):
    above = sum(1 for r in rows if r[k] >= r["final"])
    print(f"seeds where offline on '{k.split(' |')[0]}' reaches the run's own final: {above} of {len(rows)}")
