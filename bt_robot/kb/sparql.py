"""SPARQL text as a user gives it: which form it is (:func:`sparql_form`), whether it may run
read-only (:func:`refuse_unless_query`), and the wording of a malformed query's error, with its
line, column and a caret, from rdflib's parser (:func:`parse_or_raise`) or Oxigraph's
(:func:`oxigraph_syntax`)."""

from __future__ import annotations

import re

from bt_robot.errors import UserError, closest

QUERY_FORMS = ("SELECT", "ASK", "CONSTRUCT", "DESCRIBE")
"""The forms that read (every other form is an update)."""
UPDATE_VERBS = r"INSERT|DELETE|LOAD|CLEAR|CREATE|DROP|COPY|MOVE|ADD|WITH"
"""The first keywords of a SPARQL Update."""


def sparql_form(text: str) -> str:
    """The first keyword after the prologue: SELECT, ASK, CONSTRUCT, DESCRIBE, or an update verb."""
    body = re.sub(r"(^|\s)#[^\n]*", r"\1", text)
    prologue = re.compile(r"^\s*(PREFIX\s+[A-Za-z0-9_\-.]*:\s*<[^>]*>|BASE\s*<[^>]*>)", re.I)
    while True:
        stripped = prologue.sub("", body, count=1)
        if stripped == body:
            break
        body = stripped
    m = re.match(r"\s*([A-Za-z]+)", body)
    if not m:
        start = body.strip()
        if not start:
            raise UserError("empty SPARQL text: expected SELECT, ASK, CONSTRUCT, DESCRIBE or an update")
        raise UserError(f"the SPARQL text starts with {start[:30]!r}, not a query form: expected SELECT, ASK, "
                        "CONSTRUCT, DESCRIBE or an update")
    return m.group(1).upper()


def refuse_unknown_form(form: str) -> None:
    """A UserError unless ``form`` (:func:`sparql_form`) is a query form or an update verb."""
    if form not in QUERY_FORMS and not re.fullmatch(UPDATE_VERBS, form):
        hint = closest(form, QUERY_FORMS)
        raise UserError(f"{form!r} is not a SPARQL query form" + (f" (did you mean {hint[0]}?)" if hint else "")
                        + ": expected SELECT, ASK, CONSTRUCT or DESCRIBE (or, with --write, an "
                        "update such as INSERT DATA)")


def refuse_unless_query(form: str) -> None:
    """A UserError unless ``form`` (:func:`sparql_form`) is SELECT, ASK, CONSTRUCT or DESCRIBE:
    an update is refused as one (read-only unless asked to write), anything else as a typo."""
    if form in QUERY_FORMS:
        return
    refuse_unknown_form(form)
    raise UserError(f"this is a SPARQL Update ({form}); the knowledge base is read-only here "
                    "unless you ask to write (--write / write=True)")


def parse_or_raise(text: str, update: bool) -> None:
    """Parses with rdflib's SPARQL parser; a parse error becomes a UserError with its position."""
    from pyparsing import ParseException
    from rdflib.plugins.sparql.parser import parseQuery, parseUpdate

    try:
        (parseUpdate if update else parseQuery)(text)
    except ParseException as exc:
        raise UserError(f"malformed SPARQL {'update' if update else 'query'} at line {exc.lineno}, "
                        f"column {exc.col}: {exc.msg}\n  {exc.line}\n  {' ' * (exc.col - 1)}^") from None


def oxigraph_syntax(what: str, text: str, exc: SyntaxError) -> str:
    """Oxigraph's parser message ('error at 1:26: expected ...') with the line and a caret."""
    msg = str(exc)
    if len(msg) > 240:
        msg = msg[:240].rsplit(",", 1)[0] + ", ..."
    m = re.search(r"(\d+):(\d+)", msg)
    if not m:
        return f"malformed SPARQL {what}: {msg}"
    line, col = int(m.group(1)), int(m.group(2))
    lines = text.splitlines() or [""]
    src = lines[line - 1] if 0 < line <= len(lines) else ""
    return f"malformed SPARQL {what} at line {line}, column {col}: {msg}\n  {src}\n  {' ' * max(col - 1, 0)}^"


__all__ = ["QUERY_FORMS", "UPDATE_VERBS", "oxigraph_syntax", "parse_or_raise", "refuse_unknown_form", "refuse_unless_query",
           "sparql_form"]
