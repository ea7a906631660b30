"""Where the run's caches live: ``$BT_ROBOT_CACHE/<kind>``, else ``$XDG_CACHE_HOME/bt-robot/<kind>``
(~/.cache), else a folder in the temporary directory. A cache only spares work: an entry is
written whole (a temporary file or folder renamed) and a missing or unreadable one is made again."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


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
    return meta if isinstance(meta, dict) and meta.get("key") == digest else None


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
