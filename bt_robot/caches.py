"""Where the run's caches live: ``$BT_ROBOT_CACHE/<kind>``, else ``$XDG_CACHE_HOME/bt-robot/<kind>``
(~/.cache), else a folder in the temporary directory. A cache only spares work: an entry is
written whole (a temporary file or folder renamed) and a missing or unreadable one is made again.

The entry caches (the prior's training, the prior graph) keep at most ``$BT_ROBOT_CACHE_MB``
megabytes each (default :data:`DEFAULT_MB`): after an entry is written, once they may pass it,
the least recently used ones go until the rest take four fifths of it (an entry's record is
touched whenever it is read). A run reading an
entry that another process has just removed finds none, and makes it again."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

DEFAULT_MB = 1024
"""The megabytes each entry cache keeps at most, unless ``$BT_ROBOT_CACHE_MB`` says otherwise."""
SWITCHES = {"prior": "BT_ROBOT_PRIOR_CACHE", "prior_kb": "BT_ROBOT_PRIOR_KB_CACHE", "nav": "BT_ROBOT_PATH_CACHE"}
"""Each cache's kind and the variable whose value ``0`` turns it off: the prior's training
(bt_robot.prior_cache), the prior graph (bt_robot.prior_kb_cache), the searched paths
(bt_robot.world.nav). A new cache is one more entry here."""


def enabled(kind: str) -> bool:
    """Whether the cache ``kind`` (one of :data:`SWITCHES`) is used: its variable is not ``0``."""
    return os.environ.get(SWITCHES[kind], "1") != "0"


def folder(kind: str) -> Path | None:
    """The cache ``kind``'s writable folder, or None when it is turned off or has none."""
    return cache_folder(kind) if enabled(kind) else None


def cache_folder(kind: str) -> Path | None:
    """The writable folder of the cache ``kind`` (made when missing), or None when there is none."""
    env = os.environ.get("BT_ROBOT_CACHE")
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    for d in ([Path(env) / kind] if env else []) + [Path(base) / "bt-robot" / kind,
                                                    Path(tempfile.gettempdir()) / f"bt-robot-{kind}-{os.getuid()}"]:
        try:
            d.mkdir(parents=True, exist_ok=True)
            if os.access(d, os.W_OK | os.X_OK):
                return d
        except OSError:
            continue
    return None


def entry_record(entry: Path, digest: str) -> dict[str, Any] | None:
    """The record (``entry.json``) of the cache entry ``entry`` when it names ``digest``, else None
    (no record, an unreadable one, or another key's)."""
    try:
        meta = json.loads((entry / "entry.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(meta, dict) or meta.get("key") != digest:
        return None
    try:
        os.utime(entry / "entry.json")  # used now: the last to go when the cache is trimmed
    except OSError:
        pass
    return meta


def write_entry(root: Path, digest: str, fill: Callable[[Path], dict[str, Any]]) -> None:
    """Writes the entry ``root/digest`` whole or not at all: ``fill`` writes its files into a new
    temporary folder in ``root`` and returns what the entry's record adds to its key; the folder
    is then renamed in (a damaged entry there is replaced). A cache that cannot be written is
    skipped, and no temporary folder is left."""
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{digest[:16]}-", dir=root))
    except OSError:
        return
    try:
        meta = fill(tmp)
        (tmp / "entry.json").write_text(json.dumps({"key": digest, **meta}) + "\n")
        final = root / digest
        if final.exists():
            shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
    except OSError:
        pass
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    _keep_within(root, limit_bytes(), digest)


def _keep_within(root: Path, limit: int, written: str) -> None:
    """After ``written`` was written: when the cache's entries, counted (a look at the folder, no
    reading) at the size of this one, may pass ``limit``, :func:`trim` them to four fifths of it,
    so the next writes need only count again. An entry cache's entries are of one size or near
    it; a cache of a few large entries and many small ones may pass its limit by their ratio."""
    size = _size(root / written)
    try:
        with os.scandir(root) as it:
            count = sum(1 for e in it if not e.name.startswith("."))
    except OSError:
        return
    if count * size > limit:
        trim(root, limit * 4 // 5, keep=written)


def limit_bytes() -> int:
    """``$BT_ROBOT_CACHE_MB`` (else :data:`DEFAULT_MB`) in bytes; a value that is not a whole
    number of megabytes is an error naming the variable."""
    raw = os.environ.get("BT_ROBOT_CACHE_MB", "").strip()
    if not raw:
        return DEFAULT_MB << 20
    if not raw.isdigit():
        from bt_robot.errors import UserError

        raise UserError(f"BT_ROBOT_CACHE_MB={raw!r}: expected a whole number of megabytes")
    return int(raw) << 20


def _size(entry: Path) -> int:
    total = 0
    for dirpath, _, files in os.walk(entry):
        for f in files:
            try:
                total += os.lstat(os.path.join(dirpath, f)).st_size
            except OSError:
                pass
    return total


def trim(root: Path, limit: int, keep: str | None = None) -> list[str]:
    """Removes the least recently used entries of ``root`` (by the time their record was last
    read or written) until the rest take at most ``limit`` bytes; never ``keep`` (the entry just
    written), nor a folder that is not an entry (a temporary one being filled). The digests removed."""
    entries = []
    try:
        children = list(root.iterdir())
    except OSError:
        return []
    for d in children:
        if d.name.startswith(".") or not (d / "entry.json").is_file():
            continue
        try:
            used = (d / "entry.json").stat().st_mtime
        except OSError:
            continue
        entries.append((used, d.name, _size(d)))
    total = sum(n for _, _, n in entries)
    removed = []
    for _, name, n in sorted(entries):
        if total <= limit:
            break
        if name == keep:
            continue
        shutil.rmtree(root / name, ignore_errors=True)
        total -= n
        removed.append(name)
    return removed
