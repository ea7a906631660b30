"""One simulated robot for the fleet tests: answers questions on a shared ``oxigraph serve``.

``python fleet_writer.py URL NAME START FIRST COUNT [JOURNAL [PAUSE]]``: waits until time START (so
writers start together), then records 2 x COUNT answers, each with the fact it produced:
alternately fact i of :func:`facts` (i = 0 .. COUNT-1, the facts every writer adds, at the same
step) and fact FIRST + i (this writer's own). Prints one JSON line per acknowledged answer,
then the writer's stats. With JOURNAL, updates the server does not take are journalled there
(and replayed); PAUSE: seconds between answers.
"""

from __future__ import annotations

import json
import sys
import time
from datetime import datetime, timedelta, timezone

from bt_robot.kb import QA, Fact, KnowledgeBase
from bt_robot.kb.store import RemoteBackend
from bt_robot.ontology import default_ontology

T0 = datetime(2026, 3, 1, 9, 0, tzinfo=timezone.utc)


def facts() -> list[tuple[str, str, str]]:
    onto = default_ontology()
    objects = sorted(k for k in onto.entities if k.endswith(".o"))
    rooms = sorted(k for k in onto.entities if k.endswith(".r"))
    return [(o, "ObjInRoom", r) for o in objects for r in rooms]


def main(argv: list[str]) -> None:
    url, name, start, first, count = argv[0], argv[1], float(argv[2]), int(argv[3]), int(argv[4])
    journal = argv[5] if len(argv) > 5 else None
    pause = float(argv[6]) if len(argv) > 6 else 0.0
    kb = KnowledgeBase(RemoteBackend(url, None, journal), default_ontology(), url)
    every = facts()
    todo = [every[k] for i in range(count) for k in (i, first + i)]
    while time.time() < start:
        time.sleep(0.001)
    for i, (h, r, t) in enumerate(todo):
        qid = f"{name}-{i}"
        when = T0 + timedelta(seconds=i)
        qa = QA(qid, f"Is the {h} in the {t}?", "yes_no", when, "yes", when, name, "confirmed", 1, h, r, t)
        kb.record_answer(qa, Fact(h, r, t, "human-confirmed", 1, when, name, qid))
        print(json.dumps({"qid": qid, "fact": [h, r, t]}), flush=True)
        if pause:
            time.sleep(pause)
    backend = kb._backend
    assert isinstance(backend, RemoteBackend)
    backend.flush(timeout=120)
    s = backend.writer.stats
    print(json.dumps({"stats": {"sent": s.sent, "journalled": s.journalled, "replayed": s.replayed,
                                "repairs": s.repairs, "down_seconds": round(s.down_seconds, 3)}}), flush=True)
    kb.close()


if __name__ == "__main__":
    main(sys.argv[1:])
