"""Every experience and general query on a small KB (memory and Oxigraph)."""

from __future__ import annotations

from datetime import timedelta

import pytest

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb import QA, Fact

from .conftest import T0, obs


def test_last_seen_instance_is_its_latest_place(filled):
    (s,) = filled.last_seen("mug_2")
    assert (s.location, s.location_cls, s.room, s.relation) == ("diningtable_1", "diningtable.l", "kitchen_1", "on")
    assert s.time == T0 + timedelta(minutes=10) and s.time.tzinfo is not None
    assert s.session == 1 and s.sensor == "head_camera" and s.position == (1.0, 2.0, 0.9)


def test_last_seen_class_gives_each_instance_newest_first(filled):
    got = filled.last_seen("mug.o")
    assert [(s.instance, s.location) for s in got] == [("mug_3", "sofa_1"), ("mug_2", "diningtable_1")]


def test_last_seen_known_class_never_seen_is_empty(filled):
    assert filled.last_seen("toaster.o") == []


def test_last_seen_unknown_instance_offers_closest(filled):
    with pytest.raises(UnknownNameError) as err:
        filled.last_seen("mug_4")
    assert "mug_2" in err.value.suggestions


def test_older_observation_does_not_replace_current_state(filled):
    filled.record_observation(obs("mug_2", "mug.o", "sinkbasin_1", "sinkbasin.l", 5, relation="in"))
    assert filled.last_seen("mug_2")[0].location == "diningtable_1"
    assert len(filled.history("mug_2")) == 3


def test_history_newest_first_and_window(filled):
    assert [s.location for s in filled.history("mug_2")] == ["diningtable_1", "countertop_1"]
    assert [s.location for s in filled.history("mug_2", end=T0 + timedelta(minutes=5))] == ["countertop_1"]


def test_seen_in_room_instance_and_class_with_window(filled):
    assert {s.instance for s in filled.seen_in_room("kitchen_1")} == {"mug_2", "apple_1"}
    assert len(filled.seen_in_room("kitchen_1")) == 3
    window = filled.seen_in_room("kitchen.r", T0 + timedelta(minutes=1), T0 + timedelta(minutes=11))
    assert [(s.instance, s.location) for s in window] == [("mug_2", "diningtable_1"), ("apple_1", "countertop_1")]
    assert filled.seen_in_room("living_room.r", T0, T0 + timedelta(minutes=25))[0].instance == "book_1"


def test_seen_on_location_in_window(filled):
    assert [s.instance for s in filled.seen_on("countertop_1")] == ["apple_1", "mug_2"]
    assert [s.instance for s in filled.seen_on("countertop.l", start=T0 + timedelta(minutes=1))] == ["apple_1"]
    assert filled.seen_on("countertop_1", start=T0 + timedelta(hours=1)) == []


def test_on_now_reads_current_state(filled):
    assert [s.instance for s in filled.on_now("countertop_1")] == ["apple_1"]  # mug_2 moved away
    assert [s.instance for s in filled.on_now("sofa.l")] == ["mug_3", "book_1"]
    assert [s.instance for s in filled.in_room_now("living_room_1")] == ["mug_3", "book_1"]


def test_unknown_location_offers_closest(filled):
    with pytest.raises(UnknownNameError) as err:
        filled.on_now("countertop_2")
    assert "countertop_1" in err.value.suggestions


def test_instances_current_state(filled):
    now = {s.instance: (s.cls, s.location, s.room) for s in filled.instances()}
    assert now == {"mug_2": ("mug.o", "diningtable_1", "kitchen_1"), "apple_1": ("apple.o", "countertop_1", "kitchen_1"),
                   "book_1": ("book.o", "sofa_1", "living_room_1"), "mug_3": ("mug.o", "sofa_1", "living_room_1")}


def test_general_facts_by_session_and_source(filled):
    assert filled.general_facts(sessions=[0]) == [("book.o", "ObjInRoom", "living_room.r"), ("mug.o", "ObjInRoom", "kitchen.r")]
    assert filled.general_facts(sessions=[2], sources=["human-corrected"]) == [("book.o", "ObjOnLoc", "shelf.l")]
    assert ("cup.o", "ObjInRoom", "kitchen.r") in filled.general_facts()
    assert ("cup.o", "ObjInRoom", "kitchen.r") not in filled.general_facts(sources=["prior", "human-confirmed", "human-corrected"])
    with pytest.raises(UnknownNameError):
        filled.general_facts(sources=["human-confirmd"])


def test_counts_per_session_and_source(filled):
    assert filled.facts_per_session() == {0: 2, 1: 2, 2: 2}
    assert filled.facts_per_source() == {"human-confirmed": 2, "human-corrected": 1, "predicted": 1, "prior": 2}
    assert filled.count_facts() == 6
    assert filled.count_facts(session=1, source="human-confirmed") == 2
    assert filled.count_facts(session=0, source="human-confirmed") == 0


