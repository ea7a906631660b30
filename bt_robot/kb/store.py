"""The three places a KB can live, behind one small interface.

* a directory: Oxigraph (RocksDB) through oxrdflib, ``Dataset(store="Oxigraph")``; each write
  is one SPARQL Update, which Oxigraph runs as one transaction (written to RocksDB's
  write-ahead log before the call returns, so it survives the process being killed);
* ``":memory:"``: rdflib's in-memory store (tests), writes under the KB's lock;
* an ``http(s)://`` SPARQL 1.1 endpoint: rdflib's ``SPARQLUpdateStore`` with
  ``default_union=True`` (a fleet of robots sharing one KB); each write is one update request.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import cast

import pyoxigraph as ox
from rdflib import BNode, Dataset, Literal, URIRef

from bt_robot.errors import UserError
from bt_robot.kb.lock import DirectoryLock
from bt_robot.kb.queries import FACT_EXISTS, RETRACTED_GRAPH, render_update
from bt_robot.kb.terms import ALL_PREFIXES

FORMAT_FILE = "FORMAT"
FORMAT_VERSION = 1
STORE_DIR = "oxigraph"
MEMORY = ":memory:"


def bind_all(dataset: Dataset, prefixes: Mapping[str, str]) -> None:
    """Binds ``prefixes`` (prefix -> namespace) on rdflib ``dataset``, replacing any binding there."""
    for prefix, ns in prefixes.items():
        dataset.bind(prefix, ns, override=True, replace=True)


class Backend:
    """A dataset plus how to write to it atomically."""

    kind = "?"

    def __init__(self, dataset: Dataset) -> None:
        self.dataset = dataset

    def bind_prefixes(self, prefixes: Mapping[str, str]) -> None:
        """Binds ``prefixes`` (prefix -> namespace) on the dataset, replacing any binding there."""
        bind_all(self.dataset, prefixes)

    def query(self, text: str, bindings: Mapping | None = None):
        """Through the rdflib Dataset (any SPARQL the user writes goes this way)."""
        return self.dataset.query(text, initBindings=dict(bindings or {}))

    def select(self, text: str, bindings: Mapping) -> list[tuple]:
        """Rows of a SELECT the KB itself runs, as tuples of rdflib terms (None: unbound)."""
        return [tuple(row) for row in self.query(text, bindings)]

    def ask(self, text: str, bindings: Mapping) -> bool:
        """Whether an ASK the KB itself runs holds."""
        return bool(self.query(text, bindings).askAnswer)

    def write(self, deletes: Sequence[tuple], inserts: Sequence[tuple]) -> None:
        """Deletes (s, p-or-None, graph) patterns and inserts (s, p, o, graph) quads, atomically."""
        self.update(render_update(deletes, inserts))

    def bulk_insert(self, quads: Sequence[tuple]) -> None:
        """Inserts many (s, p, o, graph) quads in one write."""
        self.write((), quads)

    def update(self, text: str) -> None:
        """Runs one SPARQL Update text (one transaction)."""
        self.dataset.update(text)

    def fact_exists(self, f: URIRef) -> bool:
        """Whether fact node ``f`` is stored (in any graph)."""
        return self.ask(FACT_EXISTS, {"f": f})

    def retracted_graph(self, f: URIRef) -> URIRef | None:
        """The graph where fact node ``f`` is kept retracted (``bt:RetractedFact``), or None."""
        rows = self.select(RETRACTED_GRAPH, {"f": f})
        return rows[0][0] if rows else None

    def add_fact_record(self, f: URIRef, quads: Sequence[tuple]) -> bool:
        """Stores fact node ``f``'s record ``quads`` unless ``f`` is already stored; True when
        this call stored it. (Here under the KB's lock; the remote backend does it in one guarded
        update, see :mod:`bt_robot.kb.remote`.)"""
        if self.fact_exists(f):
            return False
        self.write((), quads)
        return True

    store_directory: Path | None = None
    """Where the store's files are, for a store on disk."""

    def snapshot(self, target: Path) -> Path:
        """A read-only copy of the store at ``target`` (only a store on disk has one)."""
        raise UserError(f"a {self.kind} knowledge base has no store on disk to snapshot")

    def release_lock(self) -> None:
        """Releases the KB directory's lock (a store on disk holds one)."""

    def close(self) -> None:
        """Closes the dataset."""
        self.dataset.close()


