"""Writer for the durability test: adds facts, observations and answers one by one and prints
``confirmed <i>`` after each write returned. Usage: python durability_writer.py KB_DIR START."""

from __future__ import annotations

import sys
from datetime import datetime, timedelta, timezone

from bt_robot.kb import QA, Fact, KnowledgeBase, Observation

T0 = datetime(2026, 3, 1, tzinfo=timezone.utc)


def main() -> None:
    directory, start = sys.argv[1], int(sys.argv[2])
    with KnowledgeBase.open(directory) as kb:
        if kb.current_session == 0:
            kb.begin_session(1)
        print("ready", flush=True)
        i = start
        while True:
            t = T0 + timedelta(seconds=i)
            kind = i % 3
            if kind == 0:
                kb.add_fact(Fact(f"thing{i}.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=t, person="Anna"))
            elif kind == 1:
                kb.record_observation(Observation(f"thing_{i}", f"thing{i}.o", "countertop_1", "countertop.l",
                                                  "kitchen_1", "kitchen.r", "on", t, (0.1 * i, 1.0, 0.9),
                                                  detection_id=f"d{i}"))
            else:
                kb.record_answer(QA(f"q{i}", f"Is the thing {i} in the kitchen?", "yes_no", t, "yes", t, "Ben",
                                    "confirmed", head=f"thing{i}.o", relation="ObjInRoom", tail="kitchen.r"),
                                 Fact(f"thing{i}.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=t,
                                      person="Ben", question_id=f"q{i}"))
            print(f"confirmed {i}", flush=True)
            i += 1


if __name__ == "__main__":
    main()
