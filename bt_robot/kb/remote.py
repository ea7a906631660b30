"""Writes to a shared SPARQL 1.1 endpoint that cannot race, and survive the endpoint going away.

Several robots write to one server (``oxigraph serve``). Three things make that safe:

* **One update per write.** A fact record, the answer that produced it and its provenance go in
  as ONE SPARQL Update request (the SPARQL 1.1 protocol treats a request atomically). Each fact
  record is inserted by ``INSERT { ... } WHERE { OPTIONAL { GRAPH ?x { <f> a bt:Fact } }
  FILTER(!BOUND(?x)) }``: stored unless a record of the same fact node (the same triple from the
  same source: the IRI is a hash of both) is already there; the answer then gets ``bt:affirmed``
  instead of ``bt:produced``. No ``FILTER NOT EXISTS``: Oxigraph's issue #885 reports it slow.
* **A claim, and a repair when two writers raced.** Oxigraph 0.5 runs an update on a RocksDB
  snapshot and commits its write batch with no conflict check (``storage/rocksdb_wrapper.rs``:
  ``start_readable_transaction`` / ``commit``), so two updates sent at the same instant can both
  find the fact absent and both insert it. The guarded insert therefore also stores a claim
  (``g:claims``: the record's canonical N-Quads text, hashed into the claim's IRI). After each
  write the writer reads the claims of its facts; when a fact has more than one, every writer
  that sees it computes the same repair (keep the record whose text sorts first, turn the
  others' ``bt:produced`` into ``bt:affirmed``, drop their records and claims) and sends it as
  one update. Every repair of the same claims is the same update, so racing repairs converge.
* **A journal while the server is away.** An update the server did not take (refused
  connection, time-out, 5xx) is appended to a local journal file and fsynced before the write
  returns (one JSON line per update). Later writes queue behind it; each write first tries to
  replay the journal (at most once per ``retry_s``), and :meth:`RemoteWriter.flush` waits for it.
  Every journalled update is idempotent (the guarded inserts, ``INSERT DATA``, and the
  current-state ``DELETE``/``INSERT`` pairs replayed in order), so replaying an entry the server
  had in fact stored (its answer lost with the connection), or replaying twice after a crash,
  stores nothing twice.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import threading
import time
import urllib.error
import urllib.parse
import urllib.request
import uuid
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from rdflib import RDF, Literal, URIRef

from bt_robot.errors import UserError
from bt_robot.kb.queries import HEADER
from bt_robot.kb.terms import GRAPH_NS, INSTANCE_NS, bt

CLAIMS_GRAPH = URIRef(GRAPH_NS + "claims")
"""Where guarded fact inserts leave their claim (``bt:claimOf`` the fact, ``bt:record`` its text)."""

_FACT = bt("Fact")
_PRODUCED = bt("produced")
_AFFIRMED = bt("affirmed")
_HEAD, _RELATION, _TAIL = bt("head"), bt("relation"), bt("tail")
_CLAIM_OF, _RECORD = bt("claimOf"), bt("record")


RESPONSE_BYTES = 64 << 20
"""The longest answer read from an endpoint (64 MiB): past it the answer is refused, read no further."""


def read_response(resp, url: str, max_bytes: int = RESPONSE_BYTES) -> bytes:
    """The body of the HTTP answer ``resp`` from ``url``; a one-line :class:`UserError` when it is
    longer than ``max_bytes`` (read one byte past the cap, so an answer that never ends is refused)."""
    raw = resp.read(max_bytes + 1)
    if len(raw) > max_bytes:
        raise UserError(f"SPARQL endpoint {url}: the answer is longer than {max_bytes:,} bytes, at most that "
                        "many are read: ask for fewer rows (LIMIT) or a smaller result")
    return raw


class EndpointDown(OSError):
    """The endpoint did not take a request (no connection, time-out, or a 5xx answer)."""


# ---- the endpoint --------------------------------------------------------------------------------
class SparqlHttp:
    """The SPARQL 1.1 protocol over HTTP: updates as ``application/sparql-update`` POSTs, queries as
    ``application/sparql-query`` POSTs answered in SPARQL JSON results."""

    def __init__(self, query_url: str, update_url: str, timeout: float = 30.0) -> None:
        self.query_url, self.update_url, self.timeout = query_url, update_url, timeout

    def _post(self, url: str, body: str, ctype: str, accept: str | None = None) -> tuple[bytes, str]:
        req = urllib.request.Request(url, data=body.encode("utf-8"), method="POST", headers={"Content-Type": ctype})
        if accept:
            req.add_header("Accept", accept)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as resp:
                return read_response(resp, url), resp.headers.get("Content-Type", "")
        except urllib.error.HTTPError as exc:
            detail = exc.read().decode("utf-8", "replace").strip().splitlines()
            msg = detail[0][:300] if detail else exc.reason
            if exc.code >= 500:
                raise EndpointDown(f"SPARQL endpoint {url}: HTTP {exc.code}: {msg}") from None
            raise UserError(f"SPARQL endpoint {url} rejected the request (HTTP {exc.code}): {msg}") from None
        except (urllib.error.URLError, OSError) as exc:
            reason = getattr(exc, "reason", exc)
            raise EndpointDown(f"SPARQL endpoint {url}: {reason} (no answer within {self.timeout:g} s, "
                               "or the connection was refused)") from None

    def update(self, text: str) -> None:
        """Sends one SPARQL Update request (EndpointDown when the endpoint did not take it)."""
        self._post(self.update_url, text, "application/sparql-update")

    def _result(self, text: str):
        from rdflib.query import Result

        raw, ctype = self._post(self.query_url, text, "application/sparql-query",
                                "application/sparql-results+json, application/sparql-results+xml;q=0.9")
        fmt = "xml" if "xml" in ctype else "json"
        try:
            return Result.parse(io.BytesIO(raw), format=fmt)
        except Exception as exc:  # rdflib's result parsers raise what their format's library raises (json,
            # xml.sax, KeyError on a missing field): an endpoint's unreadable answer, whatever its type, is a UserError
            raise UserError(f"SPARQL endpoint {self.query_url}: unreadable answer ({ctype or 'no content type'}): "
                            f"{type(exc).__name__}: {str(exc)[:200]}") from None

    def ask(self, text: str) -> bool:
        """The answer of an ASK query."""
        return bool(self._result(text).askAnswer)

    def select(self, text: str) -> list[dict]:
        """Rows of a SELECT as {variable name: rdflib term} (unbound variables left out)."""
        return [{str(k): v for k, v in row.items() if v is not None} for row in self._result(text).bindings]


# ---- rendering ---------------------------------------------------------------------------------
@dataclass
class FactRecord:
    """One fact record inside a write: its node, graph, quads and canonical text."""

    node: URIRef
    graph: URIRef
    quads: list = field(default_factory=list)

    @property
    def text(self) -> str:
        """The record's quads as sorted N-Quads lines: the same record always gives the same text."""
        return "\n".join(sorted(_nquad(q) for q in self.quads))

    @property
    def claim(self) -> URIRef:
        """The IRI of this record's claim (a hash of the node and the text)."""
        return claim_iri(self.node, self.text)


