"""The one reader of ``head<TAB>relation<TAB>tail`` files (THOR_U's format), for the KGE library
and the knowledge base alike."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from bt_robot.errors import DataFileError

Triple = tuple[str, str, str]


def read_tsv(path: str | Path) -> list[tuple[int, Triple]]:
    """(line number, triple) for each triple line; blank lines and ``#`` comments are skipped.

    Raises :class:`DataFileError` (file:line) for a missing or non-UTF-8 file, a wrong column
    count or an empty field. Fields are stripped of surrounding spaces.
    """
    p = Path(path)
    if not p.is_file():
        raise DataFileError(p, None, "no such file (expected a TSV of head<TAB>relation<TAB>tail)")
    from bt_robot.capped import DATA_BYTES, read_bytes

    try:
        text = read_bytes(p, DATA_BYTES, "TSV file").decode("utf-8")  # no newline translation: a lone "\r" ends no line
    except UnicodeDecodeError as exc:
        raise DataFileError(p, None, f"not UTF-8 text ({exc.reason})") from None
    text = text.removeprefix("\ufeff")  # a byte-order mark is not part of the first head
    out: list[tuple[int, Triple]] = []
    # lines end at "\n" only: str.splitlines() would also split at U+2028, U+0085, form feeds...
    # inside a field, and every later line number would be off
    for lineno, line in enumerate(text.split("\n"), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cols = line.rstrip("\r\n").split("\t")
        if len(cols) != 3:
            raise DataFileError(
                p, lineno, f"expected 3 tab-separated columns (head, relation, tail), found {len(cols)}: {line[:80]!r}"
            )
        h, r, t = (c.strip() for c in cols)
        if not (h and r and t):
            raise DataFileError(p, lineno, f"empty head, relation or tail: {line[:80]!r}")
        out.append((lineno, (h, r, t)))
    return out


def write_tsv(path: str | Path, triples: Iterable[Triple]) -> int:
    """Writes ``triples`` one a line, atomically (a temporary file renamed over ``path``);
    returns how many."""
    from bt_robot.atomic import write_lines

    return write_lines(path, (f"{h}\t{r}\t{t}" for h, r, t in triples))