FLUSH_LOG_BYTES = 8 << 20
"""A store's write-ahead log past this many bytes is flushed at close (a 1-tick run leaves 3.7 MB,
a 2-session run 6.8 MB, a 6-session run 20 MB)."""


def _log_bytes(store: Path) -> int:
    """The bytes of the store's write-ahead log files (RocksDB's ``*.log``)."""
    total = 0
    for p in store.glob("*.log"):
        try:
            total += p.stat().st_size
        except OSError:
            continue
    return total


class OxigraphBackend(Backend):
    """Oxigraph on disk. We open the pyoxigraph ``Store`` ourselves and hand it to oxrdflib's
    ``OxigraphStore(store=...)``, so writes can go straight to it: ``Store.update`` (one SPARQL
    Update = one transaction) and ``Store.extend`` (one atomic batch of quads).

    The rdflib ``Dataset`` over the store is made when first used (a user's SPARQL, an export,
    the live page's queries): the KB's own reads and writes go to pyoxigraph, and oxrdflib
    brings rdflib's SPARQL engine with it (its import is about 50 ms of a run's start-up).
    Prefixes bound before then are bound on it when it is made."""

    kind = "oxigraph"

    def __init__(self, directory: Path, create: bool, read_only: bool = False) -> None:
        import threading

        self.directory = Path(directory)
        self.read_only = read_only
        self.lock = DirectoryLock(self.directory)
        self.lock.acquire()
        try:
            new = _check_format(self.directory, create)
            store = self.directory / STORE_DIR
            if not new and not (store / "CURRENT").is_file():
                raise UserError(f"knowledge base {self.directory}: its Oxigraph store {store} is missing or "
                                "incomplete (deleted?); restore it from a backup, or start a new run")
            try:
                self.ox = ox.Store.read_only(str(store)) if read_only else ox.Store(str(store))
            except (OSError, RuntimeError) as exc:  # RocksDB reports a corrupt file as a RuntimeError
                raise UserError(store_open_error(self.directory, store, exc)) from None
            if new:  # written once the store exists: a FORMAT file always means a store was made
                _write_format(self.directory)
        except BaseException:  # whatever stops the store opening (an interrupt too): the lock is let go, re-raised
            self.lock.release()
            raise
        self._terms: dict = {}
        self.store_directory = store
        self._dataset: Dataset | None = None
        self._prefixes: dict[str, str] = {}
        self._making = threading.Lock()

    @property
    def dataset(self) -> Dataset:  # type: ignore[override]  # Backend's attribute, made here when first read
        """The rdflib ``Dataset`` over the store (made at the first use, see the class)."""
        made = self._dataset
        if made is None:
            with self._making:  # the live page's threads may be first
                made = self._dataset
                if made is None:
                    from oxrdflib import OxigraphStore

                    made = Dataset(store=OxigraphStore(store=self.ox))
                    bind_all(made, self._prefixes)
                    self._dataset = made
        return made

    def bind_prefixes(self, prefixes: Mapping[str, str]) -> None:
        """Binds ``prefixes`` on the dataset, or, before it is made, when it is made."""
        with self._making:
            if self._dataset is None:
                self._prefixes.update(prefixes)
                return
        super().bind_prefixes(prefixes)

    def snapshot(self, target: Path) -> Path:
        """A RocksDB checkpoint of the store at ``target`` (hard links), opened read-only by another process."""
        try:
            self.ox.backup(str(target))
        except OSError as exc:
            raise UserError(f"knowledge base {self.directory}: a snapshot at {target} could not be made "
                            f"({_first_line(exc)})") from None
        return target

    def release_lock(self) -> None:
        """Releases the directory's lock now (the store stays open until the process ends)."""
        self.lock.release()

    def update(self, text: str) -> None:
        """Runs one SPARQL Update text as one Oxigraph transaction (refused when opened read-only)."""
        if self.read_only:
            raise UserError(f"knowledge base {self.directory} is open read-only; nothing was written")
        self.ox.update(text, prefixes=ALL_PREFIXES)

    # The KB's own look-ups go straight to pyoxigraph (the same store the Dataset wraps):
    # a third of the time of the rdflib wrapper for these small queries (0.16 vs 0.46 ms).
    def select(self, text: str, bindings: Mapping) -> list[tuple]:
        """Rows of a SELECT the KB itself runs, read from pyoxigraph, as rdflib terms."""
        subs = {ox.Variable(k): self._term(v) for k, v in bindings.items()}
        solutions = cast(ox.QuerySolutions, self.ox.query(text, substitutions=subs))  # the KB's own SELECTs
        return [tuple(from_ox(v) for v in solution) for solution in solutions]

    def ask(self, text: str, bindings: Mapping) -> bool:
        """Whether an ASK the KB itself runs holds, read from pyoxigraph."""
        return bool(self.ox.query(text, substitutions={ox.Variable(k): self._term(v) for k, v in bindings.items()}))

    def bulk_insert(self, quads: Sequence[tuple]) -> None:
        """Inserts many quads through pyoxigraph's bulk ``extend``."""
        t = self._term
        self.ox.extend([ox.Quad(t(s), t(p), t(o), t(g)) for s, p, o, g in quads])

    def load_nquads(self, data: bytes) -> None:
        """Inserts the quads of an N-Quads text in one transaction (pyoxigraph's ``load``)."""
        if self.read_only:
            raise UserError(f"knowledge base {self.directory} is open read-only; nothing was written")
        self.ox.load(data, ox.RdfFormat.N_QUADS)

    def dump_nquads(self) -> bytes:
        """Every quad of the store as N-Quads."""
        return cast(bytes, self.ox.dump(format=ox.RdfFormat.N_QUADS))

    def has_blank_nodes(self) -> bool:
        """Whether a quad of the store has a blank node (which an N-Quads text would not name again)."""
        return any(isinstance(q.subject, ox.BlankNode) or isinstance(q.object, ox.BlankNode) for q in self.ox)

    def _term(self, term):
        """rdflib term -> pyoxigraph term (IRIs cached: few distinct, many repeats)."""
        if isinstance(term, URIRef):
            node = self._terms.get(term)
            if node is None:
                if len(self._terms) > 100_000:
                    self._terms.clear()
                node = self._terms[term] = ox.NamedNode(str(term))
            return node
        if isinstance(term, Literal):
            if term.language:
                return ox.Literal(str(term), language=term.language)
            return ox.Literal(str(term), datatype=self._term(term.datatype) if term.datatype else None)
        if isinstance(term, BNode):
            return ox.BlankNode(str(term))
        raise TypeError(f"not an RDF term: {term!r}")

    def close(self) -> None:
        """Closes the store and releases the directory's lock. A store opened to write whose
        write-ahead log has grown past :data:`FLUSH_LOG_BYTES` is flushed first: RocksDB writes
        what the log holds into table files, so the next open (``bt-robot check``, ``view``, a
        read-only look, which cannot flush) need not replay it (1.1 s for a 6-session run's 20 MB
        log, against 0.05 s). A smaller log is left to be replayed: its flush (about 0.1 s for a
        run's prior graph) would cost more than it saves."""
        try:
            if self._dataset is not None:
                self._dataset.close()
            if not self.read_only and _log_bytes(self.directory / STORE_DIR) > FLUSH_LOG_BYTES:
                try:
                    self.ox.flush()
                except OSError:  # the disk full, say: every write is in the log already, replayed at the next open
                    pass
            del self.ox  # drops the RocksDB handle (and its LOCK) now
        finally:
            self.lock.release()


