"""A new run's knowledge base holding just its prior graph, kept for the next new run whose prior
graph is the same.

A new run's KB starts empty and takes the prior triples in one write (KnowledgeBase.add_prior:
5,502 quads for the default prior, about 0.14 s of building quads and of Oxigraph's
transaction). What that write stores depends only on the triples, the code that makes their
quads (bt_robot/kb, bt_robot/ontology.py and the ontology's files) and pyoxigraph's version. The
first such run keeps a copy of its store as it is right after the write (an Oxigraph backup);
later new runs with the same prior copy those files in as their store instead of writing the
triples: the KB holds the same quads either way, and nothing else was in it yet.

Kept in ``$BT_ROBOT_CACHE/prior_kb`` (else ``$XDG_CACHE_HOME/bt-robot/prior_kb``, ~/.cache); set
``BT_ROBOT_PRIOR_KB_CACHE=0`` to write the triples every time. An entry is written whole or not at
all (a temporary folder renamed) and its files' digests are checked before they are copied in;
the copy is made beside the run's KB and renamed into it, so a run killed meanwhile has a KB
with the whole prior or none.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

VERSION = 1  # of the entry's layout and of the key's recipe
STORE = "oxigraph"  # the store's folder in a KB directory (bt_robot.kb.store.STORE_DIR)
Triple = tuple[str, str, str]
_HERE = Path(__file__).resolve().parent


def enabled() -> bool:
    """Whether the cache is used (``BT_ROBOT_PRIOR_KB_CACHE=0`` turns it off)."""
    return os.environ.get("BT_ROBOT_PRIOR_KB_CACHE", "1") != "0"


def cache_root() -> Path | None:
    """The writable folder entries are kept in, or None when there is none."""
    from bt_robot.caches import cache_folder

    return cache_folder("prior_kb")


def key(triples: Sequence[Triple], ontology, source: str = "prior") -> str:
    """The digest of everything ``add_prior(triples, source)`` stores in a new KB of ``ontology``."""
    import pyoxigraph

    h = hashlib.sha256()
    h.update(json.dumps({"version": VERSION, "pyoxigraph": pyoxigraph.__version__, "source": source,
                         "relations": sorted(ontology.relations), "entities": sorted(ontology.entities),
                         "kinds": sorted(ontology.kinds)}).encode())
    code = sorted((_HERE / "kb").glob("*.py")) + [_HERE / "ontology.py", Path(__file__).resolve()]
    code += sorted(Path(p) for p in ontology.source if Path(p).is_file())
    for p in code:
        h.update(str(p.name).encode())
        h.update(p.read_bytes())
    h.update(json.dumps([list(t) for t in triples]).encode())
    return h.hexdigest()


def _files(entry: Path, digest: str) -> dict[str, str] | None:
    """The store files of ``entry`` (name -> sha256) when it is the whole entry of ``digest``
    and every file matches its digest, else None."""
    try:
        meta = json.loads((entry / "entry.json").read_text())
        if meta.get("key") != digest:
            return None
        files = dict(meta["files"])
        for name, sha in files.items():
            if hashlib.sha256((entry / STORE / name).read_bytes()).hexdigest() != sha:
                return None
        return files
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def put(kb_dir: Path, digest: str) -> bool:
    """Makes the store of the new KB at ``kb_dir`` (which must not exist yet) a copy of the entry
    kept under ``digest``; True when it did (the KB then opens holding the prior graph), False
    when there is no whole entry (nothing is made)."""
    root = cache_root()
    if root is None or not enabled() or kb_dir.exists():
        return False
    entry = root / digest
    files = _files(entry, digest)
    if files is None:
        return False
    tmp = kb_dir.parent / f".{kb_dir.name}-prior.tmp"
    try:
        if tmp.exists():  # left by a run killed while copying
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        for name in files:
            shutil.copyfile(entry / STORE / name, tmp / name)
        kb_dir.mkdir(parents=True)
        os.replace(tmp, kb_dir / STORE)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if kb_dir.exists() and not any(kb_dir.iterdir()):
            kb_dir.rmdir()
        return False
    return True


def store(kb, digest: str) -> None:
    """Keeps a copy of ``kb``'s store (a new KB that has just taken the prior graph, nothing else)
    under ``digest``; an entry already there is left, and a cache that cannot be written is skipped."""
    root = cache_root()
    if root is None or not enabled() or _files(root / digest, digest) is not None:
        return
    try:
        tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=root))
    except OSError:
        return
    try:
        kb.snapshot(tmp / STORE)
        if any(not p.is_file() for p in (tmp / STORE).iterdir()):  # a layout this copy does not know: not kept
            raise OSError("a folder in the store's backup")
        files = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((tmp / STORE).iterdir())
                 if p.is_file()}
        (tmp / "entry.json").write_text(json.dumps({"key": digest, "files": files}) + "\n")
        final = root / digest
        if final.exists():  # a damaged entry: replaced
            shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
    except Exception:  # noqa: BLE001 - a cache only spares work: whatever stops the copy, the run goes on
        shutil.rmtree(tmp, ignore_errors=True)
