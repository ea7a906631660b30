"""The quad builders of bt_robot.kb.quads, without a store: what each record writes, where."""

from __future__ import annotations

from datetime import datetime, timezone

import pytest
from rdflib import RDF, Literal, URIRef

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb import QA, BeliefRow, Fact
from bt_robot.kb.quads import (
    RETRACTABLE_SOURCES,
    answer_fact_quads,
    belief_replacement,
    days_between,
    fact_quads,
    hour_key,
    hours_between,
    observation_quads,
    qa_quads,
    retraction,
)
from bt_robot.kb.terms import BELIEF_GRAPH, CURRENT_GRAPH, PRIOR_GRAPH, bt, entity_iri, fact_iri, session_graph
from bt_robot.ontology import default_ontology

from .conftest import T0, obs

ONTO = default_ontology()


def test_an_observation_goes_to_its_session_graph_and_its_instance_to_the_current_graph():
    node = URIRef("https://w3id.org/bt-robot/instance/obs/fixed")
    built = observation_quads(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0), ONTO, 3, iri=node)
    assert built.iri == node
    assert {q[3] for q in built.history} == {session_graph(3)}
    assert {q[3] for q in built.current} == {CURRENT_GRAPH}
    assert (built.instance, bt("lastObservation"), node, CURRENT_GRAPH) in built.current
    assert (node, bt("roomHour"), Literal("kitchen_1@2026-03-01T09"), session_graph(3)) in built.history
    assert (node, bt("detectionId"), Literal("det-mug_2-0"), session_graph(3)) in built.history


def test_an_observation_with_its_own_session_ignores_the_current_one():
    built = observation_quads(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0, session=1), ONTO, 5)
    assert {q[3] for q in built.history} == {session_graph(1)}


def test_the_same_sighting_recorded_twice_gets_two_observation_nodes():
    o = obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0)
    assert observation_quads(o, ONTO, 1).iri != observation_quads(o, ONTO, 1).iri


@pytest.mark.parametrize("bad, message", [
    ({"relation": "under"}, "spatial relation"),
    ({"confidence": 1.5}, "confidence must be in [0, 1]"),
    ({"location_cls": "kitchen.r"}, "expected a location"),
])
def test_an_observation_that_cannot_be_stored_is_refused_before_any_quad(bad, message):
    from dataclasses import replace

    o = replace(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0), **bad)
    with pytest.raises(UserError, match=message.replace("[", r"\[").replace("]", r"\]")):
        observation_quads(o, ONTO, 1)


def test_a_prior_fact_goes_to_the_prior_graph_with_its_plain_triple():
    f, quads = fact_quads(Fact("mug.o", "ObjInRoom", "kitchen.r", "prior"), ONTO, 4)
    assert f == fact_iri("mug.o", "ObjInRoom", "kitchen.r", "prior")
    assert {q[3] for q in quads} == {PRIOR_GRAPH}
    assert (entity_iri("mug.o"), bt("ObjInRoom"), entity_iri("kitchen.r"), PRIOR_GRAPH) in quads