@functools.lru_cache(maxsize=512)
def _prepare(text: str, namespaces: tuple):
    from rdflib.plugins.sparql import prepareQuery

    return prepareQuery(text, initNs=dict(namespaces))


class MemoryBackend(Backend):
    """rdflib's in-memory store (tests, throwaway KBs): nothing is kept after the process ends."""

    kind = "memory"

    def __init__(self) -> None:
        super().__init__(Dataset())

    def select(self, text: str, bindings: Mapping) -> list[tuple]:
        """Rows of a SELECT the KB itself runs, its text parsed once a process (rdflib's parser took
        3/4 of a tree test's time, parsing the same few texts again and again)."""
        return [tuple(row) for row in self._run(text, bindings)]

    def ask(self, text: str, bindings: Mapping) -> bool:
        """Whether an ASK the KB itself runs holds (its text parsed once a process)."""
        return bool(self._run(text, bindings).askAnswer)

    def _run(self, text: str, bindings: Mapping):
        # what Graph.query does with a text (the same namespaces), the parsed query kept for the next call
        prepared = _prepare(text, tuple(sorted(self.dataset.namespaces())))
        return self.dataset.query(prepared, initBindings=dict(bindings))

    def write(self, deletes: Sequence[tuple], inserts: Sequence[tuple]) -> None:
        """Removes the (s, p-or-None, graph) patterns, then adds the quads (under the KB's lock)."""
        ds = self.dataset
        for s, p, g in deletes:
            ds.graph(g).remove((s, p, None))
        if inserts:
            ds.addN([(s, p, o, ds.graph(g)) for s, p, o, g in inserts])


