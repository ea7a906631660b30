"""Errors a user can act on.

Every error that reaches the command line is a :class:`UserError`: it says what was wrong,
where (file, line, key, value) and what would be right. The CLI prints its message, never a
traceback, and exits with its ``exit_code``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class UserError(Exception):
    """An error caused by the user's input or environment, with an actionable message."""

    exit_code = 2

    def __init__(self, message: str, *, exit_code: int | None = None) -> None:
        super().__init__(message)
        if exit_code is not None:
            self.exit_code = exit_code


class DataFileError(UserError):
    """A malformed data file: carries the file and line."""

    def __init__(self, path: object, line: int | None, message: str) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line


class UnknownNameError(UserError):
    """A name (entity, relation, location...) that is not known; offers the closest ones."""

    def __init__(self, kind: str, name: str, known: Iterable[str], where: str = "") -> None:
        self.suggestions = closest(name, known)
        hint = f"; did you mean {', '.join(repr(s) for s in self.suggestions)}?" if self.suggestions else ""
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}unknown {kind} {name!r}{hint}")
        self.kind = kind
        self.name = name


def closest(name: str, known: Iterable[str], n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The known names closest to ``name`` (difflib ratio), best first."""
    return difflib.get_close_matches(name, list(known), n=n, cutoff=cutoff)
