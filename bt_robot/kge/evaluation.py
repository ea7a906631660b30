"""Filtered rank-based evaluation (head and tail), with fair ties.

For a test triple (h, r, t) the tail side ranks t among all entities scored as (h, r, ?),
after removing every other entity e for which (h, r, e) is a known true triple (the
"filtered" setting of Bordes et al. 2013); the head side does the same for (?, r, t).
Ties count half (the "realistic" rank: the mean of the optimistic and pessimistic ranks),
so a model that scores everything equal gets the rank of a random guess, not rank 1.
Optionally candidates are limited per relation (type-constrained evaluation).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from bt_robot.kge.models.base import Model
from bt_robot.kge.triples import Side, unique_rows


@dataclass
class RankSummary:
    """MRR, MR and Hits@k over a set of ranks."""

    mrr: float
    mr: float
    hits1: float
    hits3: float
    hits10: float
    n: int

    @classmethod
    def of(cls, ranks: np.ndarray) -> RankSummary:
        """MRR, MR and Hits@1/3/10 of ``ranks``."""
        if ranks.size == 0:
            nan = float("nan")
            return cls(nan, nan, nan, nan, nan, 0)
        n = ranks.size  # each figure as np.mean computes it (a pairwise sum, then / n), without its overhead
        return cls(float((1.0 / ranks).sum() / n), float(ranks.sum() / n), float(np.count_nonzero(ranks <= 1) / n),
                   float(np.count_nonzero(ranks <= 3) / n), float(np.count_nonzero(ranks <= 10) / n), int(n))


@dataclass
class Metrics(RankSummary):
    """Both sides together, plus each side and each relation."""

    head: RankSummary | None = None
    tail: RankSummary | None = None
    per_relation: dict[str, RankSummary] = field(default_factory=dict)
    ranks_head: np.ndarray | None = field(default=None, repr=False)
    ranks_tail: np.ndarray | None = field(default=None, repr=False)

    def line(self) -> str:
        """One line: MRR, MR, Hits@k and the count."""
        return (f"MRR {self.mrr:.4f}  MR {self.mr:.2f}  Hits@1 {self.hits1:.4f}  Hits@3 {self.hits3:.4f}  "
                f"Hits@10 {self.hits10:.4f}  ({self.n} ranks)")

    def as_dict(self) -> dict[str, float]:
        """The figures as a plain dict."""
        return {"mrr": self.mrr, "mr": self.mr, "hits1": self.hits1, "hits3": self.hits3,
                "hits10": self.hits10, "n": self.n}


def fair_ranks(scores: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Ranks (1 = best) of ``target`` per row of ``scores``; ties count half."""
    s = scores.gather(1, target.view(-1, 1))
    greater = (scores > s).sum(1).to(torch.float64)
    equal = (scores == s).sum(1).to(torch.float64) - 1.0
    return 1.0 + greater + equal / 2.0


