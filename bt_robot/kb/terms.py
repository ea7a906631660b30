"""IRIs of the knowledge base: namespaces, named graphs, and key <-> IRI conversions."""

from __future__ import annotations

import hashlib
import re
from datetime import datetime

from rdflib import Literal, URIRef
from rdflib.namespace import XSD

from bt_robot.errors import UserError
from bt_robot.ontology import BT_NS, ENTITY_NS, INSTANCE_NS

SOSA = "http://www.w3.org/ns/sosa/"
PROV = "http://www.w3.org/ns/prov#"
GRAPH_NS = "https://w3id.org/bt-robot/graph/"

PRIOR_GRAPH = URIRef(GRAPH_NS + "prior")
CURRENT_GRAPH = URIRef(GRAPH_NS + "current")
META_GRAPH = URIRef(GRAPH_NS + "meta")
BELIEF_GRAPH = URIRef(GRAPH_NS + "belief")

PREFIXES = {"bt": BT_NS, "ent": ENTITY_NS, "inst": INSTANCE_NS, "sosa": SOSA, "prov": PROV, "g": GRAPH_NS,
            "xsd": str(XSD)}
ALL_PREFIXES = {**PREFIXES, "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
                "rdfs": "http://www.w3.org/2000/01/rdf-schema#"}

_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")


def bt(local: str) -> URIRef:
    """The IRI of a term of the ``bt:`` vocabulary."""
    return URIRef(BT_NS + local)


def session_graph(n: int) -> URIRef:
    """The named graph of learning session ``n`` (session 0 is the prior graph)."""
    return PRIOR_GRAPH if n == 0 else URIRef(f"{GRAPH_NS}session/{int(n)}")


def check_name(name: str, what: str) -> str:
    """``name`` itself, if it is usable in an IRI (letters, digits, '_', '.', '-'); else a UserError."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise UserError(f"{what} {name!r} is not a usable name: use letters, digits, '_', '.', '-' (e.g. 'mug_2')")
    return name


def entity_iri(key: str) -> URIRef:
    """The IRI of a class-level entity key (``mug.o``)."""
    return URIRef(ENTITY_NS + check_name(key, "entity key"))


def instance_iri(name: str) -> URIRef:
    """The IRI of an instance name (``mug_2``)."""
    return URIRef(INSTANCE_NS + check_name(name, "instance name"))


def relation_iri(name: str) -> URIRef:
    """The IRI of a relation name (``ObjInRoom``)."""
    return URIRef(BT_NS + check_name(name, "relation"))


def key_of(term: object) -> str:
    """The short key of an IRI in one of our namespaces (others are returned whole)."""
    text = str(term)
    for ns in (ENTITY_NS, INSTANCE_NS, BT_NS):
        if text.startswith(ns):
            return text[len(ns):]
    return text


def fact_iri(head: str, relation: str, tail: str, source: str) -> URIRef:
    """Deterministic: the same class fact from the same source is the same node."""
    digest = hashlib.sha1(f"{head}\t{relation}\t{tail}\t{source}".encode()).hexdigest()[:20]
    return URIRef(f"{INSTANCE_NS}fact/{digest}")


def belief_iri(head: str, relation: str, tail: str) -> URIRef:
    """The robot's belief in one class-level triple (one node per triple, in g:belief)."""
    digest = hashlib.sha1(f"{head}\t{relation}\t{tail}".encode()).hexdigest()[:20]
    return URIRef(f"{INSTANCE_NS}belief/{digest}")


def question_iri(question_id: str) -> URIRef:
    """The node of a question, by its id."""
    return URIRef(f"{INSTANCE_NS}question/{check_name(question_id, 'question id')}")


def person_iri(name: str) -> URIRef:
    """The node of a person, by name (characters an IRI cannot hold become '_')."""
    slug = re.sub(r"[^A-Za-z0-9_.\-]+", "_", name.strip()) or "_"
    return URIRef(f"{INSTANCE_NS}person/{slug}")


def sensor_iri(name: str) -> URIRef:
    """The node of a sensor (or a person reporting a sighting), by name."""
    slug = re.sub(r"[^A-Za-z0-9_.\-]+", "_", name.strip()) or "_"
    return URIRef(f"{INSTANCE_NS}sensor/{slug}")


def time_literal(t: datetime, what: str = "time") -> Literal:
    """An ``xsd:dateTime`` literal of a timezone-aware time (a naive one: a UserError naming ``what``)."""
    if not isinstance(t, datetime) or t.tzinfo is None or t.utcoffset() is None:
        raise UserError(f"{what} must be a timezone-aware datetime, got {t!r} (use datetime.now(timezone.utc))")
    return Literal(t.isoformat(), datatype=XSD.dateTime)


def to_datetime(term: object) -> datetime | None:
    """The datetime of a stored time literal (None for an unbound one)."""
    if term is None:
        return None
    value = term.toPython() if isinstance(term, Literal) else term
    if isinstance(value, datetime):
        return value
    return datetime.fromisoformat(str(value))
