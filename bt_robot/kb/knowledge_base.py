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

import contextlib
import threading
from collections.abc import Iterable, Mapping
from datetime import datetime, timedelta, timezone
from pathlib import Path

from rdflib import Dataset, Literal, URIRef

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb import queries as Q
from bt_robot.kb.quads import (
    RETRACTABLE_SOURCES,
    ObservationQuads,
    Quad,
    answer_fact_quads,
    belief_replacement,
    days_between,
    fact_quads,
    hour_key,
    hours_between,
    observation_quads,
    qa_quads,
    reinstatement,
    retraction,
)
from bt_robot.kb.queries import render_update, with_delete_data
from bt_robot.kb.records import HELD_SOURCES, QA, BeliefRow, Fact, Observation, QuestionKind, Sighting, Triple
from bt_robot.kb.results import QueryResult, from_rdflib
from bt_robot.kb.sparql import QUERY_FORMS, oxigraph_syntax, parse_or_raise, refuse_unless_query, sparql_form
from bt_robot.kb.store import Backend, RemoteBackend, open_backend
from bt_robot.kb.terms import (
    ALL_PREFIXES,
    CURRENT_GRAPH,
    META_GRAPH,
    bt,
    entity_iri,
    fact_iri,
    instance_iri,
    key_of,
    relation_iri,
    time_literal,
    to_datetime,
)
from bt_robot.kb.validate import check_fact, check_kind, check_sources
from bt_robot.ontology import Ontology, default_ontology

