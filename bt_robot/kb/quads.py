"""The quads the knowledge base writes, built from records: an observation's history and
current-state entries, a fact record, an answered question, the fact an answer produced or
affirmed, a belief row, a person's reliability and a retraction.

Each builder is a function of its inputs (the record, the ontology that checks its keys and the
current session); none reads or writes a store, so each can be tested without one. The
:class:`~bt_robot.kb.knowledge_base.KnowledgeBase` reads what a write depends on (is the fact
held already? which graphs hold a record to retract?) and hands it in. A quad is
``(subject, predicate, object, graph)`` of rdflib terms.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable
from datetime import datetime, timedelta, timezone
from typing import NamedTuple

from rdflib import RDF, RDFS, Literal, URIRef
from rdflib.term import Node

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb.records import OUTCOMES, QA, QUESTION_KINDS, SPATIAL_RELATIONS, BeliefRow, Fact, Observation, Triple
from bt_robot.kb.terms import (
    BELIEF_GRAPH,
    CURRENT_GRAPH,
    INSTANCE_NS,
    PROV,
    SOSA,
    belief_iri,
    bt,
    entity_iri,
    fact_iri,
    instance_iri,
    person_iri,
    question_iri,
    relation_iri,
    sensor_iri,
    session_graph,
    time_literal,
)
from bt_robot.kb.validate import check_fact, check_kind, session_of
from bt_robot.ontology import Ontology

Quad = tuple[Node, Node, Node, Node]
"""(subject, predicate, object, graph)."""

OBSERVATION = URIRef(SOSA + "Observation")
FEATURE_OF_INTEREST = URIRef(SOSA + "hasFeatureOfInterest")
RESULT_TIME = URIRef(SOSA + "resultTime")
MADE_BY_SENSOR = URIRef(SOSA + "madeBySensor")
GENERATED_AT = URIRef(PROV + "generatedAtTime")
ATTRIBUTED_TO = URIRef(PROV + "wasAttributedTo")
PERSON = URIRef(PROV + "Person")

RETRACTABLE_SOURCES = ("human-confirmed", "human-corrected", "predicted")
"""The sources of fact records an answer can retract (prior knowledge never is)."""


# ---- observation buckets -------------------------------------------------------------------
def hour_key(t: datetime) -> str:
    """The UTC hour of a time, 'YYYY-MM-DDTHH' (the observation bucket key)."""
    return t.astimezone(timezone.utc).strftime("%Y-%m-%dT%H")


def days_between(start: datetime, end: datetime) -> list[str]:
    """The UTC dates ('YYYY-MM-DD') that [start, end) touches."""
    d = start.astimezone(timezone.utc).date()
    last = end.astimezone(timezone.utc).date()
    out = []
    while d <= last:
        out.append(d.isoformat())
        d += timedelta(days=1)
    return out


def hours_between(start: datetime, end: datetime) -> list[str]:
    """The hour keys that [start, end) touches."""
    t = start.astimezone(timezone.utc).replace(minute=0, second=0, microsecond=0)
    out = []
    while t < end:
        out.append(hour_key(t))
        t += timedelta(hours=1)
    return out


# ---- experience ----------------------------------------------------------------------------
class ObservationQuads(NamedTuple):
    """What one observation writes: its node, its history quads (in its session's graph), the
    instance's current-state quads (``g:current``, replacing the instance's old ones unless a
    newer observation is there), the instance IRI and the observation's time literal."""

    iri: URIRef
    history: list[Quad]
    current: list[Quad]
    instance: URIRef
    time: Literal


