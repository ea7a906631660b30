"""Continual-learning strategies behind one interface, combinable with ``+``.

A strategy is one *data* part (the registry :data:`bt_robot.kge.data_parts.REGISTRY`, one
class each), which chooses the triples a session trains on:

- ``finetune``: the new session's triples alone (the classical setting; it forgets);
- ``offline``: every triple seen so far, from a fresh initialisation (joint retraining, the
  upper bound);
- ``replay``: the new triples plus a bounded reservoir sample of earlier ones;

and any number of *regulariser* parts (the registry :data:`bt_robot.kge.regularisers.REGISTRY`,
one class each), which add a penalty holding what the previous session learnt:

- ``l2``: ``w * sum (theta - theta*)^2``;
- ``ewc``: ``w * sum F (theta - theta*)^2`` with F the diagonal empirical Fisher
  information (squared gradients, accumulated over sessions, normalised to mean 1);
- ``distill``: knowledge distillation (as in "learning without forgetting"): on a fresh
  batch of earlier queries (random (entity, relation) pairs, or the replay buffer's own
  queries), ``w * KL(p* || p)`` between the previous session's and the current model's softmax
  (over the earlier entities, or over all with new ones given probability 0): see
  :class:`Distiller`.  It holds what the model *answered*, not its weights, so rows stay free
  to move.

State (buffers, anchors, importances) is plain tensors, saved and restored exactly.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from bt_robot.kge import fast
from bt_robot.kge.data_parts import REGISTRY as DATA
from bt_robot.kge.data_parts import DataPart
from bt_robot.kge.models import DEFAULT, model_class
from bt_robot.kge.models.base import Model
from bt_robot.kge.regularisers import REGISTRY, Regulariser, Settings
from bt_robot.kge.strategy_names import ALL_STRATEGIES, DATA_PARTS, REG_PARTS, parse_strategy
from bt_robot.kge.training import PRECOMPUTE_LIMIT  # teacher probabilities (queries x entities) too
from bt_robot.kge.triples import unique_rows

__all__ = ["ALL_STRATEGIES", "DATA_PARTS", "REG_PARTS", "Distiller", "Strategy", "StrategyPenalty", "parse_strategy"]


class Strategy:
    """The combined strategy: call :meth:`session_triples`, train with :meth:`penalty`, then :meth:`after_session`."""

    def __init__(self, spec: str, replay_size: int, weight: float, *, distill_queries: str,
                 distill_over: str, distill_every: int, distill_mode: str, model: str = DEFAULT) -> None:
        self.spec = spec
        self.distill_queries, self.distill_over, self.distill_every = distill_queries, distill_over, distill_every
        self.distill_mode = distill_mode
        self.data, self.regs = parse_strategy(spec)
        self.data_part: DataPart = DATA[self.data]()
        self.replay_size = replay_size
        self.weight = weight
        self.seen = np.zeros((0, 3), dtype=np.int64)       # offline: everything so far
        self.buffer = np.zeros((0, 3), dtype=np.int64)     # replay: reservoir sample
        self.n_offered = 0                                 # replay: triples offered to the reservoir
        self.anchor: dict[str, torch.Tensor] = {}          # the previous session's tables (any regulariser)
        settings = Settings(weight, distill_queries, distill_over, distill_every, distill_mode, model)
        # in the registry's order, whatever the spec's (so a penalty's terms always add in one order)
        self.regularisers: list[Regulariser] = [cls(settings) for name, cls in REGISTRY.items() if name in self.regs]

    def regulariser(self, name: str) -> Regulariser:
        """The strategy's regulariser of that name (KeyError when it has none)."""
        for r in self.regularisers:
            if r.name == name:
                return r
        raise KeyError(f"strategy {self.spec!r} has no regulariser {name!r}")

    @classmethod
    def from_config(cls, c) -> "Strategy":
        """The strategy a :class:`bt_robot.kge.config.KGEConfig` describes (its defaults are the
        library's; the constructor has none of its own, so the two cannot disagree)."""
        return cls(c.strategy, c.replay_size, c.cl_weight, distill_queries=c.distill_queries,
                   distill_over=c.distill_over, distill_every=c.distill_every, distill_mode=c.distill_mode, model=c.model)

    @property
    def reinitialise(self) -> bool:
        """Whether each session starts from a fresh model (offline)."""
        return self.data_part.reinitialise

    def session_triples(self, new: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(triples trained every epoch, replayed earlier triples or None) for this session."""
        return self.data_part.session_triples(self, new)

    def forget(self, ids: np.ndarray) -> int:
        """Drops these (h, r, t) id rows from the replay buffer and the seen set (a retracted
        fact is not replayed or retrained); returns how many rows were dropped."""
        drop = {tuple(x) for x in np.asarray(ids, dtype=np.int64).reshape(-1, 3).tolist()}
        before = self.seen.shape[0] + self.buffer.shape[0]
        for name in ("seen", "buffer"):
            rows = getattr(self, name)
            keep = [x for x in rows.tolist() if tuple(x) not in drop]
            setattr(self, name, np.array(keep, dtype=np.int64).reshape(-1, 3))
        return before - self.seen.shape[0] - self.buffer.shape[0]

    def penalty_fn(self) -> StrategyPenalty | None:
        """The session's penalty (None: no regulariser, or no previous session to hold)."""
        if not self.regularisers or not self.anchor:
            return None
        gen = torch.Generator().manual_seed(int(self.n_offered) + 7919 * int(self.anchor["ent"].shape[0]))
        for r in self.regularisers:
            r.start_session(self.anchor, self.buffer, gen)
        return StrategyPenalty(self.regularisers)

    def after_session(self, model: Model, new: np.ndarray, g: torch.Generator,
                      grad_fn: Callable[[], dict[str, torch.Tensor]] | None = None) -> None:
        """Update the buffer / seen set, the anchors, then each regulariser (ewc: the importances)."""
        self.data_part.after_session(self, new, g)
        if self.regularisers:
            self.anchor = {n: getattr(model, n).detach().clone() for n in ("ent", "rel", "rel_inv")}
            for r in self.regularisers:
                r.after_session(model, grad_fn)

    # -- checkpointing -----------------------------------------------------------------
    def state_dict(self) -> dict[str, object]:
        """Buffer, seen set, anchors and each regulariser's state (``regularisers``: name -> state)."""
        return {"spec": self.spec, "replay_size": self.replay_size, "weight": self.weight,
                "seen": torch.as_tensor(self.seen), "buffer": torch.as_tensor(self.buffer),
                "n_offered": self.n_offered, "anchor": self.anchor,
                "regularisers": {r.name: r.state_dict() for r in self.regularisers}}

    def load_state_dict(self, d: dict[str, object]) -> None:
        """Restore :meth:`state_dict`'s output (or that of a checkpoint from before the registry,
        which kept EWC's ``fisher`` at the top level)."""
        self.seen = d["seen"].numpy().reshape(-1, 3)  # type: ignore[attr-defined]
        self.buffer = d["buffer"].numpy().reshape(-1, 3)  # type: ignore[attr-defined]
        self.n_offered = int(d["n_offered"])  # type: ignore[call-overload]
        self.anchor = dict(d["anchor"])  # type: ignore[call-overload]
        states: dict[str, dict[str, object]] = d.get("regularisers") or {r.name: d for r in self.regularisers}  # type: ignore[assignment]
        for r in self.regularisers:
            r.load_state_dict(states.get(r.name, {}))


class Distiller:
    """Knowledge distillation from the previous session's model (the teacher, frozen for the session).

    Each call draws ``n`` earlier queries ``(e, rq)`` (entity < n_e, query relation ``r`` or
    ``r + n_r`` for its inverse, r < n_r; the teacher's sizes) and measures
    ``weight * KL(p_teacher || p_student)`` between the two models' softmax rows.  Queries:
    uniformly random (entity, relation) pairs, or with ``pool`` (earlier triples: the replay
    buffer) the pool's own (h, r) and (t, r^-1) queries, whose teacher rows are computed once
    per session.  Softmax over the earlier entities, or with ``over_all`` over every entity of
    the student, the teacher giving the new ones probability 0 (so new rows are held from
    outranking an earlier query's answers).  ``every`` > 1 distils on one call in ``every``.

    :meth:`loss` is the autograd form; :meth:`value_and_grads` the same value with its gradient
    written by hand (that of a soft-target cross-entropy, ``(softmax - p_teacher) / n`` w.r.t.
    the student's scores: the KL differs from it by the teacher's entropy, a constant, added
    back to the value), for the training loop's direct path.  Both draw the same queries in the
    same order.

    ``merged`` (learning without forgetting's own form, Li & Hoiem 2016): no separate batch;
    the training loop calls :meth:`merge` with the session's training triples (new and
    replayed), which computes the teacher's rows of every earlier query among them once, and
    adds ``weight * KL`` on each training row that has one to the batch's loss
    (:meth:`soft`, consumed by ``fast.all_entities_ce``).  Once merged, :meth:`loss` and
    :meth:`value_and_grads` distil nothing.  Needs ``over_all`` (the batch's softmax is over
    every entity).
    """

    def __init__(self, anchor: dict[str, torch.Tensor], weight: float, gen: torch.Generator, n: int = 128,
                 pool: np.ndarray | None = None, over_all: bool = False, every: int = 1,
                 merged: bool = False, model: str = DEFAULT) -> None:
        self.ent, self.rel, self.rel_inv = anchor["ent"], anchor["rel"], anchor["rel_inv"]
        self.n_e, self.n_r = int(self.ent.shape[0]), int(self.rel.shape[0])
        self.reciprocal = self.rel_inv.shape[0] > 0 or self.n_r == 0
        self.teacher = model_class(model).frozen(anchor, int(self.ent.shape[1]), self.reciprocal)
        self.weight, self.gen, self.n, self.over_all = weight, gen, n, over_all
        self.every, self.calls = every, 0
        self.merged, self.active = merged and over_all, False
        self.table: torch.Tensor | None = None
        self.table_sum: torch.Tensor | None = None
        self.table_const: torch.Tensor | None = None
        self.lut: torch.Tensor | None = None
        self.pool_e: torch.Tensor | None = None
        self.pool_rq: torch.Tensor | None = None
        self.pool_p: torch.Tensor | None = None
        self.pool_fits = False
        if pool is not None and pool.shape[0]:
            h, r, t = pool[:, 0], pool[:, 1], pool[:, 2]
            q = unique_rows(np.stack([np.concatenate([h, t]), np.concatenate([r, r + self.n_r])], 1))
            self.pool_e, self.pool_rq = torch.as_tensor(q[:, 0]), torch.as_tensor(q[:, 1])
            # the teacher is frozen: its rows of the pool once per session, on the first draw
            # (never, when merge() takes over); above the limit, each draw's rows
            self.pool_fits = q.shape[0] * self.n_e <= PRECOMPUTE_LIMIT

    # -- merged into the training batch ---------------------------------------------------
    def _teacher_rq(self, e: torch.Tensor, rq: torch.Tensor, n_r_student: int) -> tuple[torch.Tensor, torch.Tensor]:
        """(is an earlier query, the teacher's query relation) of student queries ``(e, rq)``."""
        inv = rq >= n_r_student
        r = torch.where(inv, rq - n_r_student, rq)
        return (e < self.n_e) & (r < self.n_r), r + inv.long() * self.n_r

    def merge(self, model: Model, triples: np.ndarray) -> bool:
        """Take over distillation for the session: the teacher's rows (times ``weight``, padded
        with zeros for the new entities) of the earlier queries ``(h, r)`` / ``(t, r^-1)`` of
        ``triples`` (student ids), once.  False (nothing changes) when not ``merged``, on an empty
        set, or over :data:`PRECOMPUTE_LIMIT` floats."""
        if not self.merged or self.n_r == 0:
            return False
        R, two = model.n_relations, 2 * self.n_r
        t = torch.as_tensor(triples)
        e = torch.cat([t[:, 0], t[:, 2]])
        rq = torch.cat([t[:, 1], t[:, 1] + R])
        ok, trq = self._teacher_rq(e, rq, R)
        keys = torch.unique(e[ok] * two + trq[ok])
        Q, N = int(keys.shape[0]), model.n_entities
        if Q == 0 or (Q + 1) * N > PRECOMPUTE_LIMIT:
            return False
        p = self._teacher_probs(keys // two, keys % two)
        w = self.weight
        self.table = torch.zeros(Q + 1, N, dtype=model.ent.dtype)
        self.table[:Q, : self.n_e] = w * p
        self.table_sum = torch.cat([torch.full((Q,), float(w)), torch.zeros(1)]).to(model.ent.dtype)
        self.table_const = torch.cat([w * self._plogp(p), torch.zeros(1)]).to(model.ent.dtype)
        self.lut = torch.full((self.n_e * two,), Q, dtype=torch.long)
        self.lut[keys] = torch.arange(Q)
        self.active = True
        return True

    def rows(self, e: torch.Tensor, rq: torch.Tensor, n_r_student: int) -> torch.Tensor:
        """Each student query's row of the merged table (its last, all-zero row: no teacher row)."""
        assert self.lut is not None and self.table_sum is not None
        ok, trq = self._teacher_rq(e, rq, n_r_student)
        key = torch.where(ok, e * (2 * self.n_r) + trq, 0)
        return torch.where(ok, self.lut[key], self.lut.new_full((), int(self.table_sum.shape[0]) - 1))

    def soft(self, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(weight * p_teacher, weight or 0, sum of weight * p log p)`` of table ``rows``: the
        ``soft`` argument of ``fast.all_entities_ce``."""
        assert self.table is not None and self.table_sum is not None and self.table_const is not None
        return self.table.index_select(0, rows), self.table_sum[rows], self.table_const[rows].sum()

    def _teacher_probs(self, e: torch.Tensor, rq: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            if self.reciprocal:
                q = self.teacher.tail_query_nograd(self.ent.index_select(0, e),
                                                   self.teacher.all_relations().index_select(0, rq))
                return torch.softmax(torch.mm(q, self.ent.t()), 1)
            return self._scores(self.teacher, e, rq, self.ent).softmax(1)

    def draw(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(e, rq, p_teacher)`` for ``n`` fresh random earlier queries."""
        n, g = self.n, self.gen
        if self.pool_e is not None and self.pool_rq is not None:
            i = torch.randint(0, self.pool_e.shape[0], (n,), generator=g)
            e, rq = self.pool_e[i], self.pool_rq[i]
            if self.pool_p is None and self.pool_fits and not self.active:  # no randomness: the draws are unchanged
                self.pool_p = self._teacher_probs(self.pool_e, self.pool_rq)
            return e, rq, (self.pool_p[i] if self.pool_p is not None else self._teacher_probs(e, rq))
        e = torch.randint(0, self.n_e, (n,), generator=g)
        r = torch.randint(0, self.n_r, (n,), generator=g)
        heads = torch.rand(n, generator=g) < 0.5
        rq = torch.where(heads, r + self.n_r, r)
        return e, rq, self._teacher_probs(e, rq)

    def _scores(self, model: Model, e: torch.Tensor, rq: torch.Tensor, ent: torch.Tensor) -> torch.Tensor:
        n_r = self.n_r
        if model.reciprocal:
            rel = torch.cat([model.rel[:n_r], model.rel_inv[:n_r]])
            return model.tail_query(ent[e], rel[rq]) @ ent.T
        heads, r = rq >= n_r, torch.where(rq >= n_r, rq - n_r, rq)
        return torch.where(heads.unsqueeze(1), model.score_heads(e, r, ent), model.score_tails(e, r, ent))

    @staticmethod
    def _plogp(pt: torch.Tensor) -> torch.Tensor:
        """``sum p log p`` of each of the teacher's rows (minus its entropy)."""
        return (pt * pt.clamp_min(1e-12).log()).sum(1)

    @staticmethod
    def _entropy_term(pt: torch.Tensor) -> torch.Tensor:
        """``mean sum p log p`` of the teacher's rows (KL = cross-entropy + this)."""
        return Distiller._plogp(pt).mean()

    def _skip(self) -> bool:
        """Count a call; True when this one distils nothing (all but every ``every``-th)."""
        self.calls += 1
        return (self.calls - 1) % self.every != 0

    def _draw_for(self, model: Model) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, int]:
        """A fresh draw ``(e, rq, p_teacher)`` with the teacher's rows over the student's first
        ``n`` entities (every entity with ``over_all``, the new ones at 0; else the earlier
        ``n_e``), and ``n``."""
        e, rq, pt = self.draw()
        if not self.over_all:
            return e, rq, pt, self.n_e
        n = model.n_entities
        return e, rq, torch.cat([pt, pt.new_zeros(pt.shape[0], n - self.n_e)], 1), n

    def loss(self, model: Model) -> torch.Tensor:
        """``weight * KL`` on a fresh draw, with its autograd graph (0 on a skipped call)."""
        if self.active or self._skip():
            return model.ent.new_zeros(())
        e, rq, pt, n_e = self._draw_for(model)
        st = self._scores(model, e, rq, model.ent[:n_e])
        return self.weight * (-(pt * torch.log_softmax(st, 1)).sum(1).mean() + self._entropy_term(pt))

    def value_and_grads(self, model: Model) -> tuple[torch.Tensor | None, tuple[torch.Tensor, ...] | None]:
        """``weight * KL`` on a fresh draw and its gradient w.r.t. the first rows of ``ent``
        (``n_e``, or all with ``over_all``), ``rel``, ``rel_inv`` (``n_r``), by hand (reciprocal
        student with the fast path only); ``(None, None)`` on a skipped call."""
        assert model.has_fast_path  # the training loop asks this only of a model with the fast path
        if self.active or self._skip():
            return None, None
        e, rq, pt, n_e = self._draw_for(model)
        n_r = self.n_r
        ce, saved = fast.all_entities_ce(model.ent[:n_e], model.rel[:n_r], model.rel_inv[:n_r], e, rq, pt, model,
                                         0.0, 0.0)
        return self.weight * (ce + self._entropy_term(pt)), fast.all_entities_ce_grads(saved, self.weight)


class StrategyPenalty:
    """A strategy's penalty for one session: the sum of its regularisers' penalties.

    ``penalty(model)`` is the value with an autograd graph.  ``hand_gradient``: every
    regulariser also gives its gradient by hand (:meth:`value_and_grads`; the training loop's
    fast path then needs no graph).  ``in_batch``: the soft targets a regulariser trains inside
    the training batch (merged distillation), or None."""

    def __init__(self, regularisers: list[Regulariser]) -> None:
        self.regularisers = list(regularisers)
        self.hand_gradient = all(r.hand_gradient for r in self.regularisers)
        self.in_batch = next((r.in_batch for r in self.regularisers if r.in_batch is not None), None)

    def __call__(self, model: Model) -> torch.Tensor:
        """The sum of the penalties, with its autograd graph."""
        total = model.ent.new_zeros(())
        for r in self.regularisers:
            total = total + r.penalty(model)
        return total

    def value_and_grads(self, model: Model) -> tuple[torch.Tensor | None, tuple[torch.Tensor, ...] | None]:
        """The sum's value and its gradient by hand (each term's rows padded to the longest); (None, None): nothing."""
        value: torch.Tensor | None = None
        grads: list[torch.Tensor] | None = None
        for r in self.regularisers:
            v, g = r.value_and_grads(model)
            if v is None or g is None:
                continue
            if value is None or grads is None:
                value, grads = v, list(g)
                continue
            value = value + v
            for i, part in enumerate(g):
                big, small = (grads[i], part) if grads[i].shape[0] >= part.shape[0] else (part, grads[i])
                big = big.clone()
                big[: small.shape[0]] += small
                grads[i] = big
        return value, (None if grads is None else tuple(grads))
