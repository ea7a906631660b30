"""The fleet's shared graph on the SPARQL server: general facts people confirmed, per home.

In ``g:shared`` (``https://w3id.org/bt-robot/graph/shared``):

* one record per fact: ``?f a bt:Fact ; bt:head ; bt:relation ; bt:tail ; bt:source`` plus its
  plain triple, ``?f`` the KB's own fact IRI (a hash of the triple and the source), so every
  home writes the same record for the same fact: stored once, whichever home was first, even
  when two homes write it at the same instant (the same quads), and guarded by the remote
  writer's ``OPTIONAL``/``!BOUND`` insert (:mod:`bt_robot.kb.remote`);
* one contribution per (home, question): ``?c a bt:Contribution ; bt:contributes ?f ;
  bt:home "home_0" ; prov:wasAttributedTo ?person ; bt:questionId ; bt:session ;
  prov:generatedAtTime``, its IRI a hash of the three, so replaying it stores nothing twice;
* one node per home (``bt:Home``, its name and scene seed).

Nothing of a home's experience (observations, instances, where things are) is written here.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from rdflib import RDF, RDFS, Literal, URIRef

from bt_robot.kb.records import Fact
from bt_robot.kb.remote import Journal, RemoteWriter, SparqlHttp
from bt_robot.kb.terms import (
    BT_NS,
    GRAPH_NS,
    INSTANCE_NS,
    PROV,
    bt,
    entity_iri,
    fact_iri,
    key_of,
    person_iri,
    relation_iri,
    time_literal,
)

SHARED_GRAPH = URIRef(GRAPH_NS + "shared")
SHARED_SOURCES = ("human-confirmed", "human-corrected")
_ATTRIB = URIRef(PROV + "wasAttributedTo")
_GEN_TIME = URIRef(PROV + "generatedAtTime")
_PERSON = URIRef(PROV + "Person")


def is_general(relation: str) -> bool:
    """Whether a relation's facts are general, and so shared with the fleet: what a kettle is for,
    what a mug is made of. Where a home keeps things (a relation into a room or a location) is
    that home's own business, and stays in its KB."""
    from bt_robot.ontology import shared_ontology

    return not shared_ontology().relation(relation).is_place


@dataclass(frozen=True)
class PooledFact:
    """A general fact of the shared graph, and who contributed it (``home_1/ana``)."""

    head: str
    relation: str
    tail: str
    contributors: tuple[str, ...]

    @property
    def triple(self) -> tuple[str, str, str]:
        """(head, relation, tail)."""
        return (self.head, self.relation, self.tail)

    def to_json(self) -> dict:
        """The fact as one line of a pooled file (bt_robot.fleet.pool)."""
        return {"head": self.head, "relation": self.relation, "tail": self.tail, "contributors": list(self.contributors)}


def home_iri(home: str) -> URIRef:
    """The node of a home in the shared graph."""
    return URIRef(f"{INSTANCE_NS}home/{home}")


def contribution_iri(fact: URIRef, home: str, question_id: str | None) -> URIRef:
    """Deterministic: the same home's same answer about the same fact is the same node."""
    digest = hashlib.sha1(f"{fact}\t{home}\t{question_id or ''}".encode()).hexdigest()[:24]
    return URIRef(f"{INSTANCE_NS}contribution/{digest}")


