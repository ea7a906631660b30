"""Training queries and their targets: :class:`Examples` of id triples (1-N, KvsAll), multi-hot rows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from bt_robot.kge.triples import unique_rows, unique_rows_counted

__all__ = ["PRECOMPUTE_LIMIT", "Examples", "kvsall_targets", "make_examples"]

# precomputed tables (KvsAll's dense targets, the teacher's rows in strategies.Distiller): up to this many floats
PRECOMPUTE_LIMIT = 20_000_000


@dataclass
class Examples:
    """Training queries ``(entity, query relation)`` with targets.

    Query relation ``r`` asks for tails of r, ``r + n_relations`` for heads of r (served
    by the inverse relation when the model is reciprocal).  For ``kvsall`` every query is
    unique and ``targets`` lists, via ``offsets``, all its true answers; otherwise there is
    one query per (triple, side) and ``target`` is the single answer.
    """

    ent: torch.Tensor
    rq: torch.Tensor
    target: torch.Tensor
    offsets: torch.Tensor | None = None
    counts: torch.Tensor | None = None
    dense: torch.Tensor | None = None  # kvsall on small graphs: the (queries, entities) targets
    teach: torch.Tensor | None = None  # merged distillation: each query's row of the teacher's table

    def densify(self, n_entities: int, limit: int = PRECOMPUTE_LIMIT, normalise: bool = False) -> None:
        """Precompute the multi-hot targets when they fit in ``limit`` floats; ``normalise``:
        each row divided by its number of answers, as the cross-entropy loss uses them (the
        training loop asks :func:`kvsall_targets` for the same form: normalised iff the loss is
        cross-entropy)."""
        if self.offsets is None or self.counts is None or len(self) * n_entities > limit:
            return
        self.dense = kvsall_targets(self, slice(None), len(self), n_entities, torch.get_default_dtype(), normalise)

    def permuted(self, perm: torch.Tensor) -> Examples:
        """The queries in ``perm``'s order (one gather per epoch; batches are then slices).
        KvsAll without dense targets keeps ``target`` and permutes ``offsets`` / ``counts``."""
        def take(x: torch.Tensor | None) -> torch.Tensor | None:
            return None if x is None else x.index_select(0, perm)  # x[perm]'s rows, without advanced indexing's overhead

        if self.offsets is None:
            return Examples(take(self.ent), take(self.rq), take(self.target), teach=take(self.teach))  # type: ignore[arg-type]
        return Examples(take(self.ent), take(self.rq), self.target, take(self.offsets), take(self.counts),  # type: ignore[arg-type]
                        take(self.dense), take(self.teach))

    def __len__(self) -> int:
        return int(self.ent.shape[0])


def make_examples(triples: np.ndarray, n_relations: int, kvsall: bool) -> Examples:
    """The training queries of id ``triples``, both directions (tail queries, then head queries as ``r + n_relations``)."""
    h, r, t = triples[:, 0], triples[:, 1], triples[:, 2]
    ent = np.concatenate([h, t])
    rq = np.concatenate([r, r + n_relations])
    tgt = np.concatenate([t, h])
    if not kvsall:
        return Examples(torch.as_tensor(ent), torch.as_tensor(rq), torch.as_tensor(tgt))
    pairs = unique_rows(np.stack([ent, rq, tgt], 1))  # sorted by (ent, rq)
    keys, start, counts = unique_rows_counted(pairs[:, :2])
    return Examples(torch.as_tensor(keys[:, 0]), torch.as_tensor(keys[:, 1]), torch.as_tensor(pairs[:, 2]),
                    torch.as_tensor(start), torch.as_tensor(counts))


def _multi_hot(ex: Examples, idx: torch.Tensor | slice, B: int, N: int, dtype: torch.dtype) -> torch.Tensor:
    """(B, N) 0/1 targets of KvsAll queries ``idx`` from ``target`` / ``offsets`` / ``counts``."""
    assert ex.offsets is not None and ex.counts is not None
    cnt = ex.counts[idx]
    rows = torch.repeat_interleave(torch.arange(B), cnt)
    first = torch.repeat_interleave(ex.offsets[idx], cnt)
    within = torch.arange(rows.shape[0]) - torch.repeat_interleave(torch.cumsum(cnt, 0) - cnt, cnt)
    y = torch.zeros(B, N, dtype=dtype)
    y[rows, ex.target[first + within]] = 1.0
    return y


def kvsall_targets(ex: Examples, idx: torch.Tensor | slice, B: int, N: int, dtype: torch.dtype,
                    normalise: bool) -> torch.Tensor:
    """(B, N) targets of KvsAll queries ``idx``: 0/1, or (``normalise``) each row divided by its
    number of answers; from ``ex.dense`` when it was precomputed (by :meth:`Examples.densify`
    with the same ``normalise``), else built for the batch."""
    if ex.dense is not None and ex.dense.shape[1] == N:
        return ex.dense[idx]
    y = _multi_hot(ex, idx, B, N, dtype)
    return y / y.sum(1, keepdim=True) if normalise else y

