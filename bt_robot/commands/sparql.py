"""``bt-robot sparql``: run any SPARQL query against a run's knowledge base."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "sparql"
HELP = "run a SPARQL SELECT/ASK/CONSTRUCT/DESCRIBE against a run's knowledge base (read-only unless --write)"
DESCRIPTION = (
    "Runs a SPARQL 1.1 query against the knowledge base of a run (RUN_DIR/kb) or a KB directory, "
    "or an http(s):// SPARQL endpoint, and prints a table (IRIs shortened to keys), JSON "
    "(SPARQL results JSON) or CSV. Updates (INSERT/DELETE...) need --write. Graphs: "
    "<https://w3id.org/bt-robot/graph/prior>, .../graph/session/N, .../graph/current. "
    "Prefixes bt: ent: inst: sosa: prov: g: rdf: rdfs: xsd: are predeclared."
)


MAX_TIMEOUT = 24 * 3600.0
"""The longest --timeout taken (a day)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot sparql``."""
    parser.add_argument("kb", metavar="RUN_DIR_OR_KB_DIR", help="a run directory (holding kb/), a KB directory, or an http(s):// query URL")
    parser.add_argument("query", nargs="?", help="the SPARQL text (or use -f)")
    parser.add_argument("-f", "--file", type=Path, help="read the SPARQL text from this file ('-' for stdin)")
    parser.add_argument("--format", choices=("table", "json", "csv"), default="table", help="output format (default: table)")
    parser.add_argument("--write", action="store_true", help="allow SPARQL Update (INSERT / DELETE / ...)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="allow SERVICE (a query to another endpoint) and LOAD (a fetch of a URL or file)")
    from bt_robot.commands._bounds import integer, number

    parser.add_argument("--timeout", type=number(0.0, MAX_TIMEOUT, above=True), default=30.0, help="seconds the query may take (default 30)")
    parser.add_argument("--max-rows", type=integer(1, 10_000_000), default=10_000,
                        help="print at most this many rows, and say so when there were more (default 10000)")


INTERMIXED = True  # options may come between or after the positionals: sparql RUN --format csv "SELECT ..."


def resolve_kb(path: str) -> str:
    """A run directory (``RUN/kb``), a KB directory, or a URL -> what KnowledgeBase.open takes."""
    from bt_robot.errors import UserError
    from bt_robot.kb.store import FORMAT_FILE

    if path.startswith(("http://", "https://")):
        return path
    p = Path(path)
    if (p / "kb" / FORMAT_FILE).exists():
        return str(p / "kb")
    if (p / FORMAT_FILE).exists():
        return str(p)
    if not p.exists():
        raise UserError(f"{p}: no such directory (give a run directory holding kb/, or a KB directory)")
    raise UserError(f"{p} holds no knowledge base: expected {p / 'kb' / FORMAT_FILE} (a run directory) "
                    f"or {p / FORMAT_FILE} (a KB directory)")


def read_query(args: argparse.Namespace) -> str:
    """The SPARQL text: the positional one, or ``-f``'s file (``-`` for stdin)."""
    from bt_robot.errors import UserError

    if args.file is not None and args.query is not None:
        raise UserError("give the query either as text or with -f, not both")
    if args.file is not None:
        if str(args.file) == "-":
            return sys.stdin.read(4 * 64 * 1024 + 1)  # past the size limit is enough to refuse it
        if not args.file.exists():
            raise UserError(f"{args.file}: no such file")
        if not args.file.is_file():
            raise UserError(f"{args.file}: not a file (give a file holding the SPARQL text)")
        from bt_robot.capped import read_text
        from bt_robot.kb.safety import MAX_QUERY_CHARS

        return read_text(args.file, 4 * MAX_QUERY_CHARS, "SPARQL file")
    if args.query is None:
        raise UserError('no query: give it as text (bt-robot sparql RUN "SELECT ...") or with -f query.rq')
    return args.query


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot sparql``; the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.safety import check_query_text, check_text_limits
    from bt_robot.kb.sparql import refuse_unless_query, sparql_form

    if not 0 < args.timeout <= MAX_TIMEOUT:  # also refuses nan
        raise UserError(f"--timeout {args.timeout}: give a number of seconds above 0 and at most {MAX_TIMEOUT:g}")
    if args.max_rows < 1:
        raise UserError(f"--max-rows {args.max_rows}: give a number of rows of at least 1")
    text = read_query(args)
    check_text_limits(text)  # before any parser sees it
    if not args.write:  # an update without --write is refused before the KB (or an endpoint) is opened
        refuse_unless_query(sparql_form(text))
    location = resolve_kb(args.kb)
    remote = location.startswith(("http://", "https://"))
    kb = KnowledgeBase.open(location, create=False, read_only=not args.write and not remote,
                            timeout=args.timeout if remote else None)
    try:
        if kb.store_directory is not None and not args.write:
            result = _walled(kb.store_directory, text, args)
        else:
            check_query_text(text, allow_remote=args.allow_remote)
            result = _in_process(kb, text, args)
    finally:
        kb.close()
    out = result.format(args.format)
    print(out, end="" if out.endswith("\n") else "\n")
    if result.cut and args.format != "table":
        print(f"bt-robot sparql: stopped: {result.cut}", file=sys.stderr)
    return 0


def _walled(store: Path, text: str, args: argparse.Namespace):
    """A read-only query on a store on disk: checked and run in a worker process (a crash there
    is a one-line error here; past the limit the worker is killed, so the query is stopped)."""
    from bt_robot.kb.sandbox import QueryWorker

    worker = QueryWorker()
    try:
        return worker.run(store, text, seconds=args.timeout, max_rows=args.max_rows, allow_remote=args.allow_remote)
    finally:
        worker.stop()


def _in_process(kb, text: str, args: argparse.Namespace):
    """An update (--write), or a query to an endpoint, in this process within the time limit."""
    import os
    import time

    from bt_robot.kb.safety import QueryTimeout, run_limited

    deadline = time.monotonic() + args.timeout
    try:
        return run_limited(lambda: kb.query(text, write=args.write, max_rows=args.max_rows, deadline=deadline),
                           args.timeout)
    except QueryTimeout as exc:
        # an update cannot be stopped from outside: say so and leave at once (Oxigraph applies an
        # update whole or not at all; a request to an endpoint ends with the process)
        print(f"bt-robot sparql: error: {exc}", file=sys.stderr, flush=True)
        sys.stdout.flush()
        kb.release_for_exit()
        os._exit(exc.exit_code)