def test_a_told_fact_is_attributed_to_the_person_in_the_current_session():
    f, quads = fact_quads(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna"), ONTO, 2)
    g = session_graph(2)
    assert (f, bt("session"), Literal(2), g) in quads
    assert any(p == URIRef("http://www.w3.org/ns/prov#wasAttributedTo") for _, p, _, _ in quads)


def test_a_fact_whose_tail_is_of_the_wrong_kind_names_the_relation():
    with pytest.raises(UserError, match="tail of ObjInRoom"):
        fact_quads(Fact("mug.o", "ObjInRoom", "countertop.l", "prior"), ONTO, 0)


def test_a_fact_of_an_unknown_source_is_refused_naming_the_source():
    with pytest.raises(UnknownNameError, match="unknown fact source 'rumour'"):
        fact_quads(Fact("mug.o", "ObjInRoom", "kitchen.r", "rumour"), ONTO, 1)


def qa(**kw):
    base = dict(question_id="q7", text="Is the mug in the kitchen?", kind="yes_no", asked=T0, answer="no, the bedroom",
                outcome="corrected", head="mug.o", relation="ObjInRoom", tail="kitchen.r")
    return QA(**{**base, **kw})


def test_an_answer_keeps_what_it_says_of_each_tail():
    q, g, quads = qa_quads(qa(claims=(("kitchen.r", False), ("bedroom.r", True))), 1)
    assert g == session_graph(1)
    assert (q, bt("claimFalse"), entity_iri("kitchen.r"), g) in quads
    assert (q, bt("claimTrue"), entity_iri("bedroom.r"), g) in quads


def test_claims_without_the_question_s_head_are_refused():
    with pytest.raises(UserError, match="claims need the question's head"):
        qa_quads(qa(head=None, claims=(("kitchen.r", True),)), 1)


def test_a_known_fact_is_affirmed_and_a_new_one_produced_with_its_record():
    q, g, _ = qa_quads(qa(), 1)
    fact = Fact("mug.o", "ObjInRoom", "bedroom.r", "human-corrected")
    held = fact_iri("mug.o", "ObjInRoom", "bedroom.r", "prior")
    assert answer_fact_quads(q, g, fact, held, ONTO, 1) == [(q, bt("affirmed"), held, g)]
    new = answer_fact_quads(q, g, fact, None, ONTO, 1)
    f = fact_iri("mug.o", "ObjInRoom", "bedroom.r", "human-corrected")
    assert new[0] == (q, bt("produced"), f, g) and (f, RDF.type, bt("Fact"), g) in new


def test_a_retraction_deletes_the_type_and_the_plain_triple_and_keeps_the_record_retyped():
    q = URIRef("https://w3id.org/bt-robot/instance/question/q7")
    g = session_graph(2)
    delete, quads = retraction(("mug.o", "ObjInRoom", "kitchen.r"), "ObjInRoom", "human-confirmed", g, q)
    f = fact_iri("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed")
    assert delete.startswith(f"GRAPH {g.n3()} {{ {f.n3()} ") and entity_iri("kitchen.r").n3() in delete
    assert quads == [(f, RDF.type, bt("RetractedFact"), g), (f, bt("retractedBy"), q, g)]
    assert "prior" not in RETRACTABLE_SOURCES


def test_a_belief_update_replaces_each_row_and_each_person_s_reliability_in_the_belief_graph():
    row = BeliefRow("mug.o", "ObjInRoom", "kitchen.r", 0.8123456789, "held", 2, 0, ("Anna",))
    patterns, quads = belief_replacement([row], [("Anna", 0.9, 0.8, 3)], ONTO, 2)
    assert len(patterns) == 1 + 3 and {p[2] for p in patterns} == {BELIEF_GRAPH}
    assert {q[3] for q in quads} == {BELIEF_GRAPH}
    assert any(p == bt("belief") and o == Literal(0.812346) for _, p, o, _ in quads)
    assert any(p == bt("answers") and o == Literal(3) for _, p, o, _ in quads)


def test_a_belief_of_an_unknown_status_is_refused():
    with pytest.raises(UnknownNameError, match="belief status"):
        belief_replacement([BeliefRow("mug.o", "ObjInRoom", "kitchen.r", 0.5, "unsure")], [], ONTO, 1)


def test_bucket_keys_are_utc_hours_and_dates_of_the_window():
    t = datetime(2026, 3, 1, 23, 30, tzinfo=timezone.utc)
    assert hour_key(t) == "2026-03-01T23"
    end = datetime(2026, 3, 2, 1, 0, tzinfo=timezone.utc)
    assert hours_between(t, end) == ["2026-03-01T23", "2026-03-02T00"]
    assert days_between(t, end) == ["2026-03-01", "2026-03-02"]
