"""A process wall for SPARQL someone typed: a worker process (``python -m bt_robot.kb.sandbox``)
that checks a query (:func:`bt_robot.kb.safety.check_query_text`) and runs it on an Oxigraph
store it opens read-only, answering over a pipe, one JSON line per request.

If the query ends the worker (a crash in the parser or the engine), its caller gets a one-line
error and the next query starts a new worker; past its time limit the worker is killed, so the
query is stopped, not left running. The caller's process is never the one that runs the query.
"""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

from rdflib import BNode, Literal, URIRef

from bt_robot.errors import UserError
from bt_robot.kb.results import QueryResult

START_SECONDS = 60.0
"""How long a new worker may take to import its libraries and say it is ready."""
MAX_ANSWER_BYTES = 64 * 1024 * 1024
"""The largest answer line read from the worker."""


def _term(t: object) -> list | None:
    if t is None:
        return None
    if isinstance(t, URIRef):
        return ["u", str(t)]
    if isinstance(t, BNode):
        return ["b", str(t)]
    if isinstance(t, Literal):
        return ["l", str(t), t.language or "", str(t.datatype or "")]
    return ["l", str(t), "", ""]


def _unterm(v: list | None) -> object:
    if v is None:
        return None
    if v[0] == "u":
        return URIRef(v[1])
    if v[0] == "b":
        return BNode(v[1])
    return Literal(v[1], lang=v[2] or None, datatype=URIRef(v[3]) if v[3] else None)


def encode(result: QueryResult) -> dict:
    """A :class:`QueryResult` as JSON-ready data."""
    return {"kind": result.kind, "vars": result.vars, "boolean": result.boolean, "cut": result.cut,
            "rows": [[_term(t) for t in row] for row in result.rows]}


def decode(data: dict) -> QueryResult:
    """The :class:`QueryResult` that :func:`encode` gave."""
    return QueryResult(data["kind"], list(data["vars"]), [tuple(_unterm(t) for t in row) for row in data["rows"]],
                       data["boolean"], data["cut"])


class WorkerDied(UserError):
    """The query ended the process that ran it; nothing else was harmed."""


class QueryWorker:
    """The caller's side of the wall: starts the worker when first asked, sends it one query at a
    time, kills it past the time limit, and starts a new one after it died or was killed."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._lock = threading.Lock()
        self._buffer = b""

    def _start(self) -> subprocess.Popen:
        env = dict(os.environ)
        env["PYTHONFAULTHANDLER"] = ""
        proc = subprocess.Popen([sys.executable, "-m", "bt_robot.kb.sandbox"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, close_fds=True, env=env,
                                start_new_session=True)
        self._proc, self._buffer = proc, b""
        if self._read_line(time.monotonic() + START_SECONDS) != b"ready":
            self.stop()
            raise UserError("the SPARQL worker process did not start; the query was not run")
        return proc

    def _read_line(self, deadline: float) -> bytes | None:
        """The worker's next line; None at the deadline or when it ended."""
        proc = self._proc
        assert proc is not None and proc.stdout is not None
        fd = proc.stdout.fileno()
        while b"\n" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([fd], [], [], left)
            if not ready:
                continue
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return None
            self._buffer += chunk
            if len(self._buffer) > MAX_ANSWER_BYTES:
                return None
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line

    def stop(self) -> None:
        """Kills the worker (if one runs) and waits for it."""
        proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
        if proc is not None:
            proc.wait()
            for f in (proc.stdin, proc.stdout):
                if f is not None:
                    f.close()

    def run(self, store: str | Path, text: str, *, seconds: float, max_rows: int | None,
            allow_remote: bool = False) -> QueryResult:
        """Checks and runs the read-only query ``text`` on the Oxigraph store directory ``store``
        in the worker: its result, or a :class:`UserError` (its own check, a malformed query, a
        time limit past, or the worker's death)."""
        from bt_robot.kb.safety import QueryTimeout

        with self._lock:
            proc = self._proc if self._proc is not None and self._proc.poll() is None else self._start()
            assert proc.stdin is not None
            request = {"store": str(store), "text": text, "seconds": seconds, "max_rows": max_rows,
                       "allow_remote": allow_remote}
            try:
                proc.stdin.write(json.dumps(request).encode() + b"\n")
                proc.stdin.flush()
            except BrokenPipeError:
                self.stop()
                raise WorkerDied("the SPARQL worker process had ended; the query was not run (try again)") from None
            deadline = time.monotonic() + seconds + 1.0
            line = self._read_line(deadline)
            if line is None:
                died = proc.poll()
                if died is None and time.monotonic() < deadline:  # its output ended before the limit: it is
                    try:  # dying (a killed process's pipes close before it can be waited for)
                        died = proc.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        pass
                self.stop()
                if died is None:  # still running: past its limit, now killed
                    raise QueryTimeout(f"the query did not finish within {seconds:g} s and was stopped; "
                                       "add a LIMIT or narrow its patterns")
                how = f"signal {signal.Signals(-died).name}" if died < 0 else f"exit code {died}"
                raise WorkerDied(f"the query ended the process that ran it ({how}); it was not answered, and "
                                 "nothing else was harmed: write it another way")
            answer = json.loads(line)
            if "error" in answer:
                raise UserError(answer["error"])
            return decode(answer["result"])


