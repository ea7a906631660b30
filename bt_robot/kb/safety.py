r"""Limits on a SPARQL text someone typed (``bt-robot sparql``, the page's SPARQL box), checked
before any SPARQL engine sees it, and a time limit on running it.

* size: at most :data:`MAX_QUERY_CHARS` characters, and no NUL;
* nesting: at most :data:`MAX_NESTING` open ``{ ( [`` at once under any reading of the text
  (:func:`bt_robot.kb.guard.nesting_depth`, a scan without recursion that follows every way an
  ambiguous ``<`` or ``\`` may be read): pyoxigraph's parser recurses per level and ends the
  process with a segfault at a few thousand;
* a parse by rdflib's SPARQL parser (:func:`bt_robot.kb.guard.parse_tree`): a text it cannot
  parse is refused with its position, and ``SERVICE`` (a query to another endpoint) and ``LOAD``
  (a fetch of a URL or file) found in its parse tree are refused unless the caller allows them
  (``--allow-remote``); never from the page;
* time: :func:`run_limited` returns the result or raises :class:`QueryTimeout` after the limit.

The page's queries, and the CLI's read-only queries on a store on disk, run in a worker process
(:mod:`bt_robot.kb.sandbox`) on a read-only store, so a crash cannot take the robot with it.
"""

from __future__ import annotations

import itertools
import os
import shutil
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from bt_robot.errors import UserError
from bt_robot.kb.guard import line_col, nesting_depth, parse_tree, remote_operations

MAX_QUERY_CHARS = 64 * 1024
MAX_NESTING = 64
QUERY_SECONDS = 30.0
REMOTE_KEYWORDS = ("SERVICE", "LOAD")

T = TypeVar("T")


class QueryTimeout(UserError):
    """A query that did not finish within its time limit."""


def check_text_limits(text: str, *, max_chars: int = MAX_QUERY_CHARS, max_nesting: int = MAX_NESTING) -> None:
    """The checks that need no parser (size, NUL, nesting): a :class:`UserError` (one line, with
    where) when ``text`` breaks one."""
    if not isinstance(text, str):
        raise UserError(f"a SPARQL text must be a string, got {type(text).__name__}")
    if len(text) > max_chars:
        raise UserError(f"the SPARQL text has {len(text):,} characters; at most {max_chars:,} are accepted")
    if "\x00" in text:
        raise UserError(f"the SPARQL text holds a NUL character at {line_col(text, text.index(chr(0)))}")
    depth, where = nesting_depth(text, stop_above=max_nesting)
    if depth > max_nesting:
        raise UserError(f"the SPARQL text nests {{ ( [ deeper than {max_nesting} levels at "
                        f"{line_col(text, where)}; write it flatter")


def check_query_text(text: str, *, allow_remote: bool = False, max_chars: int = MAX_QUERY_CHARS,
                     max_nesting: int = MAX_NESTING) -> None:
    """Raises :class:`UserError` (one line, with where) when ``text`` breaks a limit
    (:func:`check_text_limits`), cannot be parsed, or holds SERVICE / LOAD not allowed."""
    from bt_robot.kb.sparql import QUERY_FORMS, refuse_unknown_form, sparql_form

    check_text_limits(text, max_chars=max_chars, max_nesting=max_nesting)
    form = sparql_form(text)
    refuse_unknown_form(form)
    tree = parse_tree(text, update=form not in QUERY_FORMS)
    found = remote_operations(tree)
    if found and not allow_remote:
        raise UserError(f"{found[0]} reaches outside this knowledge base; "
                        "it is refused unless allowed (bt-robot sparql --allow-remote)")


def run_limited(fn: Callable[[], T], seconds: float = QUERY_SECONDS, what: str = "the query") -> T:
    """``fn()`` in a worker thread; its result, its exception, or :class:`QueryTimeout` after
    ``seconds`` (the thread is left to end by itself: a query cannot be stopped from outside,
    so callers that go on running give it a deadline of its own as well)."""
    box: dict = {}
    done = threading.Event()

    def work() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            box["error"] = exc
        finally:
            done.set()

    threading.Thread(target=work, name="bt-robot-query", daemon=True).start()
    if not done.wait(seconds):
        raise QueryTimeout(f"{what} did not finish within {seconds:g} s; add a LIMIT or narrow its patterns"
                           " (bt-robot sparql --timeout S sets the limit)")
    if "error" in box:
        raise box["error"]
    return box["value"]


PAGE_QUERY_SECONDS = 10.0
PAGE_MAX_ROWS = 200


def _remove_stale_snapshots(directory: Path) -> None:
    """Removes page-query snapshots left in a KB directory by a process that is gone (killed mid-query)."""
    for path in directory.glob(".page-query-*"):
        try:
            pid = int(path.name.split("-")[2])
            os.kill(pid, 0)
        except (ValueError, IndexError, ProcessLookupError):
            shutil.rmtree(path, ignore_errors=True)
        except PermissionError:  # a live process of another user
            pass


class PageQueries:
    """Read-only queries typed into the live page: the limits above, no SERVICE / LOAD, at most
    :data:`PAGE_MAX_ROWS` rows, an answer within :data:`PAGE_QUERY_SECONDS`, and one at a time.
    On Oxigraph each query runs in a worker process (:class:`~bt_robot.kb.sandbox.QueryWorker`)
    on a snapshot of the store taken for it (:meth:`KnowledgeBase.snapshot`, a RocksDB checkpoint
    of hard links): a query that crashes the worker, or is killed past its limit, leaves the
    robot running and writing. Returns the result as a text table, or ``error: ...``."""

    _names = itertools.count()

    def __init__(self, kb, seconds: float = PAGE_QUERY_SECONDS, max_rows: int = PAGE_MAX_ROWS) -> None:
        from bt_robot.kb.sandbox import QueryWorker

        self.kb = kb
        self.seconds = seconds
        self.max_rows = max_rows
        self._busy = threading.Lock()
        self.worker = QueryWorker()
        if kb.store_directory is not None:
            _remove_stale_snapshots(Path(kb.location))

    def __call__(self, text: str) -> str:
        """Runs one query typed into the page: its rows as a text table, or ``error: ...``."""
        try:
            check_text_limits(text)
        except UserError as exc:
            return f"error: {exc}"
        if not self._busy.acquire(blocking=False):
            return "error: the page's previous query is still running; try again when it has ended"
        try:
            if self.kb.store_directory is not None:
                return self._walled(text)
            return self._in_process(text)
        except UserError as exc:
            return f"error: {exc}"
        finally:
            self._busy.release()

    def _walled(self, text: str) -> str:
        base = Path(self.kb.location)
        snapshot = base / f".page-query-{os.getpid()}-{next(self._names)}"
        self.kb.snapshot(snapshot)
        try:
            return self.worker.run(snapshot, text, seconds=self.seconds, max_rows=self.max_rows).to_table()
        finally:
            shutil.rmtree(snapshot, ignore_errors=True)

    def _in_process(self, text: str) -> str:
        """A KB in memory or at an endpoint: the rdflib parser's checks, then the query in a thread."""
        import time

        check_query_text(text, allow_remote=False)
        deadline = time.monotonic() + self.seconds
        result = run_limited(lambda: self.kb.query(text, write=False, max_rows=self.max_rows, deadline=deadline),
                             self.seconds + 0.5, what="the query")
        return result.to_table()

    def close(self) -> None:
        """Stops the worker process."""
        self.worker.stop()