def test_confirmed_in_session(filled):
    got = filled.confirmed_in_session(1)
    assert {(f.head, f.relation, f.tail, f.person) for f in got} == {
        ("mug.o", "ObjOnLoc", "countertop.l", "Anna"), ("apple.o", "ObjInRoom", "kitchen.r", "Anna")}
    assert [f.source for f in filled.confirmed_in_session(2)] == ["human-corrected"]  # not the predicted one
    assert filled.confirmed_in_session(3) == []


def test_facts_about_and_known_tails(filled):
    about = filled.facts_about("kitchen.r")
    assert {f.head for f in about} == {"mug.o", "apple.o", "cup.o"}
    assert {f.source for f in filled.facts_about("mug.o")} == {"prior", "human-confirmed"}
    assert filled.known_tails("mug.o", "ObjInRoom") == {"kitchen.r"}
    assert filled.known_tails("cup.o", "ObjInRoom", sources=["prior"]) == set()
    with pytest.raises(UnknownNameError) as err:
        filled.facts_about("mgu.o")
    assert "mug.o" in err.value.suggestions


def test_answers_with_the_fact_they_produced(filled):
    got = filled.answers(session=1)
    assert [q.question_id for q in got] == ["q2", "q3"]
    assert got[0].fact is not None and got[0].fact.triple == ("apple.o", "ObjInRoom", "kitchen.r")
    assert got[1].outcome == "rejected" and got[1].fact is None and got[1].tail == "bathroom.r"
    assert filled.answers(session=2) == []


def test_answers_link_the_facts_a_read_of_every_fact_finds(filled):
    """answers() reads each linked fact by its node: the same facts as the read of every fact,
    keyed by node, that it did before, for a produced fact and one an answer affirms (prior)."""
    from bt_robot.kb.terms import fact_iri

    filled.record_answer(QA("q9", "Is the mug in the kitchen?", "yes_no", T0 + timedelta(minutes=40), "yes",
                            T0 + timedelta(minutes=41), "Ben", "confirmed", head="mug.o", relation="ObjInRoom",
                            tail="kitchen.r"),
                         Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Ben", question_id="q9"))
    every = {str(fact_iri(f.head, f.relation, f.tail, f.source)): f for f in filled._facts()}
    got = filled.answers()
    linked = [q for q in got if q.fact is not None]
    assert {q.question_id for q in linked} == {"q2", "q9"}
    assert next(q for q in linked if q.question_id == "q9").fact.source == "prior"  # affirmed, not stored again
    for q in linked:
        assert q.fact == every[str(fact_iri(q.fact.head, q.fact.relation, q.fact.tail, q.fact.source))]
    assert [q.fact for q in filled.answers(session=1)] == [q.fact for q in got if q.session == 1]


def test_add_fact_twice_is_stored_once(filled):
    before = filled.count_facts()
    assert filled.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "prior")) is False
    assert filled.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed")) is True
    assert filled.count_facts() == before + 1
    assert filled.add_prior([("mug.o", "ObjInRoom", "kitchen.r")]) == 0


def test_bad_facts_are_refused_with_the_reason(kb):
    with pytest.raises(UnknownNameError) as err:
        kb.add_fact(Fact("mug.o", "ObjInRom", "kitchen.r", "prior"))
    assert err.value.suggestions[0] == "ObjInRoom"
    with pytest.raises(UserError, match="expected a room"):
        kb.add_fact(Fact("mug.o", "ObjInRoom", "countertop.l", "prior"))
    with pytest.raises(UnknownNameError):
        kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "guessed"))
    assert kb.count_facts() == 0


def test_naive_time_is_refused(kb):
    from datetime import datetime

    with pytest.raises(UserError, match="timezone-aware"):
        kb.record_observation(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0).__class__(
            "mug_2", "mug.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r", "on", datetime(2026, 1, 1),
            (0, 0, 0)))
    assert kb.instances() == []


def test_session_survives_reopen(tmp_path):
    from bt_robot.kb import KnowledgeBase

    with KnowledgeBase.open(tmp_path / "kb") as kb:
        assert kb.current_session == 0
        kb.begin_session(3)
    with KnowledgeBase.open(tmp_path / "kb", create=False) as kb:
        assert kb.current_session == 3
        kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed"))
        assert kb.facts_per_session() == {3: 1}


def test_short_windows_on_one_place_read_hour_buckets_with_same_answers(filled, monkeypatch):
    # a window of <= 48 h on a room / location instance reads hour buckets, <= 400 days day
    # buckets; longer ones, and open-ended ones, scan
    from bt_robot.kb.queries import SIGHTINGS_BY

    filled.record_observation(obs("cup_1", "cup.o", "countertop_1", "countertop.l", 60 * 3))  # 3 h later
    texts: list[str] = []
    select = filled._select
    monkeypatch.setattr(filled, "_select", lambda text, **b: texts.append(text) or select(text, **b))

    def read(start, end):
        texts.clear()
        got = filled.seen_on("countertop_1", start, end)
        return got, set(texts)

    start = T0 - timedelta(minutes=30)
    short, used = read(start, T0 + timedelta(hours=4))
    assert used == {SIGHTINGS_BY["loc_hour"]}
    days, used = read(start, T0 + timedelta(hours=50))
    assert used == {SIGHTINGS_BY["loc_day"]}
    scan, used = read(start, T0 + timedelta(days=500))
    assert used == {SIGHTINGS_BY["loc"]}
    assert [s.instance for s in short] == [s.instance for s in days] == [s.instance for s in scan] == [
        "cup_1", "apple_1", "mug_2"]
    assert [s.instance for s in filled.seen_on("countertop_1", T0 + timedelta(minutes=1), T0 + timedelta(days=3))] == [
        "cup_1", "apple_1"]
    cut = filled.seen_in_room("kitchen_1", T0 + timedelta(minutes=1), T0 + timedelta(minutes=10))
    assert [s.instance for s in cut] == ["apple_1"]  # the end is exclusive: mug_2 at +10 min is out