def claim_iri(node: URIRef, text: str) -> URIRef:
    """The claim of fact node ``node`` by a writer whose record has the text ``text``."""
    digest = hashlib.sha1(f"{node}\n{text}".encode()).hexdigest()[:24]
    return URIRef(f"{INSTANCE_NS}claim/{digest}")


def _nquad(q: tuple) -> str:
    s, p, o, g = q
    return f"{s.n3()} {p.n3()} {o.n3()} {g.n3()} ."


def _block(quads: Iterable[tuple]) -> str:
    by_graph: dict = {}
    for s, p, o, g in quads:
        by_graph.setdefault(g, []).append(f"{s.n3()} {p.n3()} {o.n3()} .")
    return "\n".join(f"GRAPH {g.n3()} {{\n" + "\n".join(lines) + "\n}" for g, lines in by_graph.items())


def split_facts(inserts: Sequence[tuple]) -> tuple[list, list[FactRecord]]:
    """The quads of each fact record in ``inserts`` (the node's own quads in its graph, its plain
    triple there, and the ``bt:produced`` links to it), and everything else."""
    nodes = {(s, g) for s, p, o, g in inserts if p == RDF.type and o == _FACT}
    records = {s: FactRecord(s, g) for s, g in nodes}
    if len(records) != len(nodes):
        raise UserError("one write stores the same fact node in two graphs; nothing was written")
    parts: dict = {}
    for s, p, o, g in inserts:
        if s in records and g == records[s].graph and p in (_HEAD, _RELATION, _TAIL):
            parts.setdefault(s, {})[p] = o
    plain = {(parts[f].get(_HEAD), parts[f].get(_RELATION), parts[f].get(_TAIL), r.graph): f
             for f, r in records.items() if f in parts}
    rest = []
    for q in inserts:
        s, p, o, g = q
        if s in records and g == records[s].graph:
            records[s].quads.append(q)
        elif p == _PRODUCED and o in records:
            records[o].quads.append(q)
        elif q in plain:
            records[plain[q]].quads.append(q)
        else:
            rest.append(q)
    return rest, list(records.values())