def observation_quads(obs: Observation, ontology: Ontology, current_session: int,
                      iri: URIRef | None = None) -> ObservationQuads:
    """The quads of one observation (its node ``iri``: a new ``inst:obs/<uuid>`` when None)."""
    if obs.relation not in SPATIAL_RELATIONS:
        raise UnknownNameError("spatial relation", obs.relation, SPATIAL_RELATIONS)
    if not 0.0 <= float(obs.confidence) <= 1.0:
        raise UserError(f"observation confidence must be in [0, 1], got {obs.confidence}")
    if len(obs.position) != 3:
        raise UserError(f"observation position must be (x, y, z), got {obs.position!r}")
    session = session_of(obs.session, current_session)
    g = session_graph(session)
    inst, loc, room = instance_iri(obs.instance), instance_iri(obs.location), instance_iri(obs.room)
    cls = check_kind(ontology, obs.cls, "o", "observed class")
    lcls = check_kind(ontology, obs.location_cls, "l", "location class")
    rcls = check_kind(ontology, obs.room_cls, "r", "room class")
    t = time_literal(obs.time, "observation time")
    if iri is None:
        iri = URIRef(f"{INSTANCE_NS}obs/{uuid.uuid4().hex}")
    x, y, z = (Literal(float(v)) for v in obs.position)
    common: list[tuple[Node, Node]] = [
        (bt("objectClass"), cls), (bt("location"), loc), (bt("locationClass"), lcls),
        (bt("room"), room), (bt("roomClass"), rcls), (bt("spatialRelation"), Literal(obs.relation)),
        (RESULT_TIME, t), (bt("confidence"), Literal(float(obs.confidence))), (bt("session"), Literal(session)),
        (bt("x"), x), (bt("y"), y), (bt("z"), z), (MADE_BY_SENSOR, sensor_iri(obs.sensor)),
    ]
    history: list[Quad] = [(iri, RDF.type, OBSERVATION, g), (iri, FEATURE_OF_INTEREST, inst, g)]
    history += [(iri, p, o, g) for p, o in common]
    hour = hour_key(obs.time)
    day = hour[:10]
    history += [(iri, bt("roomHour"), Literal(f"{obs.room}@{hour}"), g),
                (iri, bt("locationHour"), Literal(f"{obs.location}@{hour}"), g),
                (iri, bt("roomDay"), Literal(f"{obs.room}@{day}"), g),
                (iri, bt("locationDay"), Literal(f"{obs.location}@{day}"), g)]
    if obs.detection_id is not None:
        history.append((iri, bt("detectionId"), Literal(str(obs.detection_id)), g))
    history += [(inst, RDF.type, cls, g), (loc, RDF.type, lcls, g), (room, RDF.type, rcls, g),
                (loc, bt("inRoom"), room, g)]
    summary = Literal("\t".join([obs.instance, obs.cls, obs.location, obs.location_cls, obs.room, obs.room_cls,
                                 obs.relation, str(t), repr(float(obs.confidence)), str(session),
                                 *(repr(float(v)) for v in obs.position), obs.sensor.replace("\t", " ")]))
    history.append((iri, bt("summary"), summary, g))
    current: list[Quad] = [(inst, p, o, CURRENT_GRAPH) for p, o in common]
    current += [(inst, bt("lastObservation"), iri, CURRENT_GRAPH), (inst, bt("currentSummary"), summary, CURRENT_GRAPH)]
    return ObservationQuads(iri, history, current, inst, t)


# ---- general knowledge ---------------------------------------------------------------------
def attributed(subject: URIRef, person: str, g: URIRef) -> list[Quad]:
    """``subject`` attributed to ``person`` (a prov:Person labelled with the name), in graph ``g``."""
    p = person_iri(person)
    return [(subject, ATTRIBUTED_TO, p, g), (p, RDF.type, PERSON, g), (p, RDFS.label, Literal(person), g)]


def fact_quads(fact: Fact, ontology: Ontology, current_session: int) -> tuple[URIRef, list[Quad]]:
    """A fact's node (``inst:fact/<hash of head, relation, tail, source>``) and its record's
    quads, with the plain triple, in its session's graph."""
    h, r, t, rel = check_fact(ontology, fact)
    session = session_of(fact.session, current_session, fact.source)
    g = session_graph(session)
    f = fact_iri(fact.head, rel, fact.tail, fact.source)
    quads: list[Quad] = [
        (f, RDF.type, bt("Fact"), g), (f, bt("head"), h, g), (f, bt("relation"), r, g), (f, bt("tail"), t, g),
        (f, bt("source"), Literal(fact.source), g), (f, bt("session"), Literal(session), g),
        (h, r, t, g),
    ]
    if fact.time is not None:
        quads.append((f, GENERATED_AT, time_literal(fact.time, "fact time"), g))
    if fact.person:
        quads += attributed(f, fact.person, g)
    if fact.question_id is not None:
        quads.append((f, bt("questionId"), Literal(str(fact.question_id)), g))
    if fact.detection_id is not None:
        quads.append((f, bt("detectionId"), Literal(str(fact.detection_id)), g))
    if fact.confidence is not None:
        quads.append((f, bt("confidence"), Literal(float(fact.confidence)), g))
    return f, quads


