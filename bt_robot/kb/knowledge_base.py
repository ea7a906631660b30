"""The robot's knowledge base: experience (observations with provenance) and general
class-level facts, as triples in named graphs of one rdflib ``Dataset``.

Graphs: ``g:prior`` (prior knowledge, session 0), ``g:session/N`` (what was observed, answered
and learnt in learning session N), ``g:current`` (where each instance is now: its latest
observation, replaced in the same write that records a newer one) and ``g:meta`` (the current
session). Terms: SOSA for observations (``sosa:Observation``, ``sosa:hasFeatureOfInterest``,
``sosa:resultTime``, ``sosa:madeBySensor``), PROV-O for facts and answers
(``prov:generatedAtTime``, ``prov:wasAttributedTo``), ``bt:`` for the rest.
"""

from __future__ import annotations

import re
import threading
import uuid
from collections.abc import Iterable, Mapping
from datetime import datetime, timedelta, timezone
from pathlib import Path

from rdflib import RDF, RDFS, Literal, URIRef

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb import queries as Q
from bt_robot.kb.records import (
    HELD_SOURCES,
    OUTCOMES,
    QA,
    QUESTION_KINDS,
    SOURCES,
    SPATIAL_RELATIONS,
    BeliefRow,
    Fact,
    Observation,
    Sighting,
    Triple,
)
from bt_robot.kb.results import QueryResult, from_rdflib
from bt_robot.kb.queries import render_update
from bt_robot.kb.store import Backend, open_backend
from bt_robot.kb.terms import (
    ALL_PREFIXES,
    BELIEF_GRAPH,
    CURRENT_GRAPH,
    INSTANCE_NS,
    META_GRAPH,
    PROV,
    SOSA,
    belief_iri,
    bt,
    entity_iri,
    fact_iri,
    instance_iri,
    key_of,
    person_iri,
    question_iri,
    relation_iri,
    sensor_iri,
    session_graph,
    time_literal,
    to_datetime,
)
from bt_robot.ontology import Ontology, default_ontology

_OBS = URIRef(SOSA + "Observation")
_FOI = URIRef(SOSA + "hasFeatureOfInterest")
_TIME = URIRef(SOSA + "resultTime")
_SENSOR = URIRef(SOSA + "madeBySensor")
_GEN_TIME = URIRef(PROV + "generatedAtTime")
_ATTRIB = URIRef(PROV + "wasAttributedTo")
_PERSON = URIRef(PROV + "Person")
_EARLIEST = datetime(1900, 1, 1, tzinfo=timezone.utc)
_LATEST = datetime(9000, 1, 1, tzinfo=timezone.utc)
_QUERY_FORMS = ("SELECT", "ASK", "CONSTRUCT", "DESCRIBE")
BUCKET_WINDOW = timedelta(hours=48)
"""Time windows up to this long on one room / location instance read hour buckets."""
DAY_BUCKET_WINDOW = timedelta(days=400)
"""Longer windows up to this long read day buckets; longer ones scan the place's observations."""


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


