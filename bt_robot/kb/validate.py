"""Checks of what a caller asks the knowledge base to store or read, against the ontology:
keys of the right kind, known relations and sources, sessions in range. Each raises a
:class:`UserError` (or :class:`UnknownNameError` with the names it knows) naming what is wrong;
none reads the store."""

from __future__ import annotations

from collections.abc import Iterable

from rdflib import URIRef

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.kb.records import SOURCES, Fact
from bt_robot.kb.terms import entity_iri, relation_iri
from bt_robot.ontology import Ontology


def check_kind(ontology: Ontology, key: str, suffix: str, what: str) -> URIRef:
    """The IRI of class key ``key``, which must be of the kind with ``suffix`` (``o``, ``l``, ``r``)."""
    kind = ontology.kind_of(key)
    if kind.suffix != suffix:
        expected = ontology.kinds[suffix]
        raise UserError(f"{what} {key!r} is a {kind.label}, expected a {expected.label} key (<name>.{suffix})")
    return entity_iri(key)


def check_fact(ontology: Ontology, fact: Fact) -> tuple[URIRef, URIRef, URIRef, str]:
    """A fact's head, relation and tail IRIs and its relation's name, once its relation, source,
    head and tail kinds and confidence are checked."""
    rel = ontology.relation(fact.relation)
    if fact.source not in SOURCES:
        raise UnknownNameError("fact source", fact.source, SOURCES)
    h = check_kind(ontology, fact.head, rel.domain.suffix, f"head of {rel.name}")
    t = check_kind(ontology, fact.tail, rel.range.suffix, f"tail of {rel.name}")
    if fact.confidence is not None and not 0.0 <= fact.confidence <= 1.0:
        raise UserError(f"fact confidence must be in [0, 1], got {fact.confidence}")
    return h, relation_iri(rel.name), t, rel.name


def session_of(session: int | None, current: int, source: str = "") -> int:
    """The learning session a record goes to: its own ``session``, or when None the ``current``
    one (0, the prior, for a fact of source "prior")."""
    if session is None:
        return 0 if source == "prior" else current
    if not isinstance(session, int) or session < 0:
        raise UserError(f"session must be an integer >= 0, got {session!r}")
    return session


def check_sources(sources: Iterable[str] | None) -> set[str] | None:
    """The set of fact sources asked for (one name or several; None: all), each a known source."""
    if sources is None:
        return None
    srcs = {sources} if isinstance(sources, str) else set(sources)
    for s in srcs:
        if s not in SOURCES:
            raise UnknownNameError("fact source", s, SOURCES)
    return srcs


__all__ = ["check_fact", "check_kind", "check_sources", "session_of"]