# ---- answers -------------------------------------------------------------------------------
def qa_quads(qa: QA, current_session: int) -> tuple[URIRef, URIRef, list[Quad]]:
    """An answered question's node, its session's graph and its quads (without the fact it
    produced: :func:`answer_fact_quads`)."""
    if qa.kind not in QUESTION_KINDS:
        raise UnknownNameError("question kind", qa.kind, QUESTION_KINDS)
    if qa.outcome not in OUTCOMES:
        raise UnknownNameError("question outcome", qa.outcome, OUTCOMES)
    session = session_of(qa.session, current_session)
    g = session_graph(session)
    q = question_iri(qa.question_id)
    quads: list[Quad] = [
        (q, RDF.type, bt("Question"), g), (q, bt("questionId"), Literal(qa.question_id), g),
        (q, bt("text"), Literal(qa.text), g), (q, bt("questionKind"), Literal(qa.kind), g),
        (q, bt("askedAt"), time_literal(qa.asked, "question time"), g),
        (q, bt("outcome"), Literal(qa.outcome), g), (q, bt("session"), Literal(session), g),
    ]
    if qa.answer is not None:
        quads.append((q, bt("answerText"), Literal(qa.answer), g))
    if qa.answered is not None:
        quads.append((q, bt("answeredAt"), time_literal(qa.answered, "answer time"), g))
    if qa.person:
        quads += attributed(q, qa.person, g)
    for value, prop, make in ((qa.head, "aboutHead", entity_iri), (qa.relation, "aboutRelation", relation_iri),
                              (qa.tail, "aboutTail", entity_iri)):
        if value is not None:
            quads.append((q, bt(prop), make(value), g))
    if qa.claims:
        if qa.head is None or qa.relation is None:
            raise UserError(f"question {qa.question_id}: claims need the question's head and relation")
        for tail, holds in qa.claims:
            quads.append((q, bt("claimTrue" if holds else "claimFalse"), entity_iri(tail), g))
    if qa.hedged:
        quads.append((q, bt("hedged"), Literal(True), g))
    if qa.group is not None:
        quads.append((q, bt("claimGroup"), Literal(qa.group), g))
    if qa.named_group is not None:
        quads.append((q, bt("namedGroup"), Literal(qa.named_group), g))
    return q, g, quads


def answer_fact_quads(q: URIRef, g: URIRef, fact: Fact, held: URIRef | None, ontology: Ontology,
                      current_session: int) -> list[Quad]:
    """The link from question ``q`` to the fact its answer gave: ``bt:affirmed`` to ``held``, the
    fact node that already holds the triple (prior knowledge or told before; a known fact is an
    answer, not a new fact), or, when ``held`` is None, ``bt:produced`` and the new fact's quads."""
    if held is not None:
        return [(q, bt("affirmed"), held, g)]
    f, quads = fact_quads(fact, ontology, current_session)
    return [(q, bt("produced"), f, g), *quads]


def retraction(triple: Triple, rel: str, source: str, graph: URIRef, q: URIRef) -> tuple[str, list[Quad]]:
    """The DELETE DATA line and the quads that retract one fact record of ``triple`` (relation
    name ``rel``) from ``source`` stored in ``graph``: the record is kept, re-typed
    ``bt:RetractedFact`` retracted by question ``q``, and its plain triple removed."""
    h, _, t = triple
    f = fact_iri(h, rel, t, source)
    delete = (f"GRAPH {graph.n3()} {{ {f.n3()} {RDF.type.n3()} {bt('Fact').n3()} . "
              f"{entity_iri(h).n3()} {relation_iri(rel).n3()} {entity_iri(t).n3()} . }}")
    return delete, [(f, RDF.type, bt("RetractedFact"), graph), (f, bt("retractedBy"), q, graph)]


