"""false_facts.py RUNS_DIR: each new fact of the runs under RUNS_DIR (seed* folders) that the household's truth does not hold,
with every answer that claimed it; then every new fact counted by (true, relation, the groups of the answers that named it)."""
import json, sys, collections
from pathlib import Path
from bt_robot.experiments.mistakes import household_truth
from bt_robot.kb import KnowledgeBase
truth = household_truth()
c = collections.Counter()
for d in sorted(Path(sys.argv[1]).glob("seed*")):
    if not d.is_dir(): continue
    new = [f for f in map(json.loads, (d / "facts.jsonl").read_text().splitlines()) if f.get("new")]
    with KnowledgeBase.open(d / "kb", read_only=True) as kb:
        ans = kb.answers()
    beliefs = {(r["head"], r["relation"], r["tail"]): r for r in map(json.loads, (d / "beliefs.jsonl").read_text().splitlines()) if "head" in r}
    for f in new:
        t = (f["head"], f["relation"], f["tail"])
        said = [a for a in ans if (a.head, a.relation) == t[:2] and any(tl == t[2] and h for tl, h in a.claims)]
        grp = tuple(sorted({str(a.named_group if a.kind != "yes_no" or a.tail != t[2] else a.group) for a in said}))
        c[(t in truth, f["relation"], grp)] += 1
        if t not in truth:
            b = beliefs.get(t, {})
            print(d.name, t, f"belief {b.get('belief')} {b.get('status')}")
            for a in said:
                print("    ", a.session, a.kind, a.outcome, "group", a.group, "named", a.named_group, repr(a.text[:70]), "->", repr((a.answer or "")[:60]))
print()
for k, v in sorted(c.items(), key=lambda kv: (kv[0][0], -kv[1])):
    print(k, v)
