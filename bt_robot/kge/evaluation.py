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
from typing import Protocol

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
    """Ranks (1 = best) of ``target`` per row of ``scores``; ties count half: ``1 + greater +
    (equal - 1) / 2`` with ``greater`` / ``equal`` the row's scores above / equal to the target's.

    Computed as ``(sum_k sign(score_k - s) + N + 1) / 2`` (N scores a row, s the target's): each
    score adds 2 to ``sum_k (sign + 1)`` when above s, 1 when equal (the target too) and 0 when
    below, so that sum is ``2 greater + equal`` and the rank the same number.  Three kernels
    and a check rather than two comparisons and two counts of booleans (3x faster on a 384 x 209 table).
    It is the same float64: the sign of a difference of two floats is the sign of their order
    (a difference is 0 only between equal floats, with subnormals; ``-inf`` below everything),
    each sum is a sum of small integers (exact in float32 up to 2^24 scores a row, in any
    order) and the rest is exact in float64.  A difference without a sign (a NaN score, or
    ``inf - inf``: the differences' sum is NaN; torch's sign of NaN is 0, a tie) falls back on
    the comparisons, which count a NaN as neither above nor equal.  Float32 and float64 only
    (a bfloat16 sum of the signs would round).  Assumes subnormals are kept (torch's default:
    ``torch.set_flush_denormal(True)`` would make a difference of two close tiny floats 0)."""
    s = scores.gather(1, target.view(-1, 1))
    n = scores.shape[1]
    if n < 1 << 24 and scores.dtype in (torch.float32, torch.float64):
        diff = torch.sub(scores, s)
        if not bool(diff.sum().isnan()):  # no NaN among the differences (a NaN's sign would be 0: a tie)
            return (diff.sign_().sum(1).to(torch.float64) + (n + 1)) / 2.0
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
            cuts = np.flatnonzero(np.diff(keys, prepend=-1))  # each key's first row (keys are >= 0)
            self._index[side] = (keys[cuts], np.r_[cuts, keys.shape[0]], rows[:, ans])
        self._triples = None

    def known(self, side: Side, first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(query row, known answer) pairs of the queries ``(first[i], second[i])``: (h, r) on the
        tail side, (r, t) on the head side; each query's answers ascending."""
        self._build()
        keys, offsets, answers = self._index[side]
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

    def known_of(self, side: Side, h: np.ndarray, r: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`known` of the triples ``(h[i], r[i], t[i])``' queries on ``side``: (h, r) or (r, t)."""
        return self.known(side, *((h, r) if side is Side.TAIL else (r, t)))


class Scorer(Protocol):
    """What ranking reads of a model: its scores of every tail / head (a :class:`Model`, or an
    ensemble's mean of several: :class:`bt_robot.kge.learner.MeanScores`)."""

    def score_tails(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """Scores of every entity as the tail of each (h, r): (batch, entities)."""

    def score_heads(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """Scores of every entity as the head of each (?, r, t): (batch, entities)."""


def _mask(scores: torch.Tensor, rows: np.ndarray, cols: np.ndarray, target: torch.Tensor) -> None:
    """Every known answer of each row to -inf except the row's target."""
    if rows.shape[0]:
        tgt = scores.gather(1, target.view(-1, 1)).clone()
        scores[torch.from_numpy(rows), torch.from_numpy(cols)] = float("-inf")
        scores.scatter_(1, target.view(-1, 1), tgt)


RANK_BATCH = 512  # triples scored per product: rank_triples and ValidRanker alike (the same rows, the same bits)


@torch.no_grad()
def rank_triples(model: Model | Scorer, triples: np.ndarray, filt: FilterIndex | None,
                 candidates: Mapping[int, torch.Tensor] | None = None,
                 head_candidates: Mapping[int, torch.Tensor] | None = None,
                 batch_size: int = RANK_BATCH) -> tuple[np.ndarray, np.ndarray]:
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
                _mask(sc, *filt.known_of(side, h.numpy(), r.numpy(), t.numpy()), target)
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


UNIQUE_MIN_ROWS = 4
""":class:`ValidRanker` scores a side's distinct queries once when there are at least this many:
MKL's rows of a product ``A @ B`` do not depend on how many rows ``A`` has from 4 rows up (its
1-3 row products take another path and round otherwise), measured on this project's CPU and
torch 2.13's MKL 2024.2 for B of 50-1,000 columns and 64-400 inner floats, A of 1-512 rows at
any offset; ``tests/kge/test_evaluation.py`` checks the totals against :func:`evaluate`."""


class ValidRanker:
    """The totals early stopping reads (filtered MRR and Hits@10 over both sides) of one fixed set
    of id triples, ranked again after every epoch of a training: what :func:`evaluate` with
    ``per_relation=False`` computes, bit for bit, with the per-call work done once.

    A training ranks the same triples against the same filter every epoch, so per batch of
    :func:`rank_triples` the query tensors, the targets and each side's known answers (found by
    :meth:`FilterIndex.known`, minus the query's own target: what :func:`rank_triples` sets to
    -inf and then restores) as flat indices into one score table kept for every epoch (the
    batch's head rows, then its tail rows) are made on the first call.  An epoch writes the
    model's scores of a batch into that table (:meth:`~bt_robot.kge.models.base.Model.rank_queries`
    times the entity table: the same products of the same rows as :func:`rank_triples`, so the
    same floats as ``score_heads`` / ``score_tails``), then runs one ``index_fill_`` and one
    :func:`fair_ranks` over both sides (each row is ranked alone: the same ranks).  A side whose
    batch asks some query twice (THOR_U's valid split: 149 distinct (h, r) and 102 distinct
    (r, t) among 192 triples) has its distinct queries scored once and their rows copied to
    each triple (:data:`UNIQUE_MIN_ROWS`; models whose queries are made row by row,
    :attr:`~bt_robot.kge.models.base.Model.rank_rows_alone`).  Valid while the filter does not change (a new plan
    is made when the model's entity count does; a training grows neither)."""

    def __init__(self, triples: np.ndarray, filt: FilterIndex | None, batch_size: int = RANK_BATCH) -> None:
        self.triples = triples.reshape(-1, 3)
        self.filt = filt
        self.batch_size = batch_size
        # per batch: its first triple, its size, per side (heads first) its queries (anchor, r,
        # and None or each triple's row among the distinct ones), the targets of its 2 x size
        # rows and the flat positions to fill in the table
        self._plan: list[tuple[int, int, tuple[tuple[torch.Tensor, torch.Tensor, torch.Tensor | None], ...],
                               torch.Tensor, torch.Tensor | None]] = []
        self._scores = torch.zeros(0, 0)
        self._distinct = torch.zeros(0, 0)  # the distinct queries' scores of one side
        self._n_entities = -1
        self._dtype: torch.dtype | None = None

    @staticmethod
    def _queries(anchor: torch.Tensor, r: torch.Tensor,
                 distinct: bool) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """(anchor, r, None), or (``distinct``) the distinct (anchor, r) pairs and each triple's row among them."""
        if not distinct:
            return anchor, r, None
        pairs, inverse = np.unique(np.stack([anchor.numpy(), r.numpy()], 1), axis=0, return_inverse=True)
        if pairs.shape[0] == anchor.shape[0] or pairs.shape[0] < UNIQUE_MIN_ROWS:
            return anchor, r, None
        return (torch.from_numpy(np.ascontiguousarray(pairs[:, 0])), torch.from_numpy(np.ascontiguousarray(pairs[:, 1])),
                torch.from_numpy(inverse.reshape(-1)))

    def _make(self, n_entities: int, dtype: torch.dtype, distinct: bool) -> None:
        """The plan of every batch (see the class docstring) and the score tables; ``distinct``:
        a side's distinct queries scored once (the model's queries are made row by row)."""
        self._plan, self._n_entities, self._dtype = [], n_entities, dtype
        trip = torch.as_tensor(self.triples, dtype=torch.long)
        most = 0
        for lo in range(0, trip.shape[0], self.batch_size):
            b = trip[lo:lo + self.batch_size]
            h, r, t = b[:, 0], b[:, 1], b[:, 2]
            flats = []
            for at, side in ((0, Side.HEAD), (b.shape[0], Side.TAIL)):
                if self.filt is not None:
                    rows, cols = self.filt.known_of(side, h.numpy(), r.numpy(), t.numpy())
                    other = cols != side.pick(t, h).numpy()[rows]
                    flats.append((rows[other] + at) * n_entities + cols[other])
            flat = np.concatenate(flats) if flats else np.zeros(0, dtype=np.int64)
            sides = (self._queries(t, r, distinct), self._queries(h, r, distinct))
            most = max([most] + [q[0].shape[0] for q in sides if q[2] is not None])
            self._plan.append((lo, b.shape[0], sides, torch.cat([h, t]).view(-1, 1),
                               torch.from_numpy(flat) if flat.shape[0] else None))
        self._scores = torch.empty(2 * min(self.batch_size, trip.shape[0]), n_entities, dtype=dtype)
        self._distinct = torch.empty(most, n_entities, dtype=dtype)

    @torch.no_grad()
    def totals(self, model: Model) -> tuple[float, float]:
        """(filtered MRR, Hits@10) over both sides, as :func:`evaluate`'s ``mrr`` and ``hits10``."""
        n = self.triples.shape[0]
        if self._n_entities != model.n_entities or self._dtype != model.ent.dtype:
            self._make(model.n_entities, model.ent.dtype, model.rank_rows_alone)
        both = np.empty(2 * n)  # head ranks, then tail ranks
        ent_t = model.ent.t()
        for lo, m, sides, target, flat in self._plan:
            scores = self._scores[:2 * m]
            for heads, (anchor, r, inverse), rows in zip((True, False), sides, (scores[:m], scores[m:])):
                q = model.rank_queries(anchor, r, heads)
                if inverse is None:
                    torch.mm(q, ent_t, out=rows)
                else:
                    distinct = torch.mm(q, ent_t, out=self._distinct[:anchor.shape[0]])
                    torch.index_select(distinct, 0, inverse, out=rows)
            if flat is not None:
                scores.view(-1).index_fill_(0, flat, float("-inf"))
            ranks = fair_ranks(scores, target).numpy()
            both[lo:lo + m], both[n + lo:n + lo + m] = ranks[:m], ranks[m:]
        summary = RankSummary.of(both)
        return summary.mrr, summary.hits10


def evaluate(model: Model | Scorer, triples: np.ndarray, filt: FilterIndex | None, relation_names: Sequence[str],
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
