import json, glob, collections, math
import numpy as np
from bt_robot.experiments.mistakes import household_truth
from bt_robot.kge.triples import load_tsv
from bt_robot.paths import THOR_U_DIR
from sklearn.metrics import roc_auc_score
truth = household_truth()
train = load_tsv(THOR_U_DIR / "train.tsv")
pop = collections.Counter((r, t) for h, r, t in train)
rows = []
for f in sorted(glob.glob("/tmp/ask14/rk/ranks_s*.jsonl")):
    seen = set()
    for line in open(f):
        d = json.loads(line); k = (d["head"], d["rel"], d["tail"])
        if k in seen: continue
        seen.add(k); d["true"] = k in truth; d["seed"] = f; d["pop"] = pop[(d["rel"], d["tail"])]
        rows.append(d)
y = np.array([not r["true"] for r in rows])  # positive = false (a slip)
print(len(rows), "named tails ranked;", int(y.sum()), "false")
feats = {"pct": [(r["rank"] - 1) / r["n"] for r in rows], "rank": [r["rank"] for r in rows],
         "-p": [-r["p"] for r in rows], "-p/pmax": [-r["p"] / r["pmax"] for r in rows],
         "-pop": [-r["pop"] for r in rows], "-p/psum": [-r["p"] / r["psum"] for r in rows]}
for k, v in feats.items(): print(f"AUC {k:8s} {roc_auc_score(y, v):.3f}")
by = collections.defaultdict(lambda: [0, 0])
for r, yy in zip(rows, y): by[(r["rel"], bool(yy))][0] += 1
for k in sorted(by): print(k, by[k][0])
# flagged share at the current cut (rank > ceil(0.2 n))
cut = np.array([r["rank"] > max(1, math.ceil(0.2 * r["n"])) for r in rows])
print("current cut: false flagged", cut[y].mean().round(3), "true flagged", cut[~y].mean().round(3))
for rel in sorted({r["rel"] for r in rows}):
    m = np.array([r["rel"] == rel for r in rows])
    if y[m].sum() and (~y[m]).sum():
        print(rel, "n", m.sum(), "AUC pct", round(roc_auc_score(y[m], np.array(feats["pct"])[m]), 3),
              "AUC -p", round(roc_auc_score(y[m], np.array(feats["-p"])[m]), 3),
              "false flagged", cut[m & y].mean().round(2), "true flagged", cut[m & ~y].mean().round(2))
