"""The report's two plots (bt_robot.report.plot), kept for the next run that would draw them from
the same figures.

A plot is a function of what it is drawn from: the per-session records (every field but
``train_seconds``, a duration the plots do not show), the code that draws (bt_robot/report.py,
bt_robot/plotting.py and this file), and the library, its settings and fonts (matplotlib's,
numpy's and Pillow's version files, Python's version, the machine, the ``MPL*`` environment,
every ``matplotlibrc`` that matplotlib could read, its font list). Matplotlib's Agg output is the same bytes for the same of
all of that (tests/test_plotting.py, tests/test_plot_cache.py), so a run whose plots were drawn
before (a seeded run again, a 1-tick run from the same prior) writes the bytes drawn then instead
of importing matplotlib (about 0.3 s of CPU) and drawing two figures (about 0.2 s): its PNGs are
the same files either way.

Kept in ``$BT_ROBOT_CACHE/plots`` (else ``$XDG_CACHE_HOME/bt-robot/plots``, ~/.cache); set
``BT_ROBOT_PLOT_CACHE=0`` to draw every time. An entry is written whole or not at all (a
temporary folder renamed), and the PNGs' digests are checked on reading: an entry that does not
match is drawn again and replaced.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

VERSION = 1  # of the entry's layout and of the key's recipe
NAMES = ("sessions.png", "curves.png")  # what bt_robot.report.plot draws, in its order
UNDRAWN = ("train_seconds",)  # record fields no plot reads (a duration: another each run)
_HERE = Path(__file__).resolve().parent
SOURCES = (_HERE / "report.py", _HERE / "plotting.py", _HERE / "plot_cache.py")


def enabled() -> bool:
    """Whether the cache is used (``BT_ROBOT_PLOT_CACHE=0`` turns it off)."""
    return os.environ.get("BT_ROBOT_PLOT_CACHE", "1") != "0"


def cache_root() -> Path | None:
    """The writable folder entries are kept in, or None when there is none."""
    from bt_robot.caches import cache_folder

    return cache_folder("plots")


def _read(path: Path) -> bytes | None:
    try:
        return path.read_bytes()
    except OSError:
        return None


def _matplotlib_settings() -> dict[str, Any]:
    """What of matplotlib's set-up a figure's pixels may depend on, read without importing it:
    its, numpy's and Pillow's version files, every matplotlibrc it could read (matplotlib.matplotlib_fname's
    places), the MPL* environment, its font list (in its config folder's cache)."""
    env = {k: v for k, v in os.environ.items() if k.startswith("MPL") or k == "MATPLOTLIBRC"}
    home = Path.home()
    config = Path(os.environ["MPLCONFIGDIR"]) if os.environ.get("MPLCONFIGDIR") else \
        Path(os.environ.get("XDG_CONFIG_HOME") or home / ".config") / "matplotlib"
    cache = Path(os.environ["MPLCONFIGDIR"]) if os.environ.get("MPLCONFIGDIR") else \
        Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "matplotlib"
    rc_places = [Path.cwd() / "matplotlibrc", config / "matplotlibrc", home / ".matplotlib" / "matplotlibrc"]
    if os.environ.get("MATPLOTLIBRC"):
        rc_places += [Path(os.environ["MATPLOTLIBRC"]), Path(os.environ["MATPLOTLIBRC"]) / "matplotlibrc"]
    rcs = {str(p): hashlib.sha256(b).hexdigest() for p in rc_places if p.is_file() and (b := _read(p)) is not None}
    fonts = {str(p): hashlib.sha256(b).hexdigest()
             for p in sorted(cache.glob("fontlist-*.json")) if (b := _read(p)) is not None} if cache.is_dir() else {}
    return {"versions": _versions(), "env": env, "rc": rcs, "fonts": fonts}


def _versions() -> dict[str, str]:
    """The digests of matplotlib's, numpy's and Pillow's version files, found without importing
    them (importlib.metadata's own import is 20-30 ms); {} when one is not found."""
    from importlib.util import find_spec

    out = {}
    for name, file in (("matplotlib", "_version.py"), ("numpy", "version.py"), ("PIL", "_version.py")):
        try:
            spec = find_spec(name)
        except (ImportError, ValueError):
            return {}
        data = _read(Path(spec.origin).parent / file) if spec is not None and spec.origin else None
        if data is None:
            return {}
        out[name] = hashlib.sha256(data).hexdigest()
    return out


def key(records: Sequence[dict[str, Any]]) -> str | None:
    """The digest of everything the plots of ``records`` depend on; None when it cannot be told
    (a package's version unknown: drawn every time)."""
    import platform

    settings = _matplotlib_settings()
    if not settings["versions"] or not settings["fonts"]:  # no font list yet: matplotlib's first import makes it
        return None
    h = hashlib.sha256()
    for p in SOURCES:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    drawn = [{k: v for k, v in r.items() if k not in UNDRAWN} for r in records]
    h.update(json.dumps({"version": VERSION, "python": sys.version, "machine": platform.machine(),
                         "settings": settings, "records": drawn}, sort_keys=True, default=repr).encode())
    return h.hexdigest()


def _whole(entry: Path, digest: str) -> dict[str, bytes] | None:
    """The PNGs of ``entry`` when it is the whole entry of ``digest`` (its record names it and
    each PNG's digest), else None."""
    try:
        meta = json.loads((entry / "entry.json").read_text())
        if meta.get("key") != digest:
            return None
        out = {}
        for name in NAMES:
            data = (entry / name).read_bytes()
            if hashlib.sha256(data).hexdigest() != meta["png_sha256"][name]:
                return None
            out[name] = data
        return out
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def load(digest: str | None, plots: Path) -> list[Path] | None:
    """The plots kept under ``digest`` written into the folder ``plots`` (as the drawing writes
    them), their paths; None when there is no whole entry (draw them)."""
    root = cache_root()
    if digest is None or root is None or not enabled():
        return None
    pngs = _whole(root / digest, digest)
    if pngs is None:
        return None
    out = []
    for name in NAMES:
        path = plots / name
        path.write_bytes(pngs[name])
        out.append(path)
    return out


def store(digest: str | None, paths: Sequence[Path]) -> None:
    """Keeps the plots just drawn under ``digest`` for the next run; an entry already there is
    left, and a cache that cannot be written is skipped."""
    root = cache_root()
    if digest is None or root is None or not enabled() or [p.name for p in paths] != list(NAMES):
        return
    if _whole(root / digest, digest) is not None:
        return
    try:
        tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=root))
    except OSError:
        return
    try:
        sums = {}
        for p in paths:
            data = p.read_bytes()
            (tmp / p.name).write_bytes(data)
            sums[p.name] = hashlib.sha256(data).hexdigest()
        (tmp / "entry.json").write_text(json.dumps({"key": digest, "png_sha256": sums}) + "\n")
        final = root / digest
        if final.exists():  # a damaged entry: replaced
            shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
