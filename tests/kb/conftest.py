"""A small KB, built in each test, on both the in-memory store and Oxigraph on disk."""

from __future__ import annotations

from datetime import datetime, timedelta, timezone

import pytest

from bt_robot.kb import QA, Fact, KnowledgeBase, Observation

T0 = datetime(2026, 3, 1, 9, 0, tzinfo=timezone.utc)


def obs(instance, cls, location, location_cls, minutes, room="kitchen_1", room_cls="kitchen.r", relation="on",
        session=None, confidence=0.9):
    return Observation(instance, cls, location, location_cls, room, room_cls, relation, T0 + timedelta(minutes=minutes),
                       (1.0, 2.0, 0.9), "head_camera", confidence, session, f"det-{instance}-{minutes}")


@pytest.fixture(params=["memory", "oxigraph"])
def kb(request, tmp_path):
    location = ":memory:" if request.param == "memory" else tmp_path / "kb"
    with KnowledgeBase.open(location) as k:
        yield k


@pytest.fixture
def filled(kb):
    """Session 1: mug_2 on the counter, then on the table; apple_1 on the counter; a book in
    the living room. Prior: two facts. Session 1 and 2: confirmed / corrected facts, answers."""
    kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r"), ("book.o", "ObjInRoom", "living_room.r")])
    kb.begin_session(1)
    kb.record_observation(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0))
    kb.record_observation(obs("apple_1", "apple.o", "countertop_1", "countertop.l", 2))
    kb.record_observation(obs("mug_2", "mug.o", "diningtable_1", "diningtable.l", 10))
    kb.record_observation(obs("book_1", "book.o", "sofa_1", "sofa.l", 20, room="living_room_1", room_cls="living_room.r"))
    kb.record_observation(obs("mug_3", "mug.o", "sofa_1", "sofa.l", 30, room="living_room_1", room_cls="living_room.r"))
    kb.add_fact(Fact("mug.o", "ObjOnLoc", "countertop.l", "human-confirmed", time=T0, person="Anna", question_id="q1"))
    kb.record_answer(
        QA("q2", "Is the apple in the kitchen?", "yes_no", T0 + timedelta(minutes=3), "yes", T0 + timedelta(minutes=4),
           "Anna", "confirmed", head="apple.o", relation="ObjInRoom", tail="kitchen.r"),
        Fact("apple.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna", question_id="q2"),
    )
    kb.record_answer(QA("q3", "Is the book in the bathroom?", "yes_no", T0 + timedelta(minutes=5), "no",
                        T0 + timedelta(minutes=6), "Anna", "rejected", head="book.o", relation="ObjInRoom",
                        tail="bathroom.r"))
    kb.begin_session(2)
    kb.add_fact(Fact("book.o", "ObjOnLoc", "shelf.l", "human-corrected", time=T0, person="Ben"))
    kb.add_fact(Fact("cup.o", "ObjInRoom", "kitchen.r", "predicted", confidence=0.7))
    return kb
