"""Export and import: TSV triples (PyKEEN's layout), id tensors, Turtle / N-Triples / TriG."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from rdflib import URIRef

from bt_robot.errors import DataFileError, UnknownNameError, UserError
from bt_robot.kb.records import SOURCES, Triple
from bt_robot.kb.store import from_ox
from bt_robot.kb.terms import session_graph
from bt_robot.tsv import read_tsv, write_tsv  # the one TSV reader and writer (re-exported here)

if TYPE_CHECKING:
    from bt_robot.kb.knowledge_base import KnowledgeBase

RDF_FORMATS = {".ttl": "TURTLE", ".turtle": "TURTLE", ".nt": "N_TRIPLES", ".nq": "N_QUADS", ".trig": "TRIG"}
TSV_SUFFIXES = (".tsv", ".txt")


__all__ = ["RDF_FORMATS", "TSV_SUFFIXES", "id_tensor", "read_tsv", "write_tsv"]


def id_tensor(triples: Sequence[Triple], entity_to_id: Mapping[str, int], relation_to_id: Mapping[str, int]):
    """``triples`` as a ``torch.long`` tensor of shape (n, 3) of (head, relation, tail) ids; an
    :class:`UnknownNameError` for a name the tables lack."""
    import torch

    rows = []
    for h, r, t in triples:
        for name, table, kind in ((h, entity_to_id, "entity"), (r, relation_to_id, "relation"), (t, entity_to_id, "entity")):
            if name not in table:
                raise UnknownNameError(kind, name, table, where="to_id_tensors")
        rows.append((entity_to_id[h], relation_to_id[r], entity_to_id[t]))
    return torch.tensor(rows, dtype=torch.long).reshape(-1, 3)


def _target_graph(graph: str | int) -> URIRef:
    if isinstance(graph, int):
        return session_graph(graph)
    if graph == "prior":
        return session_graph(0)
    if isinstance(graph, str) and graph.startswith(("http://", "https://", "urn:")):
        return URIRef(graph)
    raise UserError(f"graph must be 'prior', a session number or a graph IRI, got {graph!r}")


def import_into(kb: "KnowledgeBase", path: Path, graph: str | int, source: str | None) -> int:
    suffix = path.suffix.lower()
    if not path.exists():
        raise UserError(f"{path}: no such file")
    if suffix in TSV_SUFFIXES:
        return _import_tsv(kb, path, graph, source)
    if suffix not in RDF_FORMATS:
        raise UserError(f"{path}: unknown file type {suffix!r}; expected one of "
                        f"{', '.join(TSV_SUFFIXES + tuple(RDF_FORMATS))}")
    return _import_rdf(kb, path, _target_graph(graph), RDF_FORMATS[suffix])


def _import_tsv(kb: "KnowledgeBase", path: Path, graph: str | int, source: str | None) -> int:
    from bt_robot.kb.records import Fact

    session = 0 if graph == "prior" else graph
    if not isinstance(session, int):
        raise UserError(f"TSV facts go to 'prior' or a session number, got graph {graph!r}")
    source = source or ("prior" if session == 0 else "human-confirmed")
    if source not in SOURCES:
        raise UnknownNameError("fact source", source, SOURCES)
    rows = read_tsv(path)
    for n, (h, r, t) in rows:  # validate everything first: nothing is written from a bad file
        try:
            kb.check_fact(Fact(h, r, t, source, session=session))
        except UserError as exc:
            raise DataFileError(path, n, str(exc)) from None
    if session == 0:
        return kb.add_prior([tr for _, tr in rows], source=source)
    return sum(kb.add_fact(Fact(h, r, t, source, session=session)) for _, (h, r, t) in rows)


def _import_rdf(kb: "KnowledgeBase", path: Path, target: URIRef, fmt: str) -> int:
    import pyoxigraph as ox

    quads = []
    try:
        for q in ox.parse(path=str(path), format=getattr(ox.RdfFormat, fmt)):
            g = from_ox(getattr(q, "graph_name", None))
            quads.append((from_ox(q.subject), from_ox(q.predicate), from_ox(q.object), g or target))
    except SyntaxError as exc:
        line = getattr(exc, "lineno", None)
        raise DataFileError(path, line, f"malformed {fmt.replace('_', '-').title()}: {exc}") from None
    return kb.insert_quads(quads)