def fact_quads(fact: Fact, home: str) -> list[tuple]:
    """The shared record of ``fact`` and ``home``'s contribution to it."""
    g = SHARED_GRAPH
    f = fact_iri(fact.head, fact.relation, fact.tail, fact.source)
    h, r, t = entity_iri(fact.head), relation_iri(fact.relation), entity_iri(fact.tail)
    quads = [(f, RDF.type, bt("Fact"), g), (f, bt("head"), h, g), (f, bt("relation"), r, g), (f, bt("tail"), t, g),
             (f, bt("source"), Literal(fact.source), g), (h, r, t, g)]
    c = contribution_iri(f, home, fact.question_id)
    quads += [(c, RDF.type, bt("Contribution"), g), (c, bt("contributes"), f, g), (c, bt("home"), Literal(home), g),
              (c, bt("session"), Literal(int(fact.session or 0)), g)]
    if fact.question_id is not None:
        quads.append((c, bt("questionId"), Literal(str(fact.question_id)), g))
    if fact.time is not None:
        quads.append((c, _GEN_TIME, time_literal(fact.time, "fact time"), g))
    if fact.person:
        p = person_iri(fact.person)
        quads += [(c, _ATTRIB, p, g), (p, RDF.type, _PERSON, g), (p, RDFS.label, Literal(fact.person), g)]
    return quads


class SharedGraph:
    """One home's writer to (and reader of) the fleet's shared graph on ``query_url``."""

    def __init__(self, query_url: str, home: str, journal: str | Path | None = None, timeout: float = 10.0) -> None:
        update_url = query_url[: -len("/query")] + "/update" if query_url.endswith("/query") else query_url
        self.home = home
        self.http = SparqlHttp(query_url, update_url, timeout)
        self.writer = RemoteWriter(self.http, Journal(journal) if journal is not None else None)

    def register(self, seed: int, scene: str) -> None:
        """The home's own node (its name, seed and scene file name)."""
        n = home_iri(self.home)
        g = SHARED_GRAPH
        self.writer.write((), [(n, RDF.type, bt("Home"), g), (n, RDFS.label, Literal(self.home), g),
                               (n, bt("seed"), Literal(int(seed)), g), (n, bt("scene"), Literal(scene), g)])

    def publish(self, facts: Iterable[Fact]) -> int:
        """Writes the general facts people confirmed or corrected, one guarded update per fact;
        returns how many were sent or journalled. Skipped: facts of other sources, and where this
        home keeps things (a relation into a room or a location, :func:`is_general`)."""
        n = 0
        for fact in facts:
            if fact.source not in SHARED_SOURCES or not is_general(fact.relation):
                continue
            self.writer.write((), fact_quads(fact, self.home))
            n += 1
        return n

    def flush(self, timeout: float = 60.0) -> None:
        """Waits until this home's journal is replayed (see :meth:`RemoteWriter.flush`)."""
        self.writer.flush(timeout)

    def pooled_facts(self, exclude_home: str | None = None) -> list[PooledFact]:
        """The shared facts (one row per triple, sorted), each with the homes and people that
        contributed it; with ``exclude_home``, only triples some other home contributed, and only
        the other homes' contributions."""
        where = "" if exclude_home is None else f'FILTER(?home != {Literal(exclude_home).n3()})'
        text = (f"PREFIX bt: <{BT_NS}> PREFIX prov: <{PROV}> SELECT ?h ?r ?t ?home ?who WHERE {{ GRAPH "
                f"{SHARED_GRAPH.n3()} {{ ?f a bt:Fact ; bt:head ?h ; bt:relation ?r ; bt:tail ?t . "
                f"?c bt:contributes ?f ; bt:home ?home . OPTIONAL {{ ?c prov:wasAttributedTo ?p . ?p <{RDFS.label}> ?who }} "
                f"{where} }} }}")
        by: dict[tuple[str, str, str], set[str]] = {}
        for row in self.http.select(text):
            who = f"{row['home']}/{row['who']}" if row.get("who") is not None else str(row["home"])
            by.setdefault((key_of(row["h"]), key_of(row["r"]), key_of(row["t"])), set()).add(who)
        return [PooledFact(*t, tuple(sorted(w))) for t, w in sorted(by.items())]

    def pooled(self, exclude_home: str | None = None) -> list[tuple[str, str, str]]:
        """Distinct shared triples (sorted), optionally only those some other home contributed."""
        return [p.triple for p in self.pooled_facts(exclude_home)]
