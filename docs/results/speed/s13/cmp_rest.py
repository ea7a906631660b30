"""Compare robot.jsonl, tree.jsonl, sessions.jsonl of two run dirs, timing fields aside (uuids renamed
by first appearance). tree.jsonl and robot.jsonl hold a line at every change of the tree's tip and one
every 50 ticks; the ticks a run makes while its training runs (simulated time stands still) depend on
how fast the machine trains, so the periodic lines fall at other moments from run to run even on one
code. Compared here: the lines at a change of tip (a line whose tip differs from the line before), their
tick numbers aside, robot.jsonl's lines beside them; and, whole, the lines before the first training."""
import json, re, sys
from pathlib import Path
TIMING = re.compile(r"(seconds|_ms|_hz|wall|duration|elapsed)")
UUID = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")
def norm(o, ids, drop=()):
    if isinstance(o, dict):
        return {k: norm(v, ids) for k, v in o.items() if not TIMING.search(k) and k not in drop}
    if isinstance(o, list):
        return [norm(v, ids) for v in o]
    if isinstance(o, str) and UUID.match(o):
        return "id%d" % ids.setdefault(o, len(ids))
    return o
def load(d, f):
    return [json.loads(l) for l in (d / f).read_text().splitlines()]
def changes(tree, robot):
    keep = [i for i in range(len(tree)) if i == 0 or tree[i]["tip"] != tree[i - 1]["tip"]]
    return [tree[i] for i in keep], [robot[i] for i in keep]
def before_training(tree, robot):
    n = next((i for i, r in enumerate(robot) if r.get("activity") == "training"), len(robot))
    return tree[:n], robot[:n]
a, b = Path(sys.argv[1]), Path(sys.argv[2]); ok = True
def report(name, la, lb):
    global ok
    same = la == lb
    ok &= same
    print(("same " if same else "DIFF ") + name + f" ({len(la)} vs {len(lb)} lines)")
    if not same:
        for i, (x, y) in enumerate(zip(la, lb)):
            if x != y:
                print("  first diff line", i, json.dumps(x)[:300], "\n  vs", json.dumps(y)[:300]); break
ta, ra, tb, rb = load(a, "tree.jsonl"), load(a, "robot.jsonl"), load(b, "tree.jsonl"), load(b, "robot.jsonl")
ia, ib = {}, {}
ca, cb = changes(ta, ra), changes(tb, rb)
report("tree.jsonl at changes of tip (tick aside)", [norm(x, ia, ("tick",)) for x in ca[0]], [norm(x, ib, ("tick",)) for x in cb[0]])
report("robot.jsonl at changes of tip", [norm(x, {}) for x in ca[1]], [norm(x, {}) for x in cb[1]])
pa, pb = before_training(ta, ra), before_training(tb, rb)
report("tree.jsonl whole, before the first training", [norm(x, ia) for x in pa[0]], [norm(x, ib) for x in pb[0]])
report("robot.jsonl whole, before the first training", [norm(x, {}) for x in pa[1]], [norm(x, {}) for x in pb[1]])
report("sessions.jsonl", [norm(x, {}) for x in load(a, "sessions.jsonl")], [norm(x, {}) for x in load(b, "sessions.jsonl")])
print("REST OK" if ok else "REST DIFFERENT")
