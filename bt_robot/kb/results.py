"""Results of :meth:`KnowledgeBase.query`, and their table / JSON / CSV forms."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field

from rdflib import BNode, Literal, URIRef

from bt_robot.kb.terms import key_of


@dataclass
class QueryResult:
    """``kind`` is SELECT, ASK, CONSTRUCT, DESCRIBE or UPDATE. SELECT: ``vars`` and ``rows``
    (rdflib terms, None when unbound); ASK: ``boolean``; CONSTRUCT / DESCRIBE: ``rows`` are
    (subject, predicate, object) triples."""

    kind: str
    vars: list[str] = field(default_factory=list)
    rows: list[tuple] = field(default_factory=list)
    boolean: bool | None = None
    cut: str | None = None  # why the rows stop short (a row cap or a deadline), None when whole

    def __len__(self) -> int:
        return len(self.rows)

    # ---- output ----------------------------------------------------------------------------
    def to_table(self) -> str:
        """Aligned columns, our IRIs shortened to keys (``mug.o``, ``mug_2``, ``ObjInRoom``)."""
        if self.kind == "ASK":
            return "yes" if self.boolean else "no"
        if self.kind == "UPDATE":
            return "update done"
        cells = [[_short(v) for v in row] for row in self.rows]
        widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(self.vars)]
        line = lambda vals: "  ".join(v.ljust(w) for v, w in zip(vals, widths)).rstrip()  # noqa: E731
        out = [line(self.vars), line(["-" * w for w in widths])] + [line(r) for r in cells]
        out.append(f"({len(self.rows)} row{'s' if len(self.rows) != 1 else ''})")
        if self.cut:
            out.append(f"(stopped: {self.cut})")
        return "\n".join(out)

    def to_json(self) -> str:
        """SPARQL 1.1 Query Results JSON (graph results use subject/predicate/object)."""
        if self.kind == "ASK":
            return json.dumps({"head": {}, "boolean": bool(self.boolean)})
        if self.kind == "UPDATE":
            return json.dumps({"update": "done"})
        bindings = [{v: _json_term(t) for v, t in zip(self.vars, row) if t is not None} for row in self.rows]
        return json.dumps({"head": {"vars": self.vars}, "results": {"bindings": bindings}}, indent=1)

    def to_csv(self) -> str:
        """The result as CSV: a header of the variables, then one line a row (ASK: ``boolean``
        and its value; an update: nothing)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        if self.kind == "ASK":
            writer.writerow(["boolean"])
            writer.writerow(["true" if self.boolean else "false"])
        elif self.kind != "UPDATE":
            writer.writerow(self.vars)
            writer.writerows([["" if t is None else str(t) for t in row] for row in self.rows])
        return buf.getvalue()

    def format(self, fmt: str) -> str:
        """The result as ``fmt``: "table", "json" or "csv"."""
        return {"table": self.to_table, "json": self.to_json, "csv": self.to_csv}[fmt]()


_SHORT = (("http://www.w3.org/1999/02/22-rdf-syntax-ns#", "rdf:"), ("http://www.w3.org/2000/01/rdf-schema#", "rdfs:"),
          ("http://www.w3.org/2001/XMLSchema#", "xsd:"), ("http://www.w3.org/ns/sosa/", "sosa:"),
          ("http://www.w3.org/ns/prov#", "prov:"), ("https://w3id.org/bt-robot/graph/", "graph:"))


def _short(term: object) -> str:
    if term is None:
        return ""
    if isinstance(term, URIRef):
        for ns, prefix in _SHORT:
            if term.startswith(ns):
                return prefix + term[len(ns):]
        return key_of(term)
    if isinstance(term, BNode):
        return f"_:{term}"
    return str(term)


def _json_term(term: object) -> dict:
    if isinstance(term, URIRef):
        return {"type": "uri", "value": str(term)}
    if isinstance(term, BNode):
        return {"type": "bnode", "value": str(term)}
    if isinstance(term, Literal):
        out = {"type": "literal", "value": str(term)}
        if term.language:
            out["xml:lang"] = term.language
        elif term.datatype:
            out["datatype"] = str(term.datatype)
        return out
    return {"type": "literal", "value": str(term)}


def take(rows, max_rows: int | None = None, deadline: float | None = None) -> tuple[list[tuple], str | None]:
    """At most ``max_rows`` rows of an iterator, read until ``deadline`` (time.monotonic());
    returns them and why it stopped short (None: all were read)."""
    import time

    out: list[tuple] = []
    it = iter(rows)
    try:
        for row in it:
            if max_rows is not None and len(out) >= max_rows:
                return out, (f"more than {max_rows:,} rows; the first {max_rows:,} are shown "
                             "(add LIMIT / OFFSET, or raise the cap: bt-robot sparql --max-rows N)")
            if deadline is not None and time.monotonic() > deadline:
                return out, f"the time limit ran out after {len(out):,} rows (add a LIMIT, or bt-robot sparql --timeout S)"
            out.append(tuple(row))
        return out, None
    finally:
        # an unfinished iterator is closed here, in the thread that made it (pyoxigraph's
        # solutions may not be dropped by another thread)
        for gen in (it, getattr(rows, "_genbindings", None)):
            if gen is not None and hasattr(gen, "close"):
                gen.close()


def from_rdflib(result, kind: str, max_rows: int | None = None, deadline: float | None = None) -> QueryResult:
    """Copies an rdflib ``Result`` into a :class:`QueryResult` (at most ``max_rows`` rows, read
    until ``deadline``; :attr:`QueryResult.cut` says when it stopped short)."""
    if kind == "ASK":
        return QueryResult("ASK", boolean=bool(result.askAnswer))
    if kind in ("CONSTRUCT", "DESCRIBE"):
        graph = result.graph if getattr(result, "graph", None) is not None else result
        rows, cut = take(graph, max_rows, deadline)
        return QueryResult(kind, ["subject", "predicate", "object"], rows, cut=cut)
    names = [str(v) for v in (result.vars or [])]
    rows, cut = take(result, max_rows, deadline)
    return QueryResult("SELECT", names, rows, cut=cut)