class KnowledgeBase:
    """One robot's (or a fleet's) knowledge; thread-safe (one lock around store access).

    Open with :meth:`open`; use as a context manager or call :meth:`close`.
    """

    def __init__(self, backend: Backend, ontology: Ontology, location: str) -> None:
        self._backend = backend
        self.ontology = ontology
        self.location = location
        self._lock = threading.RLock()
        self._closed = False
        for prefix, ns in ALL_PREFIXES.items():
            backend.dataset.bind(prefix, ns, override=True, replace=True)
        rows = list(self._select(Q.CURRENT_SESSION))
        self._session = int(rows[0][0].toPython()) if rows else 0

    # ---- opening -----------------------------------------------------------------------------
    @classmethod
    def open(cls, location: str | Path, ontology: Ontology | None = None, *, create: bool = True,
             update_url: str | None = None, read_only: bool = False) -> "KnowledgeBase":
        """Opens (or creates) a KB.

        ``location``: a directory (Oxigraph on disk, exclusively locked; a second opener gets a
        :class:`UserError` naming the directory and the owner), ``":memory:"`` (rdflib's memory
        store), or an ``http(s)://`` SPARQL 1.1 query URL (``update_url`` defaults to the same
        URL with ``/query`` replaced by ``/update``). ``read_only`` (a directory): Oxigraph's
        read-only open; the store must exist, nothing is written, no RocksDB log is rotated.
        """
        backend = open_backend(location, create and not read_only, update_url, read_only=read_only)
        try:
            return cls(backend, ontology or default_ontology(), str(location))
        except BaseException:
            backend.close()
            raise

    @property
    def kind(self) -> str:
        """'oxigraph', 'memory' or 'remote'."""
        return self._backend.kind

    @property
    def dataset(self):
        """The underlying rdflib ``Dataset`` (read it under :meth:`locked` from other threads)."""
        return self._backend.dataset

    def locked(self) -> threading.RLock:
        return self._lock

    def close(self) -> None:
        with self._lock:
            if not self._closed:
                self._closed = True
                self._backend.close()

    def __enter__(self) -> "KnowledgeBase":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- low level ---------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise UserError(f"knowledge base {self.location} is closed")

    def _select(self, text: str, **bindings: object) -> list:
        with self._lock:
            self._check_open()
            return self._backend.select(text, {k: v for k, v in bindings.items() if v is not None})

    def _write(self, deletes: list, inserts: list) -> None:
        with self._lock:
            self._check_open()
            self._backend.write(deletes, inserts)

    # ---- sessions ----------------------------------------------------------------------------
    @property
    def current_session(self) -> int:
        """The learning session writes go to (0 before any :meth:`begin_session`)."""
        return self._session

    def begin_session(self, n: int) -> None:
        """Makes ``n`` (>= 1) the current learning session, stored so a resumed run knows it."""
        if not isinstance(n, int) or n < 1:
            raise UserError(f"learning session must be an integer >= 1 (0 is the prior), got {n!r}")
        kb = bt("kb")
        with self._lock:
            self._write([(kb, bt("currentSession"), META_GRAPH)],
                        [(kb, bt("currentSession"), Literal(n), META_GRAPH)])
            self._session = n

    # ---- validation --------------------------------------------------------------------------
    def _check_kind(self, key: str, suffix: str, what: str) -> URIRef:
        kind = self.ontology.kind_of(key)
        if kind.suffix != suffix:
            expected = self.ontology.kinds[suffix]
            raise UserError(f"{what} {key!r} is a {kind.label}, expected a {expected.label} key (<name>.{suffix})")
        return entity_iri(key)

    def _check_fact(self, fact: Fact) -> tuple[URIRef, URIRef, URIRef, str]:
        rel = self.ontology.relation(fact.relation)
        if fact.source not in SOURCES:
            raise UnknownNameError("fact source", fact.source, SOURCES)
        h = self._check_kind(fact.head, rel.domain.suffix, f"head of {rel.name}")
        t = self._check_kind(fact.tail, rel.range.suffix, f"tail of {rel.name}")
        if fact.confidence is not None and not 0.0 <= fact.confidence <= 1.0:
            raise UserError(f"fact confidence must be in [0, 1], got {fact.confidence}")
        return h, relation_iri(rel.name), t, rel.name

    def _session_of(self, session: int | None, source: str = "") -> int:
        if session is None:
            return 0 if source == "prior" else self._session
        if not isinstance(session, int) or session < 0:
            raise UserError(f"session must be an integer >= 0, got {session!r}")
        return session

    # ---- experience writes -------------------------------------------------------------------
    def _observation_quads(self, obs: Observation) -> tuple[URIRef, list, list, URIRef, Literal]:
        if obs.relation not in SPATIAL_RELATIONS:
            raise UnknownNameError("spatial relation", obs.relation, SPATIAL_RELATIONS)
        if not 0.0 <= float(obs.confidence) <= 1.0:
            raise UserError(f"observation confidence must be in [0, 1], got {obs.confidence}")
        if len(obs.position) != 3:
            raise UserError(f"observation position must be (x, y, z), got {obs.position!r}")
        session = self._session_of(obs.session)
        g = session_graph(session)
        inst, loc, room = instance_iri(obs.instance), instance_iri(obs.location), instance_iri(obs.room)
        cls = self._check_kind(obs.cls, "o", "observed class")
        lcls = self._check_kind(obs.location_cls, "l", "location class")
        rcls = self._check_kind(obs.room_cls, "r", "room class")
        t = time_literal(obs.time, "observation time")
        iri = URIRef(f"{INSTANCE_NS}obs/{uuid.uuid4().hex}")
        x, y, z = (Literal(float(v)) for v in obs.position)
        common = [
            (bt("objectClass"), cls), (bt("location"), loc), (bt("locationClass"), lcls),
            (bt("room"), room), (bt("roomClass"), rcls), (bt("spatialRelation"), Literal(obs.relation)),
            (_TIME, t), (bt("confidence"), Literal(float(obs.confidence))), (bt("session"), Literal(session)),
            (bt("x"), x), (bt("y"), y), (bt("z"), z), (_SENSOR, sensor_iri(obs.sensor)),
        ]
        history = [(iri, RDF.type, _OBS, g), (iri, _FOI, inst, g)] + [(iri, p, o, g) for p, o in common]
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
        current = [(inst, p, o, CURRENT_GRAPH) for p, o in common] + [(inst, bt("lastObservation"), iri, CURRENT_GRAPH),
                                                                      (inst, bt("currentSummary"), summary, CURRENT_GRAPH)]
        return iri, history, current, inst, t

    def record_observation(self, obs: Observation) -> str:
        """Stores one observation and makes it the instance's current state (unless a newer one
        is already there), in one atomic write. Returns the observation's IRI."""
        iri, history, current, inst, t = self._observation_quads(obs)
        with self._lock:
            rows = self._select(Q.CURRENT_TIME, inst=inst)
            newer = rows and to_datetime(rows[0][0]) > obs.time
            if newer:
                self._write([], history)
            else:
                self._write([(inst, None, CURRENT_GRAPH)], history + current)
        return str(iri)

    def record_observations(self, observations: Iterable[Observation]) -> list[str]:
        """Bulk form of :meth:`record_observation` (one write for the history, one for the
        current state of the instances concerned)."""
        latest: dict = {}
        history_all: list = []
        iris: list[str] = []
        for obs in observations:
            iri, history, current, inst, _ = self._observation_quads(obs)
            history_all += history
            iris.append(str(iri))
            if inst not in latest or latest[inst][0] <= obs.time:
                latest[inst] = (obs.time, current)
        with self._lock:
            self._backend.bulk_insert(history_all)
            now = {inst: to_datetime(t) for t, inst in self._select(Q.CURRENT_TIME)}
            deletes, inserts = [], []
            for inst, (time, current) in latest.items():
                if inst in now and now[inst] > time:
                    continue
                deletes.append((inst, None, CURRENT_GRAPH))
                inserts += current
            if deletes:
                self._write(deletes, inserts)
        return iris

    # ---- general writes ----------------------------------------------------------------------
    def _fact_quads(self, fact: Fact) -> tuple[URIRef, list]:
        h, r, t, rel = self._check_fact(fact)
        session = self._session_of(fact.session, fact.source)
        g = session_graph(session)
        f = fact_iri(fact.head, rel, fact.tail, fact.source)
        quads = [
            (f, RDF.type, bt("Fact"), g), (f, bt("head"), h, g), (f, bt("relation"), r, g), (f, bt("tail"), t, g),
            (f, bt("source"), Literal(fact.source), g), (f, bt("session"), Literal(session), g),
            (h, r, t, g),
        ]
        if fact.time is not None:
            quads.append((f, _GEN_TIME, time_literal(fact.time, "fact time"), g))
        if fact.person:
            quads += _attributed(f, fact.person, g)
        if fact.question_id is not None:
            quads.append((f, bt("questionId"), Literal(str(fact.question_id)), g))
        if fact.detection_id is not None:
            quads.append((f, bt("detectionId"), Literal(str(fact.detection_id)), g))
        if fact.confidence is not None:
            quads.append((f, bt("confidence"), Literal(float(fact.confidence)), g))
        return f, quads

    def _exists(self, f: URIRef) -> bool:
        with self._lock:
            return self._backend.fact_exists(f)

    def add_fact(self, fact: Fact) -> bool:
        """Stores one class-level fact in one atomic write (returns after it is durable).
        False when the same fact from the same source is already stored (nothing is written)."""
        f, quads = self._fact_quads(fact)
        with self._lock:
            self._check_open()
            return self._backend.add_fact_record(f, quads)  # the remote one: one guarded update

    def _qa_quads(self, qa: QA) -> tuple[URIRef, URIRef, list]:
        if qa.kind not in QUESTION_KINDS:
            raise UnknownNameError("question kind", qa.kind, QUESTION_KINDS)
        if qa.outcome not in OUTCOMES:
            raise UnknownNameError("question outcome", qa.outcome, OUTCOMES)
        session = self._session_of(qa.session)
        g = session_graph(session)
        q = question_iri(qa.question_id)
        quads = [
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
            quads += _attributed(q, qa.person, g)
        for attr, prop, make in (("head", "aboutHead", entity_iri), ("relation", "aboutRelation", relation_iri),
                                 ("tail", "aboutTail", entity_iri)):
            value = getattr(qa, attr)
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

    def _held(self, fact: Fact) -> URIRef | None:
        """The stored fact node that already holds ``fact``'s triple (prior knowledge or a person's
        earlier answer, whatever its source), or None."""
        rel = self.ontology.relation(fact.relation).name
        for src in HELD_SOURCES:
            f = fact_iri(fact.head, rel, fact.tail, src)
            if self._exists(f):
                return f
        return None

    def _produced(self, q: URIRef, g: URIRef, fact: Fact | None, quads: list) -> bool:
        """Appends to ``quads`` the link from question ``q`` to the fact it gave: ``bt:produced``
        and the new fact's own quads, or, when the triple is already held (prior or told before),
        ``bt:affirmed`` to the fact node that holds it (a known fact is an answer, not a new
        fact). True when the fact is new."""
        if fact is None:
            return False
        self._check_fact(fact)
        held = self._held(fact)
        if held is not None:
            quads.append((q, bt("affirmed"), held, g))
            return False
        f, fquads = self._fact_quads(fact)
        quads.append((q, bt("produced"), f, g))
        quads += fquads
        return True

    def record_answer(self, qa: QA, fact: Fact | None = None, *,
                      retract: Iterable[Triple] = (), beliefs: Iterable[BeliefRow] = (),
                      reliabilities: Iterable[tuple[str, float, float, int]] = ()) -> bool:
        """Stores an answered question and the fact it produced (if any) in ONE atomic write,
        with what the answer changed in the robot's beliefs: held person-given triples to ``retract`` (their records kept as
        ``bt:RetractedFact``, retracted by this question), the belief graph's rows of ``beliefs``
        (replaced) and each person's estimated ``reliabilities`` (name, sensitivity,
        specificity, answers). Returns True when ``fact`` was new."""
        q, g, quads = self._qa_quads(qa)
        with self._lock:
            new = self._produced(q, g, fact, quads)
            deletes = []
            for triple in retract:
                d, extra = self._retraction(triple, q)
                deletes += d
                quads += extra
            patterns = []
            for row in beliefs:
                b = belief_iri(*row.triple)
                patterns.append((b, None, BELIEF_GRAPH))
                quads += self._belief_quads(b, row)
            for name, sens, spec, n in reliabilities:
                p = person_iri(name)
                for prop in ("sensitivity", "specificity", "answers"):
                    patterns.append((p, bt(prop), BELIEF_GRAPH))
                quads += [(p, bt("sensitivity"), Literal(float(sens)), BELIEF_GRAPH),
                          (p, bt("specificity"), Literal(float(spec)), BELIEF_GRAPH),
                          (p, bt("answers"), Literal(int(n)), BELIEF_GRAPH),
                          (p, RDF.type, _PERSON, BELIEF_GRAPH), (p, RDFS.label, Literal(name), BELIEF_GRAPH)]
            if not deletes and not patterns:
                self._write([], quads)
                return new
            text = render_update(patterns, quads)
            if deletes:
                text = "DELETE DATA {\n" + "\n".join(deletes) + "\n} ;\n" + text
            self._check_open()
            self._backend.update(text)
        return new

    def _belief_quads(self, b: URIRef, row: BeliefRow) -> list:
        from bt_robot.belief import STATUSES

        if row.status not in STATUSES:
            raise UnknownNameError("belief status", row.status, STATUSES)
        if not 0.0 <= row.belief <= 1.0:
            raise UserError(f"belief must be in [0, 1], got {row.belief}")
        rel = self.ontology.relation(row.relation).name
        g = BELIEF_GRAPH
        quads = [(b, RDF.type, bt("Belief"), g), (b, bt("head"), entity_iri(row.head), g),
                 (b, bt("relation"), relation_iri(rel), g), (b, bt("tail"), entity_iri(row.tail), g),
                 (b, bt("belief"), Literal(round(float(row.belief), 6)), g), (b, bt("status"), Literal(row.status), g),
                 (b, bt("support"), Literal(int(row.support)), g), (b, bt("against"), Literal(int(row.against)), g),
                 (b, bt("session"), Literal(self._session), g)]
        for person in row.people:
            p = person_iri(person)
            quads += [(b, bt("toldBy"), p, g), (p, RDF.type, _PERSON, g), (p, RDFS.label, Literal(person), g)]
        return quads

    def _retraction(self, triple: Triple, q: URIRef) -> tuple[list[str], list]:
        """The DELETE DATA lines and the quads that retract a triple's person-given (and predicted)
        records: each kept, re-typed ``bt:RetractedFact`` retracted by question ``q``, its plain
        triple removed. Prior knowledge is never retracted."""
        h, r, t = triple
        rel = self.ontology.relation(r).name
        deletes: list[str] = []
        quads: list = []
        for src in ("human-confirmed", "human-corrected", "predicted"):
            f = fact_iri(h, rel, t, src)
            for graph, _ in self._select(Q.FACT_GRAPH, f=f):
                deletes.append(f"GRAPH {graph.n3()} {{ {f.n3()} {RDF.type.n3()} {bt('Fact').n3()} . "
                               f"{entity_iri(h).n3()} {relation_iri(rel).n3()} {entity_iri(t).n3()} . }}")
                quads += [(f, RDF.type, bt("RetractedFact"), graph), (f, bt("retractedBy"), q, graph)]
        return deletes, quads

    def beliefs(self) -> list[BeliefRow]:
        """The belief graph: the robot's belief in each person-given triple, sorted."""
        out = []
        for h, r, t, b, status, sup, ag, people in self._select(Q.BELIEFS):
            names = tuple(sorted(set(str(people).split("\t")))) if people is not None and str(people) else ()
            out.append(BeliefRow(key_of(h), key_of(r), key_of(t), float(b.toPython()), str(status),
                                 int(sup.toPython()), int(ag.toPython()), names))
        return out

    def reliabilities(self) -> list[tuple[str, float, float, int]]:
        """(person, sensitivity, specificity, answers) as the robot last estimated them."""
        return [(str(p), float(a.toPython()), float(b.toPython()), int(n.toPython()))
                for p, a, b, n in self._select(Q.RELIABILITY)]

    def correct_fact(self, qa: QA, wrong: Triple, fact: Fact | None = None) -> tuple[int, bool]:
        """A person said a stored fact was wrong ("no, I meant the bathroom"): in ONE atomic write,
        the wrong fact's human-given records are retracted (each record is kept, re-typed
        ``bt:RetractedFact`` with ``bt:retractedBy`` the question, and its plain triple removed, so
        no query, export or training sees it again), and the answer and the right fact (if any)
        are stored. Prior knowledge is never retracted. Returns (records retracted, right fact new)."""
        q, g, quads = self._qa_quads(qa)
        with self._lock:
            deletes, extra = self._retraction(wrong, q)
            quads += extra
            retracted = len(deletes)
            new = self._produced(q, g, fact, quads)
            text = render_update((), quads)
            if deletes:
                text = "DELETE DATA {\n" + "\n".join(deletes) + "\n} ;\n" + text
            self._check_open()
            self._backend.update(text)
        return retracted, new

    def add_prior(self, triples: Iterable[Triple], source: str = "prior") -> int:
        """Bulk-adds class-level triples (the household graph) to the prior graph (session 0)
        in one write; returns how many were new."""
        facts = [Fact(h, r, t, source, session=0) for h, r, t in triples]
        with self._lock:
            have = {(h, r, t, s) for h, r, t, s, _ in self._fact_rows()}
            quads, added = [], 0
            for fact in facts:
                key = (fact.head, self.ontology.relation(fact.relation).name, fact.tail, source)
                if key in have:
                    continue
                have.add(key)
                quads += self._fact_quads(fact)[1]
                added += 1
            if quads:
                self._backend.bulk_insert(quads)
        return added

    # ---- general reads -----------------------------------------------------------------------
    def _fact_rows(self, **bindings: object) -> list[tuple[str, str, str, str, int]]:
        return [(key_of(h), key_of(r), key_of(t), str(src), int(s.toPython()))
                for h, r, t, src, s in self._select(Q.FACT_TRIPLES, **bindings)]

    def _facts(self, **bindings: object) -> list[Fact]:
        out = []
        for f, h, r, t, src, session, time, person, qid, det, conf in self._select(Q.FACTS, **bindings):
            out.append(Fact(key_of(h), key_of(r), key_of(t), str(src), int(session.toPython()), to_datetime(time),
                            str(person) if person is not None else None, str(qid) if qid is not None else None,
                            str(det) if det is not None else None, float(conf.toPython()) if conf is not None else None))
        return out

    def fact_rows(self, sources: Iterable[str] | None = None) -> list[tuple[str, str, str, str, int]]:
        """Every stored fact record as ``(head, relation, tail, source, session)``, in one query,
        sorted (a triple appears once per source and session that holds it)."""
        srcs = self._check_sources(sources)
        return sorted(row for row in self._fact_rows() if srcs is None or row[3] in srcs)

    def general_facts(self, sessions: Iterable[int] | None = None,
                      sources: Iterable[str] | None = None) -> list[Triple]:
        """Distinct class-level triples, e.g. ``("mug.o", "ObjInRoom", "kitchen.r")``, of the
        given sessions (0 = prior) and sources (None: all), sorted."""
        sess = set(sessions) if sessions is not None else None
        srcs = self._check_sources(sources)
        return sorted({(h, r, t) for h, r, t, src, s in self._fact_rows()
                       if (sess is None or s in sess) and (srcs is None or src in srcs)})

    def _check_sources(self, sources: Iterable[str] | None) -> set[str] | None:
        if sources is None:
            return None
        srcs = {sources} if isinstance(sources, str) else set(sources)
        for s in srcs:
            if s not in SOURCES:
                raise UnknownNameError("fact source", s, SOURCES)
        return srcs

    def _check_entity(self, key: str) -> URIRef:
        self.ontology.kind_of(key)
        iri = entity_iri(key)
        if key not in self.ontology.entities and not self._select(Q.FACT_TRIPLES, h=iri) \
                and not self._select(Q.FACT_TRIPLES, tl=iri):
            known = set(self.ontology.entities) | {k for row in self._fact_rows() for k in (row[0], row[2])}
            raise UnknownNameError("entity", key, sorted(known))
        return iri

    def facts_about(self, entity_key: str) -> list[Fact]:
        """Every stored fact with ``entity_key`` as head or tail (all sources, with provenance)."""
        iri = self._check_entity(entity_key)
        return self._facts(h=iri) + [f for f in self._facts(tl=iri) if f.head != entity_key]

    def known_tails(self, head: str, relation: str, sources: Iterable[str] | None = None) -> set[str]:
        """Tails stored for ``(head, relation, ?)`` (sources: None = all)."""
        rel = self.ontology.relation(relation)
        srcs = self._check_sources(sources)
        if srcs is None:  # every stored fact keeps its plain triple beside its record: one index look-up
            return {key_of(t) for _, _, t in self._select(Q.TAILS, h=entity_iri(head), r=relation_iri(rel.name))}
        return {t for _, _, t, src, _ in self._fact_rows(h=entity_iri(head), r=relation_iri(rel.name))
                if src in srcs}

    def _counts(self) -> list[tuple[int, str, int]]:
        return [(int(s.toPython()), str(src), int(n.toPython())) for s, src, n in self._select(Q.FACT_COUNTS)]

    def count_facts(self, session: int | None = None, source: str | None = None) -> int:
        """Number of stored facts (fact records: one per triple and source) in a session / of a source."""
        if source is not None:
            self._check_sources([source])
        return sum(n for s, src, n in self._counts()
                   if (session is None or s == session) and (source is None or src == source))

    def facts_per_session(self) -> dict[int, int]:
        out: dict[int, int] = {}
        for s, _, n in self._counts():
            out[s] = out.get(s, 0) + n
        return dict(sorted(out.items()))

    def facts_per_source(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for _, src, n in self._counts():
            out[src] = out.get(src, 0) + n
        return dict(sorted(out.items()))

    def confirmed_in_session(self, n: int) -> list[Fact]:
        """What people confirmed or corrected in learning session ``n``."""
        return [f for f in self._facts(session=Literal(int(n))) if f.source in ("human-confirmed", "human-corrected")]

    def answers(self, session: int | None = None) -> list[QA]:
        """Answered questions (of one session, or all), oldest first, with the fact each produced."""
        rows = self._select(Q.ANSWERS, session=Literal(int(session)) if session is not None else None)
        facts = {}
        if any(row[13] is not None for row in rows):
            facts = {str(fact_iri(f.head, f.relation, f.tail, f.source)): f for f in self._facts()}
        claims: dict[str, list[tuple[str, bool]]] = {}
        extra: dict[str, tuple[bool, str | None, str | None]] = {}
        for qid, tl, holds, hedged, group, named in self._select(Q.CLAIMS):
            claims.setdefault(str(qid), []).append((key_of(tl), bool(holds.toPython())))
            extra[str(qid)] = (bool(hedged.toPython()) if hedged is not None else False,
                               str(group) if group is not None else None, str(named) if named is not None else None)
        out = []
        seen: set[str] = set()
        for qn, qid, text, kind, asked, answer, answered, person, outcome, s, h, r, t, f in rows:
            if str(qid) in seen:  # a question that affirmed and produced (two ?f rows): once
                continue
            seen.add(str(qid))
            opt = lambda v: str(v) if v is not None else None  # noqa: E731
            hedged, group, named = extra.get(str(qid), (False, None, None))
            out.append(QA(str(qid), str(text), str(kind), to_datetime(asked), opt(answer), to_datetime(answered),
                          opt(person), str(outcome), int(s.toPython()), key_of(h) if h is not None else None,
                          key_of(r) if r is not None else None, key_of(t) if t is not None else None,
                          facts.get(str(f)) if f is not None else None,
                          tuple(sorted(claims.get(str(qid), []), key=lambda c: (not c[1], c[0]))), hedged, group,
                          named))
        return out

    # ---- experience reads --------------------------------------------------------------------
    @staticmethod
    def _sightings(rows: list) -> list[Sighting]:
        out = []
        for row in rows:
            inst, cls, loc, lcls, room, rcls, rel, t, conf, session, x, y, z, sensor = str(row[0]).split("\t")
            out.append(Sighting(inst, cls, loc, lcls, room, rcls, rel, datetime.fromisoformat(t), float(conf),
                                int(session), (float(x), float(y), float(z)), sensor))
        return out

    def _is_class(self, name: str) -> bool:
        return "." in name and name.rsplit(".", 1)[-1] in self.ontology.kinds

    def _place_binding(self, name: str, inst_var: str, cls_var: str, suffix: str, what: str) -> tuple[str, dict]:
        if self._is_class(name):
            return cls_var, {cls_var: self._check_kind(name, suffix, what)}
        return inst_var, {inst_var: instance_iri(name)}

    def _current(self, var: str | None, binding: dict) -> list[Sighting]:
        return self._sightings(self._select(Q.CURRENT_STATE_BY[var], **binding))

    def _seen(self, var: str, binding: dict, start: datetime | None, end: datetime | None) -> list[Sighting]:
        window = self._window(start, end)
        if var in ("room", "loc") and start is not None and end is not None and end - start <= DAY_BUCKET_WINDOW:
            name = key_of(binding[var])
            if end - start <= BUCKET_WINDOW:
                level, keys = "hour", hours_between(start, end)
            else:
                level, keys = "day", days_between(start, end)
            out = []
            # one query per bucket: Oxigraph evaluates a UNION of substituted buckets as scans
            for key in keys:
                out += self._sightings(self._select(Q.SIGHTINGS_BY[f"{var}_{level}"], bucket=Literal(f"{name}@{key}"),
                                                    **window))
            out.sort(key=lambda s: s.instance)
            out.sort(key=lambda s: s.time, reverse=True)
            return out
        return self._sightings(self._select(Q.SIGHTINGS_BY[var], **binding, **window))

    def _known(self, out: list[Sighting], name: str, what: str, suffix: str) -> list[Sighting]:
        """``out``; when it is empty, raises UnknownNameError if ``name`` is neither a known class
        nor a seen instance."""
        if out or (self._is_class(name) and name in self.ontology.entities):
            return out
        if not self._is_class(name):
            with self._lock:
                if self._backend.ask(Q.EVER_SEEN[suffix], {"x": instance_iri(name)}):
                    return out
        seen = {key_of(r[0]) for r in self._select(Q.KNOWN_SIGHTED)}
        classes = [e.key for e in self.ontology.entities.values() if e.kind.suffix == suffix]
        raise UnknownNameError(what, name, sorted(seen) + sorted(classes))

    def last_seen(self, instance_or_class: str) -> list[Sighting]:
        """Where an instance was last seen (one sighting), or for a class key (``mug.o``) each
        of its instances' latest sighting; newest first. Read from the current-state graph."""
        out = self._current(*self._place_binding(instance_or_class, "inst", "cls", "o", "object class"))
        return self._known(out, instance_or_class, "object instance or class", "o")

    def _window(self, start: datetime | None, end: datetime | None) -> dict:
        return {"start": time_literal(start or _EARLIEST, "start"), "end": time_literal(end or _LATEST, "end")}

    def history(self, instance: str, start: datetime | None = None, end: datetime | None = None) -> list[Sighting]:
        """Every sighting of one instance in [start, end), newest first."""
        out = self._seen("inst", {"inst": instance_iri(instance)}, start, end)
        return self._known(out, instance, "object instance", "o")

    def seen_in_room(self, room: str, start: datetime | None = None, end: datetime | None = None) -> list[Sighting]:
        """Sightings in a room instance (``kitchen_1``) or any room of a class (``kitchen.r``)
        in [start, end), newest first."""
        out = self._seen(*self._place_binding(room, "room", "rcls", "r", "room class"), start, end)
        return self._known(out, room, "room", "r")

    def seen_on(self, location: str, start: datetime | None = None, end: datetime | None = None) -> list[Sighting]:
        """Sightings on/in a location instance (``countertop_1``) or class (``countertop.l``)
        in [start, end), newest first."""
        out = self._seen(*self._place_binding(location, "loc", "lcls", "l", "location class"), start, end)
        return self._known(out, location, "location", "l")

    def on_now(self, location: str) -> list[Sighting]:
        """What is on/in a location instance (or any location of a class) now."""
        out = self._current(*self._place_binding(location, "loc", "lcls", "l", "location class"))
        return self._known(out, location, "location", "l")

    def in_room_now(self, room: str) -> list[Sighting]:
        """What is in a room instance (or any room of a class) now."""
        out = self._current(*self._place_binding(room, "room", "rcls", "r", "room class"))
        return self._known(out, room, "room", "r")

    def instance_classes(self) -> dict[str, str]:
        """What each seen instance is taken for, in one query: the class its observations name,
        voted by detection confidence (ties: the first name), so one sighting in which the
        detector took the bread for a laptop is outvoted by those that saw bread."""
        votes: dict[str, dict[str, float]] = {}
        for inst, cls, n in self._select(Q.CLASS_VOTES):
            votes.setdefault(key_of(inst), {})[key_of(cls)] = float(n.toPython())
        return {inst: max(sorted(v), key=v.__getitem__) for inst, v in votes.items()}

    def instances(self) -> list[Sighting]:
        """The current state of every instance seen (class, location, room, time), newest first."""
        return self._current(None, {})

    # ---- any SPARQL --------------------------------------------------------------------------
    def query(self, sparql: str, bindings: Mapping[str, object] | None = None, write: bool = False, *,
              max_rows: int | None = None, deadline: float | None = None) -> QueryResult:
        """Runs SELECT / ASK / CONSTRUCT / DESCRIBE (or, with ``write=True``, a SPARQL Update).

        ``bindings`` map variable names to rdflib terms (other values become literals).
        Malformed SPARQL raises :class:`UserError` with the parser's message and position; an
        update without ``write=True`` is refused. Nothing is written on error. ``max_rows`` /
        ``deadline`` (``time.monotonic()``) cut the rows read (``QueryResult.cut`` says so).
        On Oxigraph a read holds no lock: it reads a snapshot, and writers go on meanwhile.
        """
        import contextlib

        form = sparql_form(sparql)
        terms = {k: v if isinstance(v, (URIRef, Literal)) else Literal(v) for k, v in (bindings or {}).items()}
        reading = form in _QUERY_FORMS
        with (contextlib.nullcontext() if reading and self.kind == "oxigraph" else self._lock):
            if not reading:
                if not write:
                    refuse_unless_query(form)
                if terms:
                    raise UserError("bindings are not supported for updates")
                if self.kind != "oxigraph":
                    _parse_or_raise(sparql, update=True)
                try:
                    self._backend.update(sparql)
                except SyntaxError as exc:
                    raise UserError(_oxigraph_syntax("update", sparql, exc)) from None
                except OSError as exc:
                    raise UserError(f"update failed: {exc}") from None
                return QueryResult("UPDATE")
            self._check_open()
            if self.kind != "oxigraph":
                _parse_or_raise(sparql, update=False)
            try:
                result = self._backend.query(sparql, terms)
                return from_rdflib(result, form, max_rows, deadline)
            except SyntaxError as exc:
                raise UserError(_oxigraph_syntax("query", sparql, exc)) from None
            except UserError:
                raise
            except Exception as exc:  # evaluation errors of a user's query
                raise UserError(f"query failed: {type(exc).__name__}: {exc}") from None

    # ---- export / import ---------------------------------------------------------------------
    def export_tsv(self, path: str | Path, sessions: Iterable[int] | None = None,
                   sources: Iterable[str] | None = None) -> int:
        """Writes the chosen class-level facts as ``head<TAB>relation<TAB>tail`` lines (PyKEEN's
        layout); returns the number of lines."""
        from bt_robot.kb.io import write_tsv

        return write_tsv(path, self.general_facts(sessions, sources))

    def to_id_tensors(self, entity_to_id: Mapping[str, int], relation_to_id: Mapping[str, int],
                      sessions: Iterable[int] | None = None, sources: Iterable[str] | None = None):
        """The chosen facts as a ``torch.long`` tensor of shape (n, 3): (head, relation, tail) ids."""
        from bt_robot.kb.io import id_tensor

        return id_tensor(self.general_facts(sessions, sources), entity_to_id, relation_to_id)

    def import_file(self, path: str | Path, graph: str | int = "prior", source: str | None = None) -> int:
        """Imports TSV (facts; ``source`` defaults to "prior" for the prior graph, else
        "human-confirmed"), Turtle, N-Triples, N-Quads or TriG (triples into ``graph``: "prior",
        a session number or a graph IRI; TriG / N-Quads keep their own named graphs). Malformed
        input raises :class:`DataFileError` (file, line, what was expected). Returns the count."""
        from bt_robot.kb.io import import_into

        return import_into(self, Path(path), graph, source)


def _attributed(subject: URIRef, person: str, g: URIRef) -> list:
    """``subject`` attributed to ``person`` (a prov:Person labelled with the name), in graph ``g``."""
    p = person_iri(person)
    return [(subject, _ATTRIB, p, g), (p, RDF.type, _PERSON, g), (p, RDFS.label, Literal(person), g)]


def refuse_unless_query(form: str) -> None:
    """A UserError unless ``form`` (:func:`sparql_form`) is SELECT, ASK, CONSTRUCT or DESCRIBE:
    an update is refused as one (read-only unless asked to write), anything else as a typo."""
    if form in _QUERY_FORMS:
        return
    if not re.fullmatch(r"INSERT|DELETE|LOAD|CLEAR|CREATE|DROP|COPY|MOVE|ADD|WITH", form):
        from bt_robot.errors import closest

        hint = closest(form, _QUERY_FORMS)
        raise UserError(f"{form!r} is not a SPARQL query form" + (f" (did you mean {hint[0]}?)" if hint else "")
                        + ": expected SELECT, ASK, CONSTRUCT or DESCRIBE (or, with --write, an "
                        "update such as INSERT DATA)")
    raise UserError(f"this is a SPARQL Update ({form}); the knowledge base is read-only here "
                    "unless you ask to write (--write / write=True)")


def sparql_form(text: str) -> str:
    """The first keyword after the prologue: SELECT, ASK, CONSTRUCT, DESCRIBE, or an update verb."""
    body = re.sub(r"(^|\s)#[^\n]*", r"\1", text)
    prologue = re.compile(r"^\s*(PREFIX\s+[A-Za-z0-9_\-.]*:\s*<[^>]*>|BASE\s*<[^>]*>)", re.I)
    while True:
        stripped = prologue.sub("", body, count=1)
        if stripped == body:
            break
        body = stripped
    m = re.match(r"\s*([A-Za-z]+)", body)
    if not m:
        raise UserError("empty SPARQL text: expected SELECT, ASK, CONSTRUCT, DESCRIBE or an update")
    return m.group(1).upper()


def _parse_or_raise(text: str, update: bool) -> None:
    """Parses with rdflib's SPARQL parser; a parse error becomes a UserError with its position."""
    from pyparsing import ParseException

    from rdflib.plugins.sparql.parser import parseQuery, parseUpdate

    try:
        (parseUpdate if update else parseQuery)(text)
    except ParseException as exc:
        raise UserError(f"malformed SPARQL {'update' if update else 'query'} at line {exc.lineno}, "
                        f"column {exc.col}: {exc.msg}\n  {exc.line}\n  {' ' * (exc.col - 1)}^") from None


def _oxigraph_syntax(what: str, text: str, exc: SyntaxError) -> str:
    """Oxigraph's parser message ('error at 1:26: expected ...') with the line and a caret."""
    msg = str(exc)
    if len(msg) > 240:
        msg = msg[:240].rsplit(",", 1)[0] + ", ..."
    m = re.search(r"(\d+):(\d+)", msg)
    if not m:
        return f"malformed SPARQL {what}: {msg}"
    line, col = int(m.group(1)), int(m.group(2))
    lines = text.splitlines() or [""]
    src = lines[line - 1] if 0 < line <= len(lines) else ""
    return f"malformed SPARQL {what} at line {line}, column {col}: {msg}\n  {src}\n  {' ' * max(col - 1, 0)}^"
