"""A run's session 0 (the embedding trained on the prior knowledge), kept for the next run that
would train exactly the same.

Session 0 depends only on what goes into it: the new learner (its settings, vocabularies, first
rows and generator), the training, validation and filter triples, and the code and library
versions that train. Runs with the same seed, scene and settings (a condition compared with
another, a resume's test, the fleet's founders with and without the pool) train the same session
0 again; the second and later read it from here, keyed by a digest of all of that, instead of
training it. The learner read back is the one :meth:`~bt_robot.kge.ContinualLearner.save` wrote
(parameters, optimiser, generator, strategy, history), so what follows is what would have
followed the training; a seeded run gives the same files with the cache cold or warm.

Kept in ``$BT_ROBOT_CACHE/prior`` (else ``$XDG_CACHE_HOME/bt-robot/prior``, ~/.cache); set
``BT_ROBOT_PRIOR_CACHE=0`` to train every time. An entry is written whole or not at all (a
temporary folder renamed), and its state file's digest is checked on reading: an entry that does
not match is trained again and replaced.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from bt_robot.kge import ContinualLearner

Triple = tuple[str, str, str]
VERSION = 1  # of the entry's layout and of the key's recipe
KGE_SOURCES = Path(__file__).resolve().parent / "kge"


def enabled() -> bool:
    """Whether the cache is used (``BT_ROBOT_PRIOR_CACHE=0`` turns it off: :data:`bt_robot.caches.SWITCHES`)."""
    from bt_robot.caches import enabled as on

    return on("prior")


def cache_root() -> Path | None:
    """The writable folder entries are kept in, or None when the cache is off or has none."""
    from bt_robot.caches import folder

    return folder("prior")


def _feed(h: Any, obj: Any) -> None:
    """Feeds ``obj`` (dicts, lists, tuples, tensors, arrays, plain values) into the hash ``h``."""
    import numpy as np
    import torch

    if isinstance(obj, torch.Tensor):
        t = obj.detach().cpu().contiguous()
        h.update(f"T{t.dtype}{tuple(t.shape)}".encode())
        h.update(t.numpy().tobytes() if t.dtype != torch.bfloat16 else t.float().numpy().tobytes())
    elif isinstance(obj, np.ndarray):
        h.update(f"A{obj.dtype}{obj.shape}".encode())
        h.update(np.ascontiguousarray(obj).tobytes())
    elif isinstance(obj, dict):
        h.update(b"{")
        for k in sorted(obj, key=repr):
            h.update(repr(k).encode())
            _feed(h, obj[k])
        h.update(b"}")
    elif isinstance(obj, (list, tuple)):
        h.update(b"[")
        for x in obj:
            _feed(h, x)
        h.update(b"]")
    else:
        h.update(repr(obj).encode())


def _sources_digest() -> str:
    """A digest of the embedding's code (bt_robot/kge): another version of it trains anew."""
    h = hashlib.sha256()
    for p in sorted(KGE_SOURCES.rglob("*.py")):
        h.update(str(p.relative_to(KGE_SOURCES)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def key(learner: ContinualLearner, train: Sequence[Triple], valid: Sequence[Triple],
        filter_triples: Sequence[Triple]) -> str:
    """The digest of everything ``learner.learn_session(train, valid, filter_triples)`` depends on."""
    import platform

    import numpy as np
    import torch

    h = hashlib.sha256()
    _feed(h, {"version": VERSION, "torch": torch.__version__, "numpy": np.__version__, "code": _sources_digest(),
              "machine": (platform.machine(), torch.backends.cpu.get_cpu_capability()),
              "config": json.dumps(learner.config.as_dict(), sort_keys=True, default=str),
              "entities": learner.entities, "relations": learner.relations, "session": learner.session,
              "model": dict(learner.model.named_parameters()), "optimiser": learner.optimiser.state_dict(),
              "strategy": learner.strategy.state_dict(), "rng": learner.gen.get_state(),
              "train": [tuple(t) for t in train], "valid": [tuple(t) for t in valid],
              "filter": [tuple(t) for t in filter_triples],
              **({"members": [{"model": dict(o.model.named_parameters()), "rng": o.gen.get_state(),
                               "optimiser": o.optimiser.state_dict(), "strategy": o.strategy.state_dict()}
                              for o in learner.others]} if learner.others else {})})
    return h.hexdigest()


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _whole(entry: Path, digest: str) -> bool:
    """Whether ``entry`` is the whole entry of ``digest`` (its record names it, its state file's digest matches)."""
    from bt_robot.caches import entry_record

    meta = entry_record(entry, digest)
    try:
        return meta is not None and meta.get("state_sha256") == _file_digest(entry / "state.pt")
    except OSError:
        return False


def load(digest: str) -> ContinualLearner | None:
    """The learner trained under ``digest``, or None (no entry, or one that does not check out)."""
    from bt_robot.kge import ContinualLearner

    root = cache_root()
    if root is None or not _whole(root / digest, digest):
        return None
    try:
        return ContinualLearner.load(root / digest)
    except Exception:  # noqa: BLE001 - an entry missing, cut short or of another layout: train instead
        return None


def store(digest: str, learner: ContinualLearner) -> None:
    """Keeps ``learner`` (just trained under ``digest``) for the next run; an entry already there
    (another process of a fleet was first) is left, and a cache that cannot be written is skipped."""
    from bt_robot.caches import write_entry

    root = cache_root()
    if root is None or _whole(root / digest, digest):
        return

    def fill(tmp: Path) -> dict[str, str]:
        learner.save(tmp)
        return {"state_sha256": _file_digest(tmp / "state.pt")}

    write_entry(root, digest, fill)  # a damaged entry (load refused it) is replaced


def adopt(learner: ContinualLearner, trained: ContinualLearner) -> None:
    """Makes ``learner`` (the object the run's parts hold) the ``trained`` one, in place, with the
    torch threads its training would have set (bt_robot.kge.learner.choose_threads)."""
    import torch

    from bt_robot.kge.learner import choose_threads

    lock = learner._lock
    with lock:
        learner.__dict__.update({k: v for k, v in trained.__dict__.items() if k != "_lock"})
    n = choose_threads(learner.config, len(learner.entities))
    if torch.get_num_threads() != n:
        torch.set_num_threads(n)