def test_fact_rows_one_row_per_source_and_session(filled):
    rows = filled.fact_rows()
    assert ("mug.o", "ObjInRoom", "kitchen.r", "prior", 0) in rows
    assert all(r[3] in ("prior", "human-confirmed", "human-corrected", "predicted") for r in rows)
    assert rows == sorted(rows)
    assert {r[:3] for r in rows} == set(filled.general_facts())
    assert all(r[3] == "prior" for r in filled.fact_rows(sources=["prior"]))


def test_instance_classes_vote_by_confidence(filled):
    assert filled.instance_classes() == {"mug_2": "mug.o", "apple_1": "apple.o", "book_1": "book.o", "mug_3": "mug.o"}
    # the detector takes the apple for a mug once, last, less sure than the time it saw an apple
    filled.record_observation(obs("apple_1", "mug.o", "countertop_1", "countertop.l", 40, confidence=0.6))
    assert filled.last_seen("apple_1")[0].cls == "mug.o"  # the current state says what was seen last ...
    assert filled.instance_classes()["apple_1"] == "apple.o"  # ... the fused class what most sightings say
    filled.record_observation(obs("apple_1", "mug.o", "countertop_1", "countertop.l", 50, confidence=0.6))
    assert filled.instance_classes()["apple_1"] == "mug.o"  # 1.2 against 0.9


def test_fact_rows_read_once_until_a_write_and_again_after_each_kind(filled):
    """Every fact row is read once until the next write: a second reader reads no store, and
    after each kind of write (one fact, many, an answer, a correction, an update, quads) the
    rows are those a fresh read gives."""
    from rdflib import URIRef

    from bt_robot.kb import queries as Q

    reads = []
    select = filled._select

    def counting(text, **bindings):
        if text == Q.FACT_TRIPLES and not bindings:
            reads.append(1)
        return select(text, **bindings)

    filled._select = counting
    first = filled.fact_rows()
    assert filled.fact_rows() == first and filled.general_facts() == sorted({r[:3] for r in first})
    assert len(reads) == 1

    def fresh():  # read past the cache, not counted
        filled._select = select
        try:
            return sorted(filled._read_fact_rows())
        finally:
            filled._select = counting

    writes = [
        lambda: filled.add_fact(Fact("cup.o", "ObjOnLoc", "countertop.l", "human-confirmed", time=T0, person="Anna")),
        lambda: filled.add_facts([Fact("plate.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna")]),
        lambda: filled.record_answer(
            QA("q7", "Is the fork in the kitchen?", "yes_no", T0 + timedelta(minutes=50), "yes",
               T0 + timedelta(minutes=51), "Anna", "confirmed", head="fork.o", relation="ObjInRoom", tail="kitchen.r"),
            Fact("fork.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna", question_id="q7")),
        lambda: filled.correct_fact(
            QA("q8", "Where is the fork?", "open", T0 + timedelta(minutes=52), "the dining room",
               T0 + timedelta(minutes=53), "Anna", "corrected", head="fork.o", relation="ObjInRoom", tail="kitchen.r"),
            ("fork.o", "ObjInRoom", "kitchen.r")),
        lambda: filled.query("DELETE WHERE { GRAPH ?g { ?f bt:source \"predicted\" } }", write=True),
        lambda: filled.insert_quads([(URIRef("https://example.org/x"), URIRef("https://example.org/p"),
                                      URIRef("https://example.org/y"), URIRef("https://example.org/g"))]),
    ]
    for write in writes:
        before = filled.fact_rows()
        write()
        assert filled.fact_rows() == fresh()
    assert filled.fact_rows() != first and before != first  # the writes changed the rows
    assert len(reads) == 1 + len(writes)


def test_known_tails_of_every_relation_are_known_tails_one_by_one(filled):
    """One look-up for a head's tails of several relations: each relation's set is known_tails'."""
    filled.add_fact(Fact("mug.o", "ObjInRoom", "living_room.r", "human-confirmed", time=T0, person="Anna"))
    relations = sorted(filled.ontology.relations)
    for head in ("mug.o", "apple.o", "book.o", "cup.o", "fork.o"):
        got = filled.known_tails_of(head, relations)
        assert got == {r: filled.known_tails(head, r) for r in relations}
    assert filled.known_tails_of("mug.o", ["ObjInRoom"]) == {"ObjInRoom": {"kitchen.r", "living_room.r"}}
    with pytest.raises(UnknownNameError):
        filled.known_tails_of("mug.o", ["ObjInRom"])
