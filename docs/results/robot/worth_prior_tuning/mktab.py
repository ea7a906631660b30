import json, sys
from pathlib import Path
from bt_robot.kb.knowledge_base import KnowledgeBase
from bt_robot.tree.dialogue import DialogueMemory
tot = {"opened": {}, "followed": {}, "guessed": {}}
for d in sys.argv[2:]:
    kb = KnowledgeBase.open(Path(d) / "kb", create=False)
    w = DialogueMemory.from_kb(kb).worth
    kb.close()
    for name in tot:
        for k, (a, p) in getattr(w, name).items():
            key = "|".join(map(str, k)) if isinstance(k, tuple) else str(k)
            t = tot[name].setdefault(key, [0, 0]); t[0] += a; t[1] += p
json.dump(tot, open(sys.argv[1], "w"), indent=1, sort_keys=True)
for name, tab in tot.items():
    for k, (a, p) in sorted(tab.items()): print(name, k, a, p, round(p / a, 3))
