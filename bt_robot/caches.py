"""Where the run's caches live: ``$BT_ROBOT_CACHE/<kind>``, else ``$XDG_CACHE_HOME/bt-robot/<kind>``
(~/.cache), else a folder in the temporary directory. A cache only spares work: an entry is
written whole (a temporary file or folder renamed) and a missing or unreadable one is made again."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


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