def reinstatement(triple: Triple, rel: str, source: str, graph: URIRef, q: URIRef, g: URIRef) -> tuple[str, list[Quad]]:
    """The DELETE DATA line and the quads that hold again a retracted fact record of ``triple``
    from ``source``, kept in ``graph``: the inverse of :func:`retraction`. The record is typed
    ``bt:Fact`` again with its plain triple, keeps its provenance (the question that first gave
    it) and its ``bt:retractedBy``, and is ``bt:reinstatedBy`` question ``q`` (in ``q``'s graph
    ``g``: ``q bt:reinstated f``), whose answer brought the robot's belief back."""
    h, _, t = triple
    f = fact_iri(h, rel, t, source)
    delete = f"GRAPH {graph.n3()} {{ {f.n3()} {RDF.type.n3()} {bt('RetractedFact').n3()} . }}"
    return delete, [(f, RDF.type, bt("Fact"), graph), (entity_iri(h), relation_iri(rel), entity_iri(t), graph),
                    (f, bt("reinstatedBy"), q, graph), (q, bt("reinstated"), f, g)]


# ---- beliefs -------------------------------------------------------------------------------
def belief_quads(row: BeliefRow, ontology: Ontology, session: int) -> list[Quad]:
    """One triple's belief node (``inst:belief/<hash of the triple>``) in ``g:belief``, written
    in learning session ``session``."""
    from bt_robot.belief import STATUSES

    if row.status not in STATUSES:
        raise UnknownNameError("belief status", row.status, STATUSES)
    if not 0.0 <= row.belief <= 1.0:
        raise UserError(f"belief must be in [0, 1], got {row.belief}")
    rel = ontology.relation(row.relation).name
    b = belief_iri(*row.triple)
    g = BELIEF_GRAPH
    quads: list[Quad] = [
        (b, RDF.type, bt("Belief"), g), (b, bt("head"), entity_iri(row.head), g),
        (b, bt("relation"), relation_iri(rel), g), (b, bt("tail"), entity_iri(row.tail), g),
        (b, bt("belief"), Literal(round(float(row.belief), 6)), g), (b, bt("status"), Literal(row.status), g),
        (b, bt("support"), Literal(int(row.support)), g), (b, bt("against"), Literal(int(row.against)), g),
        (b, bt("session"), Literal(session), g)]
    for person in row.people:
        p = person_iri(person)
        quads += [(b, bt("toldBy"), p, g), (p, RDF.type, PERSON, g), (p, RDFS.label, Literal(person), g)]
    return quads


RELIABILITY_PROPERTIES = ("sensitivity", "specificity", "answers")


def reliability_quads(name: str, sensitivity: float, specificity: float, answers: int) -> list[Quad]:
    """A person's estimated reliability in ``g:belief``: sensitivity, specificity, answers."""
    p = person_iri(name)
    g = BELIEF_GRAPH
    return [(p, bt("sensitivity"), Literal(float(sensitivity)), g), (p, bt("specificity"), Literal(float(specificity)), g),
            (p, bt("answers"), Literal(int(answers)), g), (p, RDF.type, PERSON, g), (p, RDFS.label, Literal(name), g)]


def belief_replacement(beliefs: Iterable[BeliefRow], reliabilities: Iterable[tuple[str, float, float, int]],
                       ontology: Ontology, session: int) -> tuple[list[tuple], list[Quad]]:
    """The delete patterns ``(subject, predicate or None, graph)`` and the quads that replace
    the belief graph's rows of ``beliefs`` and the persons' ``reliabilities``."""
    patterns: list[tuple] = []
    quads: list[Quad] = []
    for row in beliefs:
        patterns.append((belief_iri(*row.triple), None, BELIEF_GRAPH))
        quads += belief_quads(row, ontology, session)
    for name, sens, spec, n in reliabilities:
        p = person_iri(name)
        patterns += [(p, bt(prop), BELIEF_GRAPH) for prop in RELIABILITY_PROPERTIES]
        quads += reliability_quads(name, sens, spec, n)
    return patterns, quads


__all__ = [
    "ObservationQuads", "Quad", "RETRACTABLE_SOURCES", "answer_fact_quads", "attributed", "belief_quads",
    "belief_replacement", "days_between", "fact_quads", "hour_key", "hours_between", "observation_quads",
    "qa_quads", "reliability_quads", "retraction",
]