def render_guarded(deletes: Sequence[tuple], inserts: Sequence[tuple]) -> tuple[str, list[FactRecord]]:
    """One SPARQL Update for a KB write: the deletes (``DELETE WHERE`` per (s, p-or-None, graph)),
    ``INSERT DATA`` of the quads that are not fact records, then per fact record its guarded
    insert (after the affirmation of an already stored one by the answers that name it)."""
    rest, records = split_facts(inserts)
    ops: list[str] = []
    for i, (s, p, g) in enumerate(deletes):
        pred = p.n3() if p is not None else f"?p{i}"
        ops.append(f"DELETE WHERE {{ GRAPH {g.n3()} {{ {s.n3()} {pred} ?o{i} }} }}")
    if rest:
        ops.append("INSERT DATA {\n" + _block(rest) + "\n}")
    for r in records:
        f = r.node.n3()
        for q, p, _, gq in r.quads:
            if p == _PRODUCED:
                # (not when this answer itself produced the stored record: a replay of this update)
                ops.append(f"INSERT {{ GRAPH {gq.n3()} {{ {q.n3()} {_AFFIRMED.n3()} {f} }} }} "
                           f"WHERE {{ GRAPH ?held {{ {f} a {_FACT.n3()} }} "
                           f"OPTIONAL {{ GRAPH ?mine {{ {q.n3()} {_PRODUCED.n3()} {f} }} }} FILTER(!BOUND(?mine)) }}")
        claim = [(r.claim, _CLAIM_OF, r.node, CLAIMS_GRAPH), (r.claim, _RECORD, Literal(r.text), CLAIMS_GRAPH)]
        ops.append("INSERT {\n" + _block(r.quads + claim) + "\n} "
                   f"WHERE {{ OPTIONAL {{ GRAPH ?stored {{ {f} a {_FACT.n3()} }} }} FILTER(!BOUND(?stored)) }}")
    return " ;\n".join(ops), records


def parse_record(text: str) -> list[tuple]:
    """The quads of a record text (:attr:`FactRecord.text`)."""
    import pyoxigraph as ox

    from bt_robot.kb.store import from_ox

    return [(from_ox(q.subject), from_ox(q.predicate), from_ox(q.object), from_ox(q.graph_name))
            for q in ox.parse(text.encode("utf-8"), format=ox.RdfFormat.N_QUADS)]