_EARLIEST = datetime(1900, 1, 1, tzinfo=timezone.utc)
_LATEST = datetime(9000, 1, 1, tzinfo=timezone.utc)
BUCKET_WINDOW = timedelta(hours=48)
"""Time windows up to this long on one room / location instance read hour buckets."""
DAY_BUCKET_WINDOW = timedelta(days=400)
"""Longer windows up to this long read day buckets; longer ones scan the place's observations."""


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
        # every fact row, read once until the next write (a store on disk or in memory, which only
        # this KB writes: its directory is locked; an endpoint's other writers are not seen)
        self._generation = 0  # writes begun so far
        self._rows_cache: tuple[int, list[tuple[str, str, str, str, int]]] | None = None
        self._cache_rows = backend.kind in ("oxigraph", "memory")
        backend.bind_prefixes(ALL_PREFIXES)
        rows = list(self._select(Q.CURRENT_SESSION))
        try:
            self._session = int(rows[0][0].toPython()) if rows else 0
        except ValueError:  # an endpoint that is not a bt-robot KB (or answers every query alike)
            raise UserError(f"{location}: the current session reads {str(rows[0][0])[:80]!r}, not a whole "
                            "number: is this a bt-robot knowledge base?") from None

    # ---- opening -----------------------------------------------------------------------------
    @classmethod
    def open(cls, location: str | Path, ontology: Ontology | None = None, *, create: bool = True,
             update_url: str | None = None, read_only: bool = False, timeout: float | None = None) -> "KnowledgeBase":
        """Opens (or creates) a KB.

        ``location``: a directory (Oxigraph on disk, exclusively locked; a second opener gets a
        :class:`UserError` naming the directory and the owner), ``":memory:"`` (rdflib's memory
        store), or an ``http(s)://`` SPARQL 1.1 query URL (``update_url`` defaults to the same
        URL with ``/query`` replaced by ``/update``). ``read_only`` (a directory): Oxigraph's
        read-only open; the store must exist, nothing is written, no RocksDB log is rotated.
        ``timeout`` (an endpoint): seconds each request may wait, from the first one on.
        """
        backend = open_backend(location, create and not read_only, update_url, read_only=read_only, timeout=timeout)
        try:
            return cls(backend, ontology or default_ontology(), str(location))
        except BaseException:  # whatever stops the KB being built (an interrupt too): the store's lock is let go, re-raised
            backend.close()
            raise

    @property
    def kind(self) -> str:
        """'oxigraph', 'memory' or 'remote'."""
        return self._backend.kind

    @property
    def dataset(self) -> Dataset:
        """The underlying rdflib ``Dataset`` (read it under :meth:`locked` from other threads)."""
        return self._backend.dataset

    def set_query_timeout(self, seconds: float) -> None:
        """Seconds a query to a remote endpoint may take (a store on disk or in memory has no such limit)."""
        if isinstance(self._backend, RemoteBackend):
            self._backend.timeout = self._backend.writer.http.timeout = seconds

    @property
    def store_directory(self) -> Path | None:
        """The Oxigraph store's directory (for a read-only open in another process), or None for
        a KB in memory or at an endpoint."""
        return self._backend.store_directory

    def snapshot(self, target: str | Path) -> Path:
        """A consistent read-only copy of the store at ``target`` (which must not exist): a
        RocksDB checkpoint, hard links on the same file system; for a query run in another
        process while this one goes on writing. Only for a KB on disk."""
        return self._backend.snapshot(Path(target))

    def release_for_exit(self) -> None:
        """Gives up the KB directory's lock at once, for a process about to end without closing
        (``os._exit`` after a time limit): the next opener finds no stale owner."""
        self._backend.release_lock()

    def locked(self) -> threading.RLock:
        """The KB's lock: hold it (``with kb.locked():``) to read :attr:`dataset` from another thread."""
        return self._lock

    def close(self) -> None:
        """Closes the store (and releases a directory's lock); a second close does nothing."""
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

    def _begin_write(self) -> None:
        """Before every write to the store (under the lock): the KB is open, and the fact rows
        read so far may change (:meth:`_fact_rows` reads them again)."""
        self._check_open()
        self._generation += 1

    def _select(self, text: str, **bindings: object) -> list:
        with self._lock:
            self._check_open()
            return self._backend.select(text, {k: v for k, v in bindings.items() if v is not None})

    def _write(self, deletes: list, inserts: list) -> None:
        with self._lock:
            self._begin_write()
            self._backend.write(deletes, inserts)

    def insert_quads(self, quads: Iterable[Quad]) -> int:
        """Adds RDF quads as they are, unchecked, in one write (an imported file's triples);
        returns how many were given."""
        quads = list(quads)
        if quads:
            with self._lock:
                self._begin_write()
                self._backend.bulk_insert(quads)
        return len(quads)

    def load_nquads(self, data: bytes) -> None:
        """Adds the quads of an N-Quads text as they are, unchecked, in one write (a store on disk)."""
        from bt_robot.kb.store import OxigraphBackend

        if not isinstance(self._backend, OxigraphBackend):
            raise UserError(f"knowledge base {self.location}: N-Quads are loaded into a store on disk only")
        with self._lock:
            self._begin_write()
            self._backend.load_nquads(data)

    def dump_nquads(self) -> bytes | None:
        """Every quad of the KB as N-Quads; None for a KB not on disk or holding a blank node."""
        from bt_robot.kb.store import OxigraphBackend

        if not isinstance(self._backend, OxigraphBackend):
            return None
        with self._lock:
            self._check_open()
            return None if self._backend.has_blank_nodes() else self._backend.dump_nquads()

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

    # ---- validation (bt_robot.kb.validate) ---------------------------------------------------
    def check_fact(self, fact: Fact) -> None:
        """Raises :class:`UserError` if ``fact`` cannot be stored (unknown relation or source,
        head or tail of the wrong kind, confidence outside [0, 1]); writes nothing."""
        check_fact(self.ontology, fact)

    def _check_kind(self, key: str, suffix: str, what: str) -> URIRef:
        return check_kind(self.ontology, key, suffix, what)

    # ---- experience writes (quads: bt_robot.kb.quads) ----------------------------------------
    def _observation_quads(self, obs: Observation) -> ObservationQuads:
        return observation_quads(obs, self.ontology, self._session)

    def record_observation(self, obs: Observation) -> str:
        """Stores one observation and makes it the instance's current state (unless a newer one
        is already there), in one atomic write. Returns the observation's IRI."""
        iri, history, current, inst, t = self._observation_quads(obs)
        with self._lock:
            rows = self._select(Q.CURRENT_TIME, inst=inst)
            now = to_datetime(rows[0][0]) if rows else None
            if now is not None and now > obs.time:
                self._write([], history)
            else:
                self._write([(inst, None, CURRENT_GRAPH)], history + current)
        return str(iri)

    def record_observations(self, observations: Iterable[Observation]) -> list[str]:
        """Bulk form of :meth:`record_observation` (one write for the history, one for the
        current state of the instances concerned)."""
        latest: dict[URIRef, tuple[datetime, list[Quad]]] = {}
        history_all: list[Quad] = []
        iris: list[str] = []
        for obs in observations:
            iri, history, current, inst, _ = self._observation_quads(obs)
            history_all += history
            iris.append(str(iri))
            if inst not in latest or latest[inst][0] <= obs.time:
                latest[inst] = (obs.time, current)
        with self._lock:
            self._begin_write()
            self._backend.bulk_insert(history_all)
            now = {inst: to_datetime(t) for t, inst in self._select(Q.CURRENT_TIME)}
            deletes: list[tuple] = []
            inserts: list[Quad] = []
            for inst, (time, current) in latest.items():
                stored = now.get(inst)
                if stored is not None and stored > time:
                    continue
                deletes.append((inst, None, CURRENT_GRAPH))
                inserts += current
            if deletes:
                self._write(deletes, inserts)
        return iris

    # ---- general writes ----------------------------------------------------------------------
    def _fact_quads(self, fact: Fact) -> tuple[URIRef, list[Quad]]:
        return fact_quads(fact, self.ontology, self._session)

    def _exists(self, f: URIRef) -> bool:
        with self._lock:
            return self._backend.fact_exists(f)

    def add_fact(self, fact: Fact) -> bool:
        """Stores one class-level fact in one atomic write (returns after it is durable).
        False when the same fact from the same source is already stored (nothing is written)."""
        f, quads = self._fact_quads(fact)
        with self._lock:
            self._begin_write()
            return self._backend.add_fact_record(f, quads)  # the remote one: one guarded update

    def _qa_quads(self, qa: QA) -> tuple[URIRef, URIRef, list[Quad]]:
        return qa_quads(qa, self._session)

    def _held(self, fact: Fact) -> URIRef | None:
        """The stored fact node that already holds ``fact``'s triple (prior knowledge or a person's
        earlier answer, whatever its source), or None."""
        rel = self.ontology.relation(fact.relation).name
        for src in HELD_SOURCES:
            f = fact_iri(fact.head, rel, fact.tail, src)
            if self._exists(f):
                return f
        return None

    def _produced(self, q: URIRef, g: URIRef, fact: Fact | None, quads: list[Quad], deletes: list[str]) -> bool:
        """Appends to ``quads`` the link from question ``q`` to the fact it gave
        (:func:`~bt_robot.kb.quads.answer_fact_quads`), or, when the same source's record of it
        was retracted, what holds that record again (:func:`~bt_robot.kb.quads.reinstatement`:
        its DELETE DATA line to ``deletes``). True when the fact is new (or held again)."""
        if fact is None:
            return False
        check_fact(self.ontology, fact)
        held = self._held(fact)
        if held is None:
            rel = self.ontology.relation(fact.relation).name
            kept = self._backend.retracted_graph(fact_iri(fact.head, rel, fact.tail, fact.source))
            if kept is not None:
                d, extra = reinstatement(fact.triple, rel, fact.source, kept, q, g)
                deletes.append(d)
                quads += extra
                return True
        quads += answer_fact_quads(q, g, fact, held, self.ontology, self._session)
        return held is None

    def record_answer(self, qa: QA, fact: Fact | None = None, *,
                      retract: Iterable[Triple] = (), beliefs: Iterable[BeliefRow] = (),
                      reliabilities: Iterable[tuple[str, float, float, int]] = (),
                      more: Iterable[Fact] = ()) -> bool:
        """Stores an answered question and the fact it produced (if any; ``more``: the further
        facts an answer listing several produced, each linked alike) in ONE atomic write,
        with what the answer changed in the robot's beliefs: held person-given triples to ``retract`` (their records kept as
        ``bt:RetractedFact``, retracted by this question), the belief graph's rows of ``beliefs``
        (replaced) and each person's estimated ``reliabilities`` (name, sensitivity,
        specificity, answers). Returns True when ``fact`` was new."""
        q, g, quads = self._qa_quads(qa)
        with self._lock:
            deletes: list[str] = []
            new = self._produced(q, g, fact, quads, deletes)
            for f in more:
                self._produced(q, g, f, quads, deletes)
            for triple in retract:
                d, extra = self._retraction(triple, q)
                deletes += d
                quads += extra
            patterns, belief = belief_replacement(beliefs, reliabilities, self.ontology, self._session)
            quads += belief
            if not deletes and not patterns:
                self._write([], quads)
                return new
            text = with_delete_data(deletes, render_update(patterns, quads))
            self._begin_write()
            self._backend.update(text)
        return new

    def _retraction(self, triple: Triple, q: URIRef) -> tuple[list[str], list[Quad]]:
        """The DELETE DATA lines and the quads that retract a triple's person-given (and predicted)
        records (:func:`~bt_robot.kb.quads.retraction`), each where it is stored. Prior knowledge
        is never retracted."""
        h, r, t = triple
        rel = self.ontology.relation(r).name
        deletes: list[str] = []
        quads: list[Quad] = []
        for src in RETRACTABLE_SOURCES:
            for graph, _ in self._select(Q.FACT_GRAPH, f=fact_iri(h, rel, t, src)):
                d, extra = retraction(triple, rel, src, graph, q)
                deletes.append(d)
                quads += extra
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
            new = self._produced(q, g, fact, quads, deletes)
            text = with_delete_data(deletes, render_update((), quads))
            self._begin_write()
            self._backend.update(text)
        return retracted, new

    def add_prior(self, triples: Iterable[Triple], source: str = "prior") -> int:
        """Bulk-adds class-level triples (the household graph) to the prior graph (session 0)
        in one write; returns how many were new."""
        return self.add_facts(Fact(h, r, t, source, session=0) for h, r, t in triples)

    def add_facts(self, facts: Iterable[Fact]) -> int:
        """Bulk-adds class-level facts in one write, each in its own session's graph, skipping
        those stored already from the same source; returns how many were new."""
        with self._lock:
            have = {(h, r, t, s) for h, r, t, s, _ in self._fact_rows()}
            quads, added = [], 0
            for fact in facts:
                key = (fact.head, self.ontology.relation(fact.relation).name, fact.tail, fact.source)
                if key in have:
                    continue
                have.add(key)
                quads += self._fact_quads(fact)[1]
                added += 1
            if quads:
                self._begin_write()
                self._backend.bulk_insert(quads)
        return added

    # ---- general reads -----------------------------------------------------------------------
    def _fact_rows(self, **bindings: object) -> list[tuple[str, str, str, str, int]]:
        """The fact rows (bound: those matching); every row, unbound, is read once until the next
        write on a store only this KB writes (four readers at a run's start-up, no write between)."""
        if bindings or not self._cache_rows:
            return self._read_fact_rows(**bindings)
        with self._lock:
            cached = self._rows_cache
            if cached is None or cached[0] != self._generation:
                cached = self._rows_cache = (self._generation, self._read_fact_rows())
            return list(cached[1])

    def _read_fact_rows(self, **bindings: object) -> list[tuple[str, str, str, str, int]]:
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
        return check_sources(sources)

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

    def known_tails_of(self, head: str, relations: Iterable[str]) -> dict[str, set[str]]:
        """:meth:`known_tails` of ``(head, r, ?)`` for each relation ``r`` of ``relations`` (all
        sources), from one look-up of every triple with ``head`` as subject (a class asked about
        reads its tails of every relation its kind has: one index look-up instead of one each)."""
        wanted = {relation_iri(self.ontology.relation(r).name): r for r in relations}
        out: dict[str, set[str]] = {r: set() for r in wanted.values()}
        for _, r, t in self._select(Q.TAILS, h=entity_iri(head)):
            name = wanted.get(r)
            if name is not None:
                out[name].add(key_of(t))
        return out

    def _counts(self) -> list[tuple[int, str, int]]:
        return [(int(s.toPython()), str(src), int(n.toPython())) for s, src, n in self._select(Q.FACT_COUNTS)]

    def count_facts(self, session: int | None = None, source: str | None = None) -> int:
        """Number of stored facts (fact records: one per triple and source) in a session / of a source."""
        if source is not None:
            self._check_sources([source])
        return sum(n for s, src, n in self._counts()
                   if (session is None or s == session) and (source is None or src == source))

    def facts_per_session(self) -> dict[int, int]:
        """Number of stored fact records by session, sessions in order."""
        out: dict[int, int] = {}
        for s, _, n in self._counts():
            out[s] = out.get(s, 0) + n
        return dict(sorted(out.items()))

    def facts_per_source(self) -> dict[str, int]:
        """Number of stored fact records by source, sources in order."""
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
        # the facts the answers link, each read by its node (an index look-up) rather than every
        # fact of the KB read to find them (15-31 of 816 records in the seeded run: 11 ms against
        # 95-121, docs/results/speed/s13/small_parts.txt); keyed, as a read of every fact keyed
        # them, by the node their fields name
        facts = {}
        for node in dict.fromkeys(row[13] for row in rows if row[13] is not None):
            for f in self._facts(f=node):
                facts[str(fact_iri(f.head, f.relation, f.tail, f.source))] = f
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
            asked_at = to_datetime(asked)
            if asked_at is None:  # Q.ANSWERS requires bt:askedAt: a store that lacks it is damaged
                raise UserError(f"question {qid} has no bt:askedAt (bt-robot check reports what else is wrong)")
            out.append(QA(str(qid), str(text), QuestionKind.of_record(str(kind), str(qid)), asked_at, opt(answer), to_datetime(answered),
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
        form = sparql_form(sparql)
        terms = {k: v if isinstance(v, (URIRef, Literal)) else Literal(v) for k, v in (bindings or {}).items()}
        reading = form in QUERY_FORMS
        with (contextlib.nullcontext() if reading and self.kind == "oxigraph" else self._lock):
            if not reading:
                if not write:
                    refuse_unless_query(form)
                if terms:
                    raise UserError("bindings are not supported for updates")
                if self.kind != "oxigraph":
                    parse_or_raise(sparql, update=True)
                try:
                    self._begin_write()
                    self._backend.update(sparql)
                except SyntaxError as exc:
                    raise UserError(oxigraph_syntax("update", sparql, exc)) from None
                except OSError as exc:
                    raise UserError(f"update failed: {exc}") from None
                return QueryResult("UPDATE")
            self._check_open()
            if self.kind != "oxigraph":
                parse_or_raise(sparql, update=False)
            try:
                result = self._backend.query(sparql, terms)
                return from_rdflib(result, form, max_rows, deadline)
            except SyntaxError as exc:
                raise UserError(oxigraph_syntax("query", sparql, exc)) from None
            except UserError:
                raise
            except Exception as exc:  # a user's query failing to evaluate: pyoxigraph and rdflib's algebra document
                # no error types (OSError, ValueError, TypeError, KeyError seen); each becomes a one-line UserError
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



__all__ = ["BUCKET_WINDOW", "DAY_BUCKET_WINDOW", "KnowledgeBase", "days_between", "hour_key", "hours_between",
           "refuse_unless_query", "sparql_form"]
