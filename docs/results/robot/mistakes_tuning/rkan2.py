import json, glob, collections, math
from bt_robot.experiments.mistakes import household_truth
truth = household_truth()
c = collections.Counter()
for s in range(1, 9):
    flagged = {}
    for line in open(f"/tmp/ask14/rk/ranks_s{s}.jsonl"):
        d = json.loads(line)
        flagged.setdefault((d["head"], d["rel"], d["tail"]), d["rank"] > max(1, math.ceil(0.2 * d["n"])))
    bel = {}
    for line in open(f"/tmp/ask14/rk/run_s{s}/beliefs.jsonl"):
        b = json.loads(line)
    for line in open(f"/tmp/ask14/rk/run_s{s}/qa.jsonl"):
        r = json.loads(line)
        if r["kind"] != "open" or r["outcome"] != "corrected" or not r["claims"]: continue
        t = tuple(r["claims"][0][:3])
        if r["fact"] is None:
            c[("doubted", t in truth, {True: "flagged", False: "ranked-ok", None: "unranked"}[flagged.get(t)], r["hedged"])] += 1
        else:
            c[("held", t in truth, {True: "flagged", False: "ranked-ok", None: "unranked"}[flagged.get(t)], r["hedged"])] += 1
for k in sorted(c, key=str): print(k, c[k])
print("--- doubted true ranked-ok by relation")
c2 = collections.Counter()
for s in range(1, 9):
    flagged = {}
    for line in open(f"/tmp/ask14/rk/ranks_s{s}.jsonl"):
        d = json.loads(line)
        flagged.setdefault((d["head"], d["rel"], d["tail"]), d["rank"] > max(1, math.ceil(0.2 * d["n"])))
    for line in open(f"/tmp/ask14/rk/run_s{s}/qa.jsonl"):
        r = json.loads(line)
        if r["kind"] != "open" or r["outcome"] != "corrected" or not r["claims"]: continue
        t = tuple(r["claims"][0][:3])
        if r["fact"] is None and flagged.get(t) is False:
            c2[(t[1], t in truth, r["session"])] += 1
for k in sorted(c2, key=str): print(k, c2[k])
