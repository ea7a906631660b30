"""Limits on a SPARQL text someone typed (``bt-robot sparql``, the page's SPARQL box), checked
before any SPARQL engine sees it, and a time limit on running it.

* size: at most :data:`MAX_QUERY_CHARS` characters;
* nesting: at most :data:`MAX_NESTING` open ``{ ( [`` at once (pyoxigraph's parser recurses
  per level and ends the process with a segfault at a few thousand);
* ``SERVICE`` (a query to another endpoint) and ``LOAD`` (a fetch of a URL or file) only when
  the caller allows them (``--allow-remote``); never from the page;
* time: :func:`run_limited` returns the result or raises :class:`QueryTimeout` after the limit.

The scan knows SPARQL's strings (``"..."``, ``'...'``, long forms), IRIs (``<...>``), comments,
variables and prefixed names, so a brace in a string or ``?service`` are not counted.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable
from typing import TypeVar

from bt_robot.errors import UserError

MAX_QUERY_CHARS = 64 * 1024
MAX_NESTING = 64
QUERY_SECONDS = 30.0
REMOTE_KEYWORDS = ("SERVICE", "LOAD")

_IRI = re.compile(r'<[^<>"{}|^`\\\x00-\x20]*>')
_WORD = re.compile(r"[?$][A-Za-z0-9_\u00b7-\uffff]*|[A-Za-z_][A-Za-z0-9_\-]*(?::[A-Za-z0-9_\-.%\\]*)?|:[A-Za-z0-9_\-.%\\]*")
_OPEN, _CLOSE = "{([", "})]"

T = TypeVar("T")


class QueryTimeout(UserError):
    """A query that did not finish within its time limit."""


def _line_col(text: str, i: int) -> str:
    line = text.count("\n", 0, i) + 1
    col = i - (text.rfind("\n", 0, i) + 1) + 1
    return f"line {line}, column {col}"


def check_query_text(text: str, *, allow_remote: bool = False, max_chars: int = MAX_QUERY_CHARS,
                     max_nesting: int = MAX_NESTING) -> None:
    """Raises :class:`UserError` (one line, with where) when ``text`` breaks a limit."""
    if not isinstance(text, str):
        raise UserError(f"a SPARQL text must be a string, got {type(text).__name__}")
    if len(text) > max_chars:
        raise UserError(f"the SPARQL text has {len(text):,} characters; at most {max_chars:,} are accepted")
    if "\x00" in text:
        raise UserError(f"the SPARQL text holds a NUL character at {_line_col(text, text.index(chr(0)))}")
    depth = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j + 1
        elif c in "\"'":
            quote = c * 3 if text.startswith(c * 3, i) else c
            j = i + len(quote)
            while j < n and not text.startswith(quote, j):
                j += 2 if text[j] == "\\" else 1
            i = j + len(quote)
        elif c == "<":
            m = _IRI.match(text, i)
            i = m.end() if m else i + 1
        elif c in _OPEN:
            depth += 1
            if depth > max_nesting:
                raise UserError(f"the SPARQL text nests {{ ( [ deeper than {max_nesting} levels at "
                                f"{_line_col(text, i)}; write it flatter")
            i += 1
        elif c in _CLOSE:
            depth = max(depth - 1, 0)
            i += 1
        elif c.isalpha() or c in "?$:_":
            m = _WORD.match(text, i)
            if not m:
                i += 1
                continue
            word = m.group(0)
            if not allow_remote and word.upper() in REMOTE_KEYWORDS:
                raise UserError(f"{word.upper()} at {_line_col(text, i)} reaches outside this knowledge base; "
                                "it is refused unless allowed (bt-robot sparql --allow-remote)")
            i = m.end()
        else:
            i += 1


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


class PageQueries:
    """Read-only queries typed into the live page: the limits above, no SERVICE / LOAD, at most
    :data:`PAGE_MAX_ROWS` rows, an answer within :data:`PAGE_QUERY_SECONDS`, and one at a time
    (a query still running past its limit keeps the next one out until it ends, so a visitor
    cannot pile up work). On Oxigraph a read takes no KB lock, so the robot writes on meanwhile.
    Returns the result as a text table, or ``error: ...``."""

    def __init__(self, kb, seconds: float = PAGE_QUERY_SECONDS, max_rows: int = PAGE_MAX_ROWS) -> None:
        self.kb = kb
        self.seconds = seconds
        self.max_rows = max_rows
        self._busy = threading.Lock()

    def __call__(self, text: str) -> str:
        """Runs one query typed into the page: its rows as a text table, or ``error: ...``."""
        import time

        try:
            check_query_text(text, allow_remote=False)
        except UserError as exc:
            return f"error: {exc}"
        if not self._busy.acquire(blocking=False):
            return "error: the page's previous query is still running; try again when it has ended"
        deadline = time.monotonic() + self.seconds
        box: dict = {}
        done = threading.Event()

        def work() -> None:
            try:
                box["text"] = self.kb.query(text, write=False, max_rows=self.max_rows, deadline=deadline).to_table()
            except UserError as exc:
                box["text"] = f"error: {exc}"
            except Exception as exc:  # noqa: BLE001 - the page shows it; the robot goes on
                box["text"] = f"error: {type(exc).__name__}: {exc}"
            finally:
                self._busy.release()
                done.set()

        threading.Thread(target=work, name="bt-robot-page-query", daemon=True).start()
        if not done.wait(self.seconds + 0.5):
            return (f"error: the query did not finish within {self.seconds:g} s; it is left to end by itself "
                    "(no other page query runs until then): add a LIMIT or narrow its patterns")
        return box["text"]