def render_repair(node: URIRef, texts: Iterable[str]) -> str:
    """The update that leaves one record of ``node`` out of the raced ``texts``: the first in sort
    order is kept; the others' records, plain triples and claims go, their answers affirm it."""
    ordered = sorted(set(texts))
    keep, drop = ordered[0], ordered[1:]
    f = node.n3()
    ops = [f"DELETE WHERE {{ GRAPH ?g {{ {f} ?p ?o }} }}"]
    affirm, gone = [], []
    for text in drop:
        for s, p, o, g in parse_record(text):
            if p == _PRODUCED:
                gone.append((s, p, o, g))
                affirm.append((s, _AFFIRMED, o, g))
            elif s != node:  # the plain triple: unless another record in that graph holds it
                ops.append(f"DELETE {{ GRAPH {g.n3()} {{ {s.n3()} {p.n3()} {o.n3()} }} }} WHERE {{ "
                           f"GRAPH {g.n3()} {{ {s.n3()} {p.n3()} {o.n3()} }} OPTIONAL {{ GRAPH {g.n3()} {{ "
                           f"?other {_HEAD.n3()} {s.n3()} ; {_RELATION.n3()} {p.n3()} ; {_TAIL.n3()} {o.n3()} }} }} "
                           "FILTER(!BOUND(?other)) }")
        claim = claim_iri(node, text)
        gone += [(claim, _CLAIM_OF, node, CLAIMS_GRAPH), (claim, _RECORD, Literal(text), CLAIMS_GRAPH)]
    if gone:
        ops.append("DELETE DATA {\n" + _block(gone) + "\n}")
    ops.append("INSERT DATA {\n" + _block(parse_record(keep) + affirm) + "\n}")
    return " ;\n".join(ops)


CLAIMS_QUERY = HEADER + """SELECT ?f ?rec WHERE {{
  VALUES ?f {{ {nodes} }}
  GRAPH g:claims {{ ?c bt:claimOf ?f ; bt:record ?rec }}
}}"""