class FilterIndex:
    """Known true triples indexed by (h, r) -> tails and (r, t) -> heads, as sorted keys with
    offsets into one array of answers per side (a batch's known answers are then found by one
    ``searchsorted`` rather than a dict lookup per query).

    Built on first use (a training run without validation triples never ranks anything)."""

    def __init__(self, triples: np.ndarray) -> None:
        self._triples: np.ndarray | None = triples.reshape(-1, 3)
        self._index: dict[Side, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._span = 1

    def _build(self) -> None:
        if self._triples is None:
            return
        trip = unique_rows(self._triples.astype(np.int64))  # sorted by (h, r, t)
        self._span = int(trip.max()) + 1 if trip.size else 1
        for side, (a, b, ans) in ((Side.TAIL, (0, 1, 2)), (Side.HEAD, (1, 2, 0))):
            rows = trip if side is Side.TAIL else unique_rows(trip[:, [a, b, ans]])[:, [2, 0, 1]]
            keys = rows[:, a] * self._span + rows[:, b]
            cuts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
            self._index[side] = (keys[cuts], np.r_[cuts, keys.shape[0]], rows[:, ans])
        self._triples = None

    def known(self, side: Side, first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(query row, known answer) pairs of the queries ``(first[i], second[i])``: (h, r) on the
        tail side, (r, t) on the head side; each query's answers ascending."""
        self._build()
        keys, offsets, answers = self._index.get(side, (np.zeros(0, dtype=np.int64),) * 3)
        if not keys.shape[0]:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        q = first.astype(np.int64) * self._span + second
        pos = np.minimum(np.searchsorted(keys, q), keys.shape[0] - 1)
        hit = (keys[pos] == q) & (second < self._span)  # an id past every known one has no answers
        start = offsets[pos]
        n = np.where(hit, offsets[pos + 1] - start, 0)
        rows = np.repeat(np.arange(q.shape[0]), n)
        within = np.arange(rows.shape[0]) - np.repeat(np.cumsum(n) - n, n)
        return rows, answers[np.repeat(start, n) + within]


def _mask(scores: torch.Tensor, rows: np.ndarray, cols: np.ndarray, target: torch.Tensor) -> None:
    """Every known answer of each row to -inf except the row's target."""
    if rows.shape[0]:
        tgt = scores.gather(1, target.view(-1, 1)).clone()
        scores[torch.from_numpy(rows), torch.from_numpy(cols)] = float("-inf")
        scores.scatter_(1, target.view(-1, 1), tgt)


@torch.no_grad()
def rank_triples(model: Model, triples: np.ndarray, filt: FilterIndex | None,
                 candidates: Mapping[int, torch.Tensor] | None = None,
                 head_candidates: Mapping[int, torch.Tensor] | None = None,
                 batch_size: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """Filtered fair (head ranks, tail ranks) of id triples; candidates are boolean entity masks per relation."""
    n = triples.shape[0]
    out_h = np.empty(n)
    out_t = np.empty(n)
    trip = torch.as_tensor(triples, dtype=torch.long)
    for lo in range(0, n, batch_size):
        b = trip[lo:lo + batch_size]
        h, r, t = b[:, 0], b[:, 1], b[:, 2]
        for side in Side:
            anchor, target = side.pick(h, t), side.pick(t, h)
            sc = side.pick(model.score_tails, model.score_heads)(anchor, r).clone()
            if filt is not None:
                hn, rn, tn = h.numpy(), r.numpy(), t.numpy()
                _mask(sc, *filt.known(side, *((hn, rn) if side is Side.TAIL else (rn, tn))), target)
            allowed_by_rel = side.pick(candidates, head_candidates)
            if allowed_by_rel:
                for i, rel in enumerate(r.tolist()):
                    allowed = allowed_by_rel.get(rel)
                    if allowed is not None:
                        keep = allowed.clone()
                        keep[target[i]] = True
                        sc[i, ~keep] = float("-inf")
            ranks = fair_ranks(sc, target).numpy()
            side.pick(out_t, out_h)[lo:lo + b.shape[0]] = ranks
    return out_h, out_t


def evaluate(model: Model, triples: np.ndarray, filt: FilterIndex | None, relation_names: Sequence[str],
             candidates: Mapping[int, torch.Tensor] | None = None,
             head_candidates: Mapping[int, torch.Tensor] | None = None, per_relation: bool = True) -> Metrics:
    """Metrics over both sides, each side and (``per_relation``) each relation."""
    rh, rt = rank_triples(model, triples, filt, candidates, head_candidates)
    both = np.concatenate([rh, rt])
    m = Metrics(**vars(RankSummary.of(both)))
    m.head, m.tail = RankSummary.of(rh), RankSummary.of(rt)
    m.ranks_head, m.ranks_tail = rh, rt
    rel = triples[:, 1] if triples.size else np.zeros(0, dtype=np.int64)
    for rid in sorted(set(rel.tolist())) if per_relation else []:
        sel = rel == rid
        m.per_relation[relation_names[rid]] = RankSummary.of(np.concatenate([rh[sel], rt[sel]]))
    return m