# ---- the worker's side -------------------------------------------------------------------------
class _Stores:
    """The worker's one open store, reopened when another directory is asked for."""

    def __init__(self) -> None:
        self.path: str | None = None
        self.dataset: Any = None

    def get(self, path: str):
        import pyoxigraph as ox
        from oxrdflib import OxigraphStore
        from rdflib import Dataset

        from bt_robot.kb.terms import ALL_PREFIXES

        if path != self.path:
            self.dataset = None
            try:
                store = ox.Store.read_only(path)
            except OSError as exc:
                raise UserError(f"the Oxigraph store {path} cannot be opened read-only: {str(exc)[:300]}") from None
            dataset = Dataset(store=OxigraphStore(store=store))
            for prefix, ns in ALL_PREFIXES.items():
                dataset.bind(prefix, ns, override=True, replace=True)
            self.path, self.dataset = path, dataset
        return self.dataset


def answer(request: dict, stores: _Stores) -> dict:
    """One request's answer: ``{"result": ...}`` or ``{"error": "..."}``."""
    from bt_robot.kb.results import from_rdflib
    from bt_robot.kb.safety import check_query_text
    from bt_robot.kb.sparql import oxigraph_syntax, refuse_unless_query, sparql_form

    text = request["text"]
    try:
        form = sparql_form(text)
        refuse_unless_query(form)
        check_query_text(text, allow_remote=bool(request.get("allow_remote")))
        dataset = stores.get(request["store"])
        deadline = time.monotonic() + float(request["seconds"])
        try:
            result = from_rdflib(dataset.query(text), form, request.get("max_rows"), deadline)
        except SyntaxError as exc:
            raise UserError(oxigraph_syntax("query", text, exc)) from None
        except (OSError, ValueError, TypeError, KeyError) as exc:  # the engine's evaluation errors
            raise UserError(f"query failed: {type(exc).__name__}: {str(exc)[:300]}") from None
        return {"result": encode(result)}
    except UserError as exc:
        return {"error": str(exc)}


def main() -> int:
    """The worker: one JSON request a line on stdin, one JSON answer a line on stdout."""
    import oxrdflib  # noqa: F401 - imported before "ready", so a query's time limit does not pay for it
    import pyoxigraph  # noqa: F401
    from rdflib.plugins.sparql import parser  # noqa: F401

    from bt_robot.kb import safety  # noqa: F401

    stores = _Stores()
    out = sys.stdout.buffer
    out.write(b"ready\n")
    out.flush()
    for line in sys.stdin.buffer:
        reply = answer(json.loads(line), stores)
        out.write(json.dumps(reply).encode() + b"\n")
        out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
