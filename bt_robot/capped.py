"""Reads of files a person gives (config TOML, scene YAML, TSV, pooled facts, SPARQL files),
bounded before any parser sees them: at most a given number of bytes (``/dev/zero`` or a huge
file is refused after reading one byte past the cap, never read whole), UTF-8 text, and a parse
whose recursion (a TOML or YAML nested thousands deep) becomes a one-line error naming the file.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from bt_robot.errors import UserError

T = TypeVar("T")

CONFIG_BYTES = 1 << 20
"""A config or scene file: at most 1 MiB (the largest shipped is under 20 KiB)."""
DATA_BYTES = 256 << 20
"""A data file (TSV, pooled facts, a run's own logs): at most 256 MiB."""


def read_bytes(path: str | Path, max_bytes: int = DATA_BYTES, what: str = "file") -> bytes:
    """The bytes of ``path``, or a :class:`UserError` (one line) when it is missing, a directory,
    unreadable, or longer than ``max_bytes`` (read up to one byte past the cap, so a device such
    as ``/dev/zero`` is refused at once)."""
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except FileNotFoundError:
        raise UserError(f"{p}: no such {what}") from None
    except OSError as exc:
        raise UserError(f"{p}: cannot read this {what} ({exc.strerror})") from None
    if stat.S_ISDIR(mode):
        raise UserError(f"{p}: is a directory; give a {what}")
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise UserError(f"{p}: cannot read this {what} ({exc.strerror})") from None
    if len(data) > max_bytes:
        size = f"{os.stat(p).st_size:,} bytes" if stat.S_ISREG(mode) else "more bytes (it does not end)"
        raise UserError(f"{p}: this {what} holds {size}; at most {max_bytes:,} are read")
    return data


def read_text(path: str | Path, max_bytes: int = DATA_BYTES, what: str = "file") -> str:
    """:func:`read_bytes` as UTF-8 text (a leading byte-order mark dropped); bytes that are not
    UTF-8 are a one-line error naming the byte."""
    data = read_bytes(path, max_bytes, what)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: not UTF-8 text (byte {exc.start:,}); this {what} is text") from None
    return text[1:] if text.startswith("\ufeff") else text


def parse(fn: Callable[[], T], path: str | Path, what: str = "file") -> T:
    """``fn()`` (a parse of ``path``'s text), with a nesting too deep for the parser (Python's
    RecursionError) turned into a one-line error."""
    try:
        return fn()
    except RecursionError:
        raise UserError(f"{path}: this {what} nests tables or lists too deeply to read; write it flatter") from None


__all__ = ["CONFIG_BYTES", "DATA_BYTES", "parse", "read_bytes", "read_text"]
