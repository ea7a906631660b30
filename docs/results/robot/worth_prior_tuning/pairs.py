"""Per (head, relation): the sequence of open-question outcomes; classify the unknowns."""
import sys, collections
from pathlib import Path
from bt_robot.kb.knowledge_base import KnowledgeBase
tot = collections.Counter()
for d in sys.argv[1:]:
    kb = KnowledgeBase.open(Path(d) / "kb", create=False)
    seq = collections.defaultdict(list)
    c = collections.Counter()
    for qa in kb.answers():
        k = (qa.head, qa.relation)
        first = not seq[k]
        had_fact = any(o in ("confirmed", "corrected") for _, o in seq[k])
        fu = qa.question_id.startswith("f")
        kind = "follow" if "Anything else" in qa.text else qa.kind
        if qa.outcome == "unknown":
            tag = "first" if first else ("after_fact" if had_fact else "after_nofact")
            excl = "excl" if "else" in qa.text else "plain"
            c[(kind, excl, tag, "unknown")] += 1
        else:
            c[(kind, "excl" if "else" in qa.text else "plain", "first" if first else ("after_fact" if had_fact else "after_nofact"), qa.outcome)] += 1
        seq[k].append((kind, qa.outcome))
    kb.close()
    tot.update(c)
n = len(sys.argv) - 1
for k, v in sorted(tot.items()): print(k, round(v / n, 1))
