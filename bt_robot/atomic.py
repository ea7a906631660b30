"""Files that are whole or not there: write a temporary file beside the target, flush it to disk,
rename it over the target, and flush the directory, so a kill (or a power cut, as far as the
file system keeps its promises) at any moment leaves the old file or the new one, never half of
one. Every file of a run directory that is replaced rather than appended is written here; a log
that is appended to line by line is opened with :func:`open_append`, which cuts off the line a
kill left half written.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any, TextIO


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # a platform without directory handles: the rename is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_lines(path: Path | str, lines: Iterable[str]) -> int:
    """Writes ``lines`` (each without its newline) as ``path``, atomically; returns how many."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    n = 0
    with tmp.open("w", encoding="utf-8") as fh:
        for line in lines:
            fh.write(line + "\n")
            n += 1
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)
    return n


def write_text(path: Path | str, text: str, durable: bool = True) -> None:
    """Writes ``text`` as ``path``, atomically. ``durable`` False skips the flushes to disk: still
    whole after a kill of the process, but a power cut may leave the older file (for a file
    rewritten many times a minute whose loss costs little, such as a run's state.json)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", encoding="utf-8") as fh:
        fh.write(text)
        if durable:
            fh.flush()
            os.fsync(fh.fileno())
    os.replace(tmp, path)
    if durable:
        _fsync_dir(path.parent)


def write_json(path: Path | str, data: Any, durable: bool = True) -> None:
    """Writes ``data`` as indented JSON, atomically (values JSON lacks are written with ``str``)."""
    write_text(path, json.dumps(data, indent=1, default=str), durable)


def write_jsonl(path: Path | str, records: Iterable[Any]) -> int:
    """Writes one JSON object a line, atomically; returns how many."""
    return write_lines(path, (json.dumps(r) for r in records))


def replace_dir(tmp: Path, final: Path) -> None:
    """Makes the finished directory ``tmp`` the directory ``final`` (an old ``final`` is removed
    first: between the two steps neither exists, and a reader falls back to an older one)."""
    import shutil

    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    _fsync_dir(final.parent)


def open_append(path: Path | str) -> TextIO:
    """``path`` opened to append lines of text, its last line cut off first when a kill left it
    without its newline (the next line appended would be glued onto it, and neither would read)."""
    path = Path(path)
    try:
        with path.open("rb+") as fh:
            end = pos = fh.seek(0, os.SEEK_END)
            while pos > 0:
                step = min(65536, pos)
                fh.seek(pos - step)
                chunk = fh.read(step)
                if pos == end and chunk.endswith(b"\n"):
                    break  # whole lines only
                nl = chunk.rfind(b"\n")
                if nl >= 0:
                    fh.truncate(pos - step + nl + 1)
                    break
                pos -= step
            else:
                fh.truncate(0)  # one line, cut short
    except FileNotFoundError:
        pass
    return path.open("a")


__all__ = ["open_append", "replace_dir", "write_json", "write_jsonl", "write_lines", "write_text"]