class _SocketTimeout:
    """New sockets made inside the block (urllib's, by rdflib's SPARQL connector, which takes no
    timeout) time out after ``seconds``; the process's default is restored after."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds

    def __enter__(self) -> None:
        import socket

        self._old = socket.getdefaulttimeout()
        socket.setdefaulttimeout(self.seconds)

    def __exit__(self, *exc: object) -> None:
        import socket

        socket.setdefaulttimeout(self._old)


class RemoteBackend(Backend):
    """A SPARQL 1.1 endpoint. Reads go through rdflib's ``SPARQLUpdateStore``; every write is one
    guarded SPARQL Update sent by :class:`bt_robot.kb.remote.RemoteWriter` (idempotent, race-free
    between robots; journalled in ``journal`` while the endpoint is down, when one is given)."""

    kind = "remote"
    timeout = 30.0  # seconds a request to the endpoint may take to connect or to send the next bytes

    def __init__(self, query_url: str, update_url: str | None, journal: str | Path | None = None,
                 timeout: float | None = None) -> None:
        from bt_robot.kb.endpoint import CappedEndpointStore
        from bt_robot.kb.remote import Journal, RemoteWriter, SparqlHttp

        if timeout is not None:
            self.timeout = timeout

        if update_url is None:
            update_url = query_url[: -len("/query")] + "/update" if query_url.endswith("/query") else query_url
        self.query_url, self.update_url = query_url, update_url
        self.writer = RemoteWriter(SparqlHttp(query_url, update_url, self.timeout),
                                   Journal(journal) if journal is not None else None)
        store = CappedEndpointStore(query_endpoint=query_url, update_endpoint=update_url, autocommit=True)
        super().__init__(Dataset(store=store, default_union=True))

    def write(self, deletes: Sequence[tuple], inserts: Sequence[tuple]) -> None:
        """Sends the deletes and inserts as one update (journalled while the endpoint is down)."""
        self.writer.write(deletes, inserts)

    def update(self, text: str) -> None:
        """Sends one SPARQL Update text (journalled while the endpoint is down)."""
        self.writer.send(text)

    def fact_exists(self, f: URIRef) -> bool:
        """Whether fact node ``f`` is stored at the endpoint (when it is down and a journal keeps
        writes: False, and the guarded insert decides when the journal is replayed)."""
        from bt_robot.kb.remote import EndpointDown

        try:
            return self.writer.http.ask(FACT_EXISTS.replace("?f", f.n3()))
        except EndpointDown:
            if self.writer.journal is None:
                raise UserError(f"SPARQL endpoint {self.query_url}: not reachable to ask whether {f} is stored") from None
            return False  # the guarded insert decides when the journal is replayed

    def retracted_graph(self, f: URIRef) -> URIRef | None:
        """The endpoint's graph where fact node ``f`` is kept retracted, or None (also when the
        endpoint is down and a journal keeps writes: the fact is then written as a new record)."""
        from bt_robot.kb.remote import EndpointDown

        try:
            rows = self.writer.http.select(_values_first(RETRACTED_GRAPH, {"f": f}))
        except EndpointDown:
            if self.writer.journal is None:
                raise UserError(f"SPARQL endpoint {self.query_url}: not reachable to ask whether {f} is retracted") from None
            return None
        return rows[0]["g"] if rows else None

    def add_fact_record(self, f: URIRef, quads: Sequence[tuple]) -> bool:
        """Stores fact ``f``'s record in one guarded update; True when this robot's claim on it
        is the one stored (or the write is journalled: new as far as this robot can tell)."""
        from bt_robot.kb.remote import CLAIMS_GRAPH

        records = self.writer.write((), quads)
        if self.writer.journal is not None and len(self.writer.journal):
            return True  # journalled: new as far as this robot can tell
        return self.writer.http.ask(f"ASK {{ GRAPH {CLAIMS_GRAPH.n3()} {{ {records[0].claim.n3()} ?p ?o }} }}")

    def flush(self, timeout: float = 60.0) -> None:
        """Waits until every journalled update is stored (see :meth:`RemoteWriter.flush`)."""
        self.writer.flush(timeout)

    def close(self) -> None:
        """Gives what the journal keeps a few seconds to be sent, then closes."""
        try:
            if self.writer.journal is not None and len(self.writer.journal):
                try:
                    self.writer.flush(timeout=5.0)
                except UserError:
                    pass  # kept in the journal: replayed by the next KB opened on it
        finally:
            super().close()

    def query(self, text: str, bindings: Mapping | None = None):
        """Runs a query at the endpoint; a failure or timeout is a UserError naming the endpoint."""
        from rdflib.plugin import PluginException

        try:
            with _SocketTimeout(self.timeout):
                return super().query(text, bindings)
        except PluginException as exc:  # rdflib has no parser for what came back (an HTML page, ...)
            kind = re.search(r"\(([^,]*),", str(exc))
            raise UserError(f"SPARQL endpoint {self.query_url}: answered {kind.group(1) if kind else 'something'}, "
                            "not SPARQL results: is this the endpoint's query URL?") from None
        except OSError as exc:
            raise UserError(f"SPARQL endpoint {self.query_url}: query failed: {_first_line(exc)} "
                            f"(no answer within {self.timeout:g} s, or the endpoint refused)") from None
        except ValueError:  # rdflib's connector turns every failure of a GET into this
            raise UserError(f"SPARQL endpoint {self.query_url}: query failed: the endpoint did not answer "
                            f"within {self.timeout:g} s, refused the connection, or rejected the query") from None

    def select(self, text: str, bindings: Mapping) -> list[tuple]:
        """Rows of a SELECT the KB itself runs at the endpoint (bindings: see :func:`_values_first`)."""
        # rdflib's SPARQLStore sends initBindings as a VALUES block after the query, which is
        # joined after the WHERE clause's FILTERs; a VALUES block opening the first GRAPH group
        # (the same rdflib-serialised terms) gives them to the FILTERs inside it too.
        return [tuple(row) for row in self.query(_values_first(text, bindings), {})]

    def ask(self, text: str, bindings: Mapping) -> bool:
        """Whether an ASK the KB itself runs holds at the endpoint."""
        return bool(self.query(_values_first(text, bindings), {}).askAnswer)


def _values_first(text: str, bindings: Mapping) -> str:
    """``text`` with ``bindings`` as a VALUES block opening its first GRAPH group (or its first group)."""
    if not bindings:
        return text
    names = " ".join(f"?{k}" for k in bindings)
    values = " ".join(v.n3() for v in bindings.values())
    m = re.search(r"GRAPH\s+\S+\s*\{", text) or re.search(r"\{", text)
    if m is None:  # no group to bind in: sent as it is, the endpoint reports the malformed query
        return text
    return f"{text[:m.end()]} VALUES ({names}) {{ ({values}) }}{text[m.end():]}"


_FROM_OX: dict = {}
"""pyoxigraph term -> the rdflib term made of it. The KB's look-ups read few distinct terms many
times (72,336 conversions of a few thousand terms in a seeded two-session run on main at
9b1a11f), and rdflib checks each IRI and parses each literal's value as it builds the term (2.85 us
a term; 0.09 us read back; both in docs/results/speed/s11/counts.txt). pyoxigraph's terms are
equal as RDF terms are (a literal's lexical form, datatype and language; "1" and "01" differ),
and rdflib's terms do not change once made, so the same one can be handed out again."""


def from_ox(term):
    """pyoxigraph term -> rdflib term (None for the default graph / unbound)."""
    if term is None:
        return None
    made = _FROM_OX.get(term)
    if made is None:
        made = _from_ox(term)
        if made is not None:
            if len(_FROM_OX) > 100_000:
                _FROM_OX.clear()
            _FROM_OX[term] = made
    return made


def _from_ox(term):
    """:func:`from_ox` of a term not read before."""
    if isinstance(term, ox.DefaultGraph):
        return None
    if isinstance(term, ox.NamedNode):
        return URIRef(term.value)
    if isinstance(term, ox.Literal):
        if term.language:
            return Literal(term.value, lang=term.language)
        dt = term.datatype.value
        return Literal(term.value) if dt == _XSD_STRING else Literal(term.value, datatype=URIRef(dt))
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    raise UserError(f"unsupported RDF term {term!r} (RDF-star triple terms are not stored)")


_XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"


def store_open_error(directory: Path, store: Path, exc: BaseException) -> str:
    """One line for a store RocksDB would not open: the damaged file it names, and what to do."""
    text = " ".join(str(exc).split())
    files = sorted(set(re.findall(r"[^\s:]*(?:\d+\.sst|\d+\.log|MANIFEST-\d+|CURRENT|OPTIONS-\d+)", text)))
    what = re.sub(r"\s*The file .* may be corrupted\.?", "", text)[:200]
    named = f"damaged file {', '.join(files)}: " if files else ""
    return (f"knowledge base {directory}: the Oxigraph store {store} cannot be opened ({named}{what}); "
            "restore the run's kb/ from a backup, or start a new run")


WAL_BLOCK = 32768
"""RocksDB's write-ahead log (and MANIFEST) is written in blocks of this many bytes."""


def log_damage(path: Path) -> str | None:
    """What is wrong with one RocksDB log file (``*.log`` or ``MANIFEST-*``), from its record
    framing: a file cut short ends inside a record (a whole file ends after its last record);
    None when its framing is whole. (Checksums are not verified.)"""
    import struct

    data = path.read_bytes()
    n, pos, open_fragment = len(data), 0, False
    while pos < n:
        left = WAL_BLOCK - pos % WAL_BLOCK
        # a block's trailer: zeros where a header would not fit (under 7 bytes), and zeros to
        # the block's end where one of 7-10 bytes would (seen in a real run's WAL: 7 zero bytes
        # before a block's end, then the next record in the next block; a recyclable record's
        # header is 11 bytes, and no record header is all zeros)
        if left < 7 or (left < 11 and not data[pos:pos + left].strip(b"\0")):
            pos += left
            continue
        if n - pos < 7:
            return f"{path}: cut short inside a record header at byte {pos:,} of {n:,}"
        _crc, length, kind = struct.unpack_from("<IHB", data, pos)
        header = 11 if kind >= 5 else 7
        if kind == 0 and length == 0 and not data[pos:].strip(b"\0"):
            break  # space allocated ahead, never written
        if pos + header + length > n:
            return (f"{path}: cut short inside a record at byte {pos:,} of {n:,} ({length:,} bytes announced, "
                    f"{n - pos - header:,} there)")
        if pos % WAL_BLOCK + header + length > WAL_BLOCK:
            return f"{path}: a record at byte {pos:,} runs past its block (damaged)"
        base = kind - 4 if kind >= 5 else kind
        if base not in (1, 2, 3, 4) or (base in (3, 4)) != open_fragment or (base == 1 and open_fragment):
            return f"{path}: a record of type {kind} at byte {pos:,} out of place (damaged)"
        open_fragment = base in (2, 3)
        pos += header + length
    if open_fragment:
        return f"{path}: cut short inside a record split over blocks"
    return None


def store_damage(directory: Path) -> list[str]:
    """Problems in a KB directory's Oxigraph files found without opening the store: each
    write-ahead log and MANIFEST checked by :func:`log_damage`."""
    store = Path(directory) / STORE_DIR
    out = []
    for path in sorted(store.glob("*.log")) + sorted(store.glob("MANIFEST-*")):
        if path.is_file():
            problem = log_damage(path)
            if problem:
                out.append(problem)
    return out


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:300] if text else type(exc).__name__


