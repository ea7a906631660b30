"""A person corrects a fact the robot said back ("no, I meant the bathroom")."""

from __future__ import annotations

from bt_robot.kb import QA, Fact

from .conftest import T0


def test_correction_retracts_the_wrong_fact_and_stores_the_right_one_in_one_write(kb):
    kb.begin_session(1)
    kb.record_answer(QA("q1", "Is the mug in the kitchen?", "yes_no", T0, "yes", T0, "Anna", "confirmed", head="mug.o",
                        relation="ObjInRoom", tail="kitchen.r"),
                     Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna", question_id="q1"))
    assert kb.known_tails("mug.o", "ObjInRoom") == {"kitchen.r"}
    qa = QA("q2", "OK: the mug is in the kitchen.", "open", T0, "no, I meant the bathroom", T0, "Anna", "corrected",
            head="mug.o", relation="ObjInRoom", tail="bathroom.r")
    right = Fact("mug.o", "ObjInRoom", "bathroom.r", "human-corrected", time=T0, person="Anna", question_id="q2")
    retracted, new = kb.correct_fact(qa, ("mug.o", "ObjInRoom", "kitchen.r"), right)
    assert (retracted, new) == (1, True)
    assert kb.known_tails("mug.o", "ObjInRoom") == {"bathroom.r"}
    assert ("mug.o", "ObjInRoom", "kitchen.r") not in kb.general_facts()
    # the plain triple is gone too, and the retracted record keeps its provenance
    assert not kb.query("ASK { GRAPH ?g { <https://w3id.org/bt-robot/entity/mug.o> "
                        "<https://w3id.org/bt-robot/ns#ObjInRoom> <https://w3id.org/bt-robot/entity/kitchen.r> } }").boolean
    rows = kb.query("SELECT ?q WHERE { GRAPH ?g { ?f a bt:RetractedFact ; bt:retractedBy ?q ; prov:wasAttributedTo ?p } }").rows
    assert len(rows) == 1
    assert [a.question_id for a in kb.answers()] == ["q1", "q2"]


def test_prior_knowledge_is_never_retracted(kb):
    kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r")])
    kb.begin_session(1)
    qa = QA("q3", "OK.", "open", T0, "no, that's wrong", T0, "Anna", "rejected", head="mug.o", relation="ObjInRoom",
            tail="kitchen.r")
    assert kb.correct_fact(qa, ("mug.o", "ObjInRoom", "kitchen.r")) == (0, False)
    assert "kitchen.r" in kb.known_tails("mug.o", "ObjInRoom")


def test_a_fact_already_held_is_an_answer_that_affirms_it_not_a_new_fact(kb):
    kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r")])
    kb.begin_session(1)
    qa = QA("q1", "Where is the mug, then?", "open", T0, "the kitchen", T0, "Anna", "corrected", head="mug.o",
            relation="ObjInRoom")
    new = kb.record_answer(qa, Fact("mug.o", "ObjInRoom", "kitchen.r", "human-corrected", time=T0, person="Anna",
                                    question_id="q1"))
    assert new is False
    assert kb.count_facts(source="human-corrected") == 0 and kb.count_facts(session=1) == 0
    (answer,) = kb.answers()
    assert answer.fact is not None and answer.fact.triple == ("mug.o", "ObjInRoom", "kitchen.r")
    assert answer.fact.source == "prior"  # the answer points to the record that holds the fact
    assert kb.query("ASK { GRAPH ?g { ?q bt:affirmed ?f } }").boolean
    # a second person-given fact of a triple told before is not stored twice either
    kb.record_answer(QA("q2", "Is the mug on the table?", "yes_no", T0, "yes", T0, "Anna", "confirmed",
                        head="mug.o", relation="ObjOnLoc", tail="diningtable.l"),
                     Fact("mug.o", "ObjOnLoc", "diningtable.l", "human-confirmed", session=1, question_id="q2"))
    again = kb.record_answer(QA("q3", "Where does the mug go, then?", "open", T0, "the dining table", T0, "Ben",
                                "corrected", head="mug.o", relation="ObjOnLoc"),
                             Fact("mug.o", "ObjOnLoc", "diningtable.l", "human-corrected", session=1, question_id="q3"))
    assert again is False and kb.general_facts(sessions=[1]) == [("mug.o", "ObjOnLoc", "diningtable.l")]
    assert kb.count_facts(session=1) == 1


def _retract_then_hold_again(kb) -> None:
    """A fact stored, retracted by a later answer's evidence, and held again by a third answer."""
    fact = ("mug.o", "ObjInRoom", "bathroom.r")
    kb.begin_session(1)

    def ask(qid: str, answer: str, outcome: str, give: bool, retract=()):
        qa = QA(qid, "Is the mug in the bathroom?", "yes_no", T0, answer, T0, "Anna", outcome, 1, *fact)
        f = Fact(*fact, "human-confirmed", 1, T0, "Anna", qid) if give else None
        return kb.record_answer(qa, f, retract=retract)

    assert ask("q1", "yes", "confirmed", True)
    assert not ask("q2", "no", "rejected", False, retract=[fact])
    assert fact not in kb.general_facts()
    assert ask("q3", "yes", "confirmed", True)  # held again: new to what the robot holds
    assert fact in kb.general_facts() and kb.known_tails("mug.o", "ObjInRoom") == {"bathroom.r"}
    assert not ask("q4", "yes", "confirmed", True)  # now it is known: an answer that affirms it


def test_a_retracted_fact_held_again_is_its_own_record_typed_a_fact_again(kb):
    from bt_robot.integrity import check_kb

    _retract_then_hold_again(kb)
    rows = kb.query("SELECT ?q1 ?q2 ?q3 WHERE { GRAPH ?g { ?f a bt:Fact ; bt:questionId ?q1 ; bt:retractedBy ?r ; "
                    "bt:reinstatedBy ?b } GRAPH ?g2 { ?r bt:questionId ?q2 } GRAPH ?g3 { ?b bt:questionId ?q3 } }").rows
    assert [tuple(str(v) for v in r) for r in rows] == [("q1", "q2", "q3")]
    assert not kb.query("ASK { GRAPH ?g { ?f a bt:RetractedFact } }").boolean
    res = check_kb(kb)  # one record, its provenance the first question: nothing doubled or merged
    assert res.count("doubled") == 0 and res.count("provenance") == 0 and res.count("merged") == 0, res


def test_a_retracted_fact_is_held_again_at_a_sparql_endpoint_too(tmp_path):
    import pytest

    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.store import RemoteBackend
    from bt_robot.ontology import default_ontology

    from .oxigraph_server import OxigraphServer, oxigraph_cli

    if oxigraph_cli() is None:
        pytest.skip("the oxigraph CLI (pip install oxigraph) is missing")
    srv = OxigraphServer(tmp_path / "oxigraph").start()
    try:
        with KnowledgeBase(RemoteBackend(srv.url, None), default_ontology(), srv.url) as kb:
            _retract_then_hold_again(kb)
            assert kb.count_facts() == 1
    finally:
        srv.stop()
