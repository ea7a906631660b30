import json, sys, collections
from pathlib import Path
from bt_robot.experiments.mistakes import household_truth
truth = household_truth()
c = collections.Counter()
for d in sorted(p for p in Path(sys.argv[1]).glob(sys.argv[2]) if p.is_dir()):
    rows = [json.loads(l) for l in (d / "qa.jsonl").read_text().splitlines()]
    for r in rows:
        if r["kind"] == "yes_no":
            q = r["claims"][0][:3] if r["claims"] else None
            c[("yn", r["outcome"], q[1] if q else None, (tuple(q) in truth) if q else None)] += 1
        elif r["outcome"] == "corrected":
            t = tuple(r["claims"][0][:3]) if r["claims"] else ("?","?","?"); c[("named_held", r["fact"] is not None, t in truth)] += 1
            c[("named", t[1], t in truth)] += 1
n = len([p for p in Path(sys.argv[1]).glob(sys.argv[2]) if p.is_dir()])
for k, v in sorted(c.items(), key=str): print(k, round(v / n, 1))
