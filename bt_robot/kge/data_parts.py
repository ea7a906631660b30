"""The data part of a continual strategy, one registered class each: which triples a session trains on.

- ``finetune``: the new session's triples alone (the classical setting; it forgets);
- ``offline``: every triple seen so far, from a fresh initialisation (joint retraining, the
  upper bound);
- ``replay``: the new triples plus a bounded reservoir sample of earlier ones.

A part keeps its state (the seen set, the buffer) on the :class:`bt_robot.kge.strategies.Strategy`
it serves, so checkpoints hold plain arrays.  No torch import at import time (strategy names
are parsed by the CLI).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, TypeVar

import numpy as np

from bt_robot.kge.triples import unique_rows

if TYPE_CHECKING:
    import torch

    from bt_robot.kge.strategies import Strategy

__all__ = ["REGISTRY", "DataPart", "Finetune", "Offline", "Replay", "register"]


class DataPart:
    """The protocol: ``reinitialise`` (each session from a fresh model), :meth:`session_triples`
    and :meth:`after_session`."""

    name: ClassVar[str] = ""
    reinitialise: ClassVar[bool] = False

    def session_triples(self, s: Strategy, new: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(triples trained every epoch, replayed earlier triples or None) for this session."""
        return new, None

    def after_session(self, s: Strategy, new: np.ndarray, g: torch.Generator) -> None:
        """Update what the part keeps once the session with ``new`` has been learnt."""


REGISTRY: dict[str, type[DataPart]] = {}
D = TypeVar("D", bound=type[DataPart])


def register(cls: D) -> D:
    """Class decorator: make ``cls`` a data part strategies can name."""
    if not cls.name or cls.name in REGISTRY or "+" in cls.name:
        raise ValueError(f"data part {cls.__name__}: needs a new name without '+', got {cls.name!r}")
    REGISTRY[cls.name] = cls
    return cls


@register
class Finetune(DataPart):
    """The new triples alone."""

    name = "finetune"


@register
class Offline(DataPart):
    """Every triple so far, from a fresh model."""

    name = "offline"
    reinitialise = True

    def session_triples(self, s: Strategy, new: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """The seen set and the new triples."""
        return unique_rows(np.concatenate([s.seen, new])), None

    def after_session(self, s: Strategy, new: np.ndarray, g: torch.Generator) -> None:
        """The new triples join the seen set."""
        s.seen = unique_rows(np.concatenate([s.seen, new]))


@register
class Replay(DataPart):
    """The new triples, and the buffer's triples that are not among them."""

    name = "replay"

    def session_triples(self, s: Strategy, new: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """The new triples, then the buffer less the new ones (None when the buffer is empty)."""
        if not s.buffer.shape[0]:
            return new, None
        fresh = {tuple(x) for x in new.tolist()}
        old = np.array([x for x in s.buffer.tolist() if tuple(x) not in fresh], dtype=np.int64).reshape(-1, 3)
        return new, old

    def after_session(self, s: Strategy, new: np.ndarray, g: torch.Generator) -> None:
        """Reservoir sampling (Vitter's algorithm R): each triple offered so far is kept with equal chance."""
        import torch

        buf = [tuple(x) for x in s.buffer.tolist()]
        known = set(buf)
        for trip in new.tolist():
            tr = tuple(trip)
            if tr in known:
                continue
            s.n_offered += 1
            if len(buf) < s.replay_size:
                buf.append(tr)
                known.add(tr)
            else:
                j = int(torch.randint(0, s.n_offered, (1,), generator=g))
                if j < s.replay_size:
                    known.discard(buf[j])
                    buf[j] = tr
                    known.add(tr)
        s.buffer = np.array(buf, dtype=np.int64).reshape(-1, 3)