# ---- the journal -------------------------------------------------------------------------------
class Journal:
    """Updates the endpoint has not taken yet: one JSON line each (``id``, ``update``, ``facts``:
    the fact nodes whose claims to check once it is stored; an empty ``update`` when only that
    check is left), appended and fsynced before the
    write that made it returns. A last line cut short by a crash was never acknowledged and is
    skipped."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._count = len(self.entries())

    def __len__(self) -> int:
        return self._count

    def append(self, update: str, facts: Sequence[URIRef]) -> None:
        """Appends one update and fsyncs it: once this returns, the update is kept."""
        line = json.dumps({"id": uuid.uuid4().hex, "update": update, "facts": [str(f) for f in facts]})
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self._count += 1

    def entries(self) -> list[dict]:
        """The journalled updates, oldest first."""
        if not self.path.exists():
            return []
        out = []
        lines = self.path.read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines):
            try:
                out.append(json.loads(line))
            except ValueError:
                if i == len(lines) - 1:  # torn by a crash before its fsync: never acknowledged
                    continue
                raise UserError(f"{self.path}:{i + 1}: damaged journal line (not JSON); the updates "
                                "after it are kept, fix or remove that line and open again") from None
        return out

    def clear(self) -> None:
        """Empties the journal (atomically and durably: an empty file replaces it)."""
        from bt_robot import atomic

        atomic.write_text(self.path, "")
        self._count = 0


# ---- the writer --------------------------------------------------------------------------------
@dataclass
class WriterStats:
    """What a writer did: updates sent, journalled, replayed, races repaired, time the endpoint was away."""

    sent: int = 0
    journalled: int = 0
    replayed: int = 0
    repairs: int = 0
    down_since: float | None = None
    down_seconds: float = 0.0


class RemoteWriter:
    """Sends a KB's writes to the endpoint (guarded, one update each), checks their claims, and
    journals what the endpoint does not take (when a journal is given; without one an
    unreachable endpoint is an error and nothing is acknowledged)."""

    def __init__(self, http: SparqlHttp, journal: Journal | None = None, retry_s: float = 0.5) -> None:
        self.http, self.journal, self.retry_s = http, journal, retry_s
        self.stats = WriterStats()
        self._lock = threading.RLock()
        self._next_try = 0.0

    def write(self, deletes: Sequence[tuple], inserts: Sequence[tuple]) -> list[FactRecord]:
        """One KB write as one guarded update (see :func:`render_guarded`); its fact records."""
        text, records = render_guarded(deletes, inserts)
        self.send(text, [r.node for r in records])
        return records

    def send(self, text: str, facts: Sequence[URIRef] = ()) -> bool:
        """True when the endpoint took it now; False when it was journalled instead."""
        with self._lock:
            if self.journal is not None and len(self.journal) and not self._replay(wait=False):
                self.journal.append(text, facts)
                self.stats.journalled += 1
                return False
            try:
                self.http.update(text)
            except EndpointDown as exc:
                if self.journal is None:
                    raise UserError(f"{exc}; nothing was written (no journal to keep it in)") from None
                self._went_down()
                self.journal.append(text, facts)
                self.stats.journalled += 1
                return False
            self.stats.sent += 1
            self._came_back()
            try:
                self.check_claims(facts)
            except EndpointDown as exc:  # stored, but its claims not yet checked: checked at replay
                if self.journal is None:
                    raise UserError(f"{exc}: the update was stored, but whether it raced another "
                                    "writer's could not be checked (no journal to keep the check in)") from None
                self._went_down()
                self.journal.append("", facts)
            return True

    def check_claims(self, facts: Sequence[URIRef], rounds: int = 4) -> None:
        """Repairs every fact of ``facts`` that raced (more than one claim)."""
        pending = sorted(set(facts))
        for _ in range(rounds):
            if not pending:
                return
            claims: dict = {}
            for i in range(0, len(pending), 200):
                nodes = " ".join(f.n3() for f in pending[i:i + 200])
                for row in self.http.select(CLAIMS_QUERY.format(nodes=nodes)):
                    claims.setdefault(row["f"], set()).add(str(row["rec"]))
            raced = {f: texts for f, texts in claims.items() if len(texts) > 1}
            for f, texts in raced.items():
                self.http.update(render_repair(f, texts))
                self.stats.repairs += 1
            pending = sorted(raced)
        if pending:
            raise UserError(f"SPARQL endpoint {self.http.update_url}: fact {pending[0]} still has several "
                            f"records after {rounds} repairs (writers keep racing on it)")

    def _went_down(self) -> None:
        if self.stats.down_since is None:
            self.stats.down_since = time.monotonic()
        self._next_try = time.monotonic() + self.retry_s

    def _came_back(self) -> None:
        if self.stats.down_since is not None:
            self.stats.down_seconds += time.monotonic() - self.stats.down_since
            self.stats.down_since = None

    def _replay(self, wait: bool) -> bool:
        """Sends the journal in order; True when it is empty afterwards."""
        assert self.journal is not None
        if not wait and time.monotonic() < self._next_try:
            return False
        entries = self.journal.entries()
        try:
            for entry in entries:
                if entry["update"]:  # "": only the claims of an update already stored are to check
                    self.http.update(entry["update"])
            self.check_claims([URIRef(f) for e in entries for f in e.get("facts", ())])
        except EndpointDown:
            self._went_down()
            return False
        self.journal.clear()
        self.stats.replayed += len(entries)
        self._came_back()
        return True

    def flush(self, timeout: float = 60.0) -> None:
        """Waits until the journal is replayed; a UserError naming the endpoint and the journal
        when it is not within ``timeout`` seconds (the journal keeps every update)."""
        if self.journal is None:
            return
        deadline = time.monotonic() + timeout
        with self._lock:
            while len(self.journal):
                if self._replay(wait=True):
                    return
                if time.monotonic() > deadline:
                    raise UserError(f"SPARQL endpoint {self.http.update_url} still down after {timeout:g} s; "
                                    f"{len(self.journal)} updates wait in {self.journal.path} (kept: they are "
                                    "replayed the next time this KB writes or is flushed)")
                time.sleep(min(self.retry_s, 0.2))
