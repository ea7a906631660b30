r"""What a SPARQL text someone typed may hold, decided before the engine that runs it sees it.

Two steps, each of which cannot itself be overrun:

1. :func:`nesting_depth`: the deepest ``{ ( [`` nesting the text can have under *any* way of
   reading it, by a scan without recursion. SPARQL's tokens make a few characters ambiguous to
   a reader that does not parse: ``<`` opens an IRI in a pattern but is "less than" in a FILTER
   (and an IRI may hold ``# ' ( )``), and ``\`` escapes the next character in a prefixed name
   (``bt:a\'``). The scan follows every reading at once (a small automaton whose states are
   "code", "comment", "IRI", the four string forms and their escapes), keeps for each state the
   deepest nesting any reading reaches there, and returns the deepest of all. The reading the
   parser takes is one of them, so the figure is never below the parser's.
2. :func:`remote_operations`: with the depth bounded, rdflib's SPARQL parser (pyparsing, in a
   thread with a large stack) reads the text, and its parse tree is walked (without recursion)
   for ``SERVICE`` and ``LOAD``. A text rdflib cannot parse is refused with its position.
"""

from __future__ import annotations

import sys
import threading

from bt_robot.errors import UserError

_OPEN, _CLOSE = "{([", "})]"
_NOT_IN_IRI = frozenset('<"{}|^`')

# states of the scan ("code" after a character that no operand can end with: see _AFTER_OPERATOR)
_CODE, _COMMENT, _IRI, _ESC = "code", "comment", "iri", "code\\"
_CODE_OP = "code after an operator"
_AFTER_OPERATOR = frozenset("({[,;.=!&|+*/^")
r"""Characters after which a ``<`` cannot be "less than" (a binary operator needs an operand
before it, and no operand ends with one of these: not a variable, a literal, an IRI, a number, a
prefixed name, ``)``; a local name's escaped ``\(`` is read through the escape state, which leaves
plain code). So there a ``<`` whose next character can start an IRI opens an IRI only, and a ``#``
inside it is no comment (``FILTER(?o = <http://x/y#z>)`` reads as one reading, not two). ``-``,
``<``, ``>``, ``]``, ``)`` are left out: a local name may end with ``-``, ``<<`` opens a triple
term, and an IRI or ``)`` ends an operand."""
_S1, _S2, _L1, _L2 = "'", '"', "'''", '"""'


def _string_steps(state: str, c: str, depth: int) -> list[tuple[str, int]]:
    r"""One character inside a string (``state`` with or without its escape mark ``\``, and for
    a long string the closing quotes seen so far as a suffix count ``:n``)."""
    base, _, rest = state.partition(":")
    if base.endswith("\\"):  # the character after a backslash is part of the string
        return [(base[:-1] + ":0", depth)]
    seen = int(rest or 0)
    quote = base[0]
    if c == "\\":
        return [(base + "\\:0", depth)]
    if len(base) == 1:  # a short string: ends at its quote; a line break is not allowed in it
        if c == quote:
            return [(_CODE, depth)]
        if c in "\r\n":
            return []
        return [(base + ":0", depth)]
    if c == quote:
        return [(_CODE, depth)] if seen == 2 else [(f"{base}:{seen + 1}", depth)]
    return [(base + ":0", depth)]


def _code_steps(c: str, depth: int, nxt: str, after_operator: bool = False) -> list[tuple[str, int]]:
    """One character of code; ``nxt`` is the following one (for an IRI's first character);
    ``after_operator``: the last character that was not white space is one of :data:`_AFTER_OPERATOR`."""
    if c in _OPEN:
        return [(_CODE_OP, depth + 1)]
    if c in _CLOSE:
        return [(_CODE, max(depth - 1, 0))]
    if c == "#":
        return [(_COMMENT, depth)]
    if c in "'\"":
        # ''' or """ opens a long string; '' is an empty one: both are followed, the opener decides
        return [(c + ":0", depth), (c * 3 + ":-2", depth)]
    if c == "<":  # an IRI, or "less than": both are followed (after an operator, an IRI only)
        if nxt and nxt not in _NOT_IN_IRI and nxt > " ":  # '<>' (the base IRI) included
            return [(_IRI, depth)] if after_operator else [(_CODE, depth), (_IRI, depth)]
        return [(_CODE, depth)]
    if c == "\\":  # an escape in a prefixed name's local part, or a stray backslash
        return [(_ESC, depth), (_CODE, depth)]
    if c in _AFTER_OPERATOR:
        return [(_CODE_OP, depth)]
    if c <= " " and after_operator:  # white space keeps what came before it
        return [(_CODE_OP, depth)]
    return [(_CODE, depth)]


