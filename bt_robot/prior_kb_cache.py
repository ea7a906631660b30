"""A new run's prior graph, kept as the quads it wrote, for the next new run whose prior graph is
the same.

A new run's KB starts empty and takes the prior triples in one write (KnowledgeBase.add_prior:
5,502 quads for the default prior, built as rdflib terms, turned into pyoxigraph's, inserted).
What that write stores depends only on the triples, the code that makes their quads (bt_robot/kb,
bt_robot/ontology.py and the ontology's files) and pyoxigraph's version. The first such run keeps
its store's quads right after the write, as N-Quads; later new runs with the same prior load
that text in one transaction (pyoxigraph's parser, no Python terms): the KB holds the same quads
either way, nothing else was in it yet, and a run killed meanwhile has the whole prior or none,
as with add_prior.

Kept in ``$BT_ROBOT_CACHE/prior_kb`` (else ``$XDG_CACHE_HOME/bt-robot/prior_kb``, ~/.cache); set
``BT_ROBOT_PRIOR_KB_CACHE=0`` to write the triples every time. An entry is written whole or not at
all (a temporary folder renamed) and its text's digest is checked before it is loaded.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from bt_robot.kb import KnowledgeBase
    from bt_robot.ontology import Ontology

VERSION = 2  # of the entry's layout and of the key's recipe
QUADS = "prior.nq"
Triple = tuple[str, str, str]
_HERE = Path(__file__).resolve().parent


def enabled() -> bool:
    """Whether the cache is used (``BT_ROBOT_PRIOR_KB_CACHE=0`` turns it off: :data:`bt_robot.caches.SWITCHES`)."""
    from bt_robot.caches import enabled as on

    return on("prior_kb")


def cache_root() -> Path | None:
    """The writable folder entries are kept in, or None when the cache is off or has none."""
    from bt_robot.caches import folder

    return folder("prior_kb")


def key(triples: Sequence[Triple], ontology: Ontology, source: str = "prior") -> str:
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


def _quads(entry: Path, digest: str) -> bytes | None:
    """The N-Quads text of ``entry`` when it is the whole entry of ``digest`` (its record names it
    and the text's digest), else None."""
    from bt_robot.caches import entry_record

    meta = entry_record(entry, digest)
    if meta is None:
        return None
    try:
        data = (entry / QUADS).read_bytes()
    except OSError:
        return None
    return data if hashlib.sha256(data).hexdigest() == meta.get("sha256") else None


def load(kb: KnowledgeBase, digest: str | None) -> bool:
    """Loads into the new, empty ``kb`` the quads kept under ``digest``; True when it did, False
    when there is no whole entry (nothing is written)."""
    root = cache_root()
    if digest is None or root is None:
        return False
    data = _quads(root / digest, digest)
    if data is None:
        return False
    kb.load_nquads(data)
    return True


def store(kb: KnowledgeBase, digest: str | None) -> None:
    """Keeps the quads of ``kb`` (a new KB that has just taken the prior graph, nothing else) under
    ``digest``; an entry already there is left, and a cache that cannot be written is skipped."""
    root = cache_root()
    if digest is None or root is None or _quads(root / digest, digest) is not None:
        return
    data = kb.dump_nquads()
    if data is None:  # not a store on disk, or a blank node (which a text loaded again would rename)
        return
    from bt_robot.caches import write_entry

    def fill(tmp: Path) -> dict[str, str]:
        (tmp / QUADS).write_bytes(data)
        return {"sha256": hashlib.sha256(data).hexdigest()}

    write_entry(root, digest, fill)  # a damaged entry is replaced