def open_backend(location: str | Path, create: bool, update_url: str | None = None, *,
                 read_only: bool = False, journal: str | Path | None = None, timeout: float | None = None) -> Backend:
    """The backend for ``location``: ":memory:", an ``http(s)://`` SPARQL query URL (writes go to
    ``update_url``, kept in ``journal`` while it is down), or a KB directory (Oxigraph; made
    when missing and ``create``)."""
    text = str(location)
    if text == MEMORY:
        return MemoryBackend()
    if text.startswith(("http://", "https://")):
        return RemoteBackend(text, update_url, journal, timeout)
    directory = Path(location)
    if not directory.exists():
        if not create:
            raise UserError(f"knowledge base {directory} does not exist (create it with create=True, or check the path)")
        directory.mkdir(parents=True)
    elif not directory.is_dir():
        raise UserError(f"knowledge base {directory} is not a directory")
    return OxigraphBackend(directory, create, read_only)


def _check_format(directory: Path, create: bool) -> bool:
    """Reads the store-format file and refuses what it cannot read; True for a new KB (no
    format file yet: the caller creates the store, then :func:`_write_format`)."""
    path = directory / FORMAT_FILE
    if not path.exists():
        # a KB whose creation was cut short (killed) holds at most its lock, a store and a temporary format file
        others = [p.name for p in directory.iterdir() if p.name not in ("LOCK", STORE_DIR, FORMAT_FILE + ".tmp")]
        if others or ((directory / STORE_DIR).exists() and not create):
            raise UserError(
                f"{directory} is not a bt-robot knowledge base (no {FORMAT_FILE} file, but it holds "
                f"{', '.join(sorted(others or [STORE_DIR])[:5])}): give an empty or new directory, or the KB's own directory"
            )
        if not create:
            raise UserError(f"{directory} holds no knowledge base (open it with create=True to make one)")
        return True
    try:
        info = json.loads(path.read_text())
        version = int(info["version"])
    except (ValueError, KeyError, TypeError):
        raise UserError(f"{path}: unreadable store-format file (expected JSON with a 'version'); "
                        "the directory is not a KB this version of bt-robot can open") from None
    if info.get("format") != "bt-robot-kb" or version != FORMAT_VERSION:
        raise UserError(
            f"knowledge base {directory} has store format {info.get('format')} version {version}; this bt-robot "
            f"reads version {FORMAT_VERSION}. Open it with the bt-robot that wrote it and export it "
            "(KnowledgeBase.export_tsv / a TriG dump), then import that into a new KB"
        )
    return False


def _write_format(directory: Path) -> None:
    from bt_robot.atomic import write_text

    write_text(directory / FORMAT_FILE, json.dumps({"format": "bt-robot-kb", "version": FORMAT_VERSION,
                                                    "store": "oxigraph", "pyoxigraph": ox.__version__}) + "\n")