def nesting_depth(text: str, stop_above: int | None = None) -> tuple[int, int]:
    """The deepest ``{ ( [`` nesting of ``text`` under any reading of its ambiguous characters,
    and the offset where it is first reached (with ``stop_above``: the first offset where some
    reading goes deeper than that, and the scan stops there). Linear in the text; no recursion."""
    states: dict[str, int] = {_CODE: 0}
    best, where = 0, 0
    n = len(text)
    for i, c in enumerate(text):
        nxt = text[i + 1] if i + 1 < n else ""
        new: dict[str, int] = {}
        for state, depth in states.items():
            if state == _CODE or state == _CODE_OP:
                steps = _code_steps(c, depth, nxt, state == _CODE_OP)
            elif state == _ESC:
                steps = [(_CODE, depth)]
            elif state == _COMMENT:
                steps = [(_CODE, depth)] if c in "\r\n" else [(_COMMENT, depth)]
            elif state == _IRI:
                if c == ">":
                    steps = [(_CODE, depth)]
                elif c in _NOT_IN_IRI or c <= " ":
                    steps = []
                else:
                    steps = [(_IRI, depth)]
            elif ":-" in state:  # a quote that may open a long string: the second and third quote
                base, _, left = state.partition(":-")
                if c == base[0]:
                    steps = [(base + ":0", depth)] if left == "1" else [(f"{base}:-1", depth)]
                else:
                    steps = []  # not a long string after all (the short reading goes on)
            else:
                steps = _string_steps(state, c, depth)
            for s, d in steps:
                if d > new.get(s, -1):
                    new[s] = d
                if d > best:
                    best, where = d, i
        if stop_above is not None and best > stop_above:
            break
        # every reading ended (a malformed text): go on as code, keeping the deepest level reached
        states = new or {_CODE: max(states.values())}
    return best, where


def line_col(text: str, i: int) -> str:
    """``line L, column C`` of offset ``i`` in ``text``."""
    line = text.count("\n", 0, i) + 1
    col = i - (text.rfind("\n", 0, i) + 1) + 1
    return f"line {line}, column {col}"


REMOTE_NODES = {"ServiceGraphPattern": "SERVICE", "Load": "LOAD"}
PARSER_STACK_BYTES = 256 * 1024 * 1024
PARSER_RECURSION = 50_000
_parse_lock = threading.Lock()


def parse_tree(text: str, update: bool) -> object:
    """rdflib's parse of ``text`` (a query, or an update when ``update``), run in a thread with a
    large stack and recursion limit (pyparsing recurses about 40 frames per nesting level): the
    tree, or a :class:`UserError` with the parser's position. Only for a text whose nesting
    :func:`nesting_depth` has bounded."""
    from pyparsing import ParseException
    from rdflib.plugins.sparql.parser import parseQuery, parseUpdate

    box: dict = {}

    def work() -> None:
        try:
            box["tree"] = (parseUpdate if update else parseQuery)(text)
        except ParseException as exc:
            box["error"] = UserError(f"malformed SPARQL {'update' if update else 'query'} at line {exc.lineno}, "
                                     f"column {exc.col}: {exc.msg}\n  {exc.line}\n  {' ' * (exc.col - 1)}^")
        except RecursionError:
            box["error"] = UserError("the SPARQL text nests too deeply for the parser; write it flatter")

    with _parse_lock:
        old_limit, old_stack = sys.getrecursionlimit(), threading.stack_size()
        try:
            threading.stack_size(PARSER_STACK_BYTES)
            sys.setrecursionlimit(max(old_limit, PARSER_RECURSION))
            worker = threading.Thread(target=work, name="bt-robot-sparql-parse", daemon=True)
            worker.start()
        finally:
            threading.stack_size(old_stack)
        worker.join()
        sys.setrecursionlimit(old_limit)
    if "error" in box:
        raise box["error"]
    return box["tree"]


def remote_operations(tree: object) -> list[str]:
    """``SERVICE`` / ``LOAD`` operations in an rdflib parse tree (walked with a stack, not recursion)."""
    from pyparsing import ParseResults
    from rdflib.plugins.sparql.parserutils import CompValue

    found: list[str] = []
    todo = [tree]
    while todo:
        node = todo.pop()
        if isinstance(node, CompValue):
            if node.name in REMOTE_NODES:
                found.append(REMOTE_NODES[node.name])
            todo.extend(node.values())
        elif isinstance(node, dict):
            todo.extend(node.values())
        elif isinstance(node, (list, tuple, ParseResults)):
            todo.extend(node)
    return found


__all__ = ["line_col", "nesting_depth", "parse_tree", "remote_operations"]
