"""The protocol every knowledge-graph embedding model follows: :class:`Model`.

A model holds three growable tables, always under these names (the learner, the continual
strategies, the optimiser's state and checkpoints address them by name):

- ``ent``: one row of ``dim`` floats per entity;
- ``rel``: one row of :attr:`Model.rel_width` floats per relation;
- ``rel_inv``: the same per relation for its inverse when ``reciprocal`` (answering
  ``(?, r, t)`` as ``(t, r^-1, ?)``, Lacroix et al. 2018), else empty.

A model is a score function written as a *tail query* (:meth:`Model.tail_query`): a vector
``q`` of ``dim`` floats with ``score(h, r, t) = q . t`` for every t, so that one query is
scored against every entity by a matrix product; :meth:`Model.head_query` is the same for
the head side (used without reciprocal relations).  Everything else here (scores of both
sides, growth, the regulariser's rows, a frozen copy) is written once over those two.

What a model declares:

- :attr:`Model.has_fast_path`: whether :mod:`bt_robot.kge.fast`'s hand-written gradient
  covers its score function: then it writes :meth:`Model.fast_queries` (the batch's tail
  queries and N3, without autograd) and :meth:`Model.fast_query_grads` (their transposes);
  otherwise training uses autograd, the reference path;
- :meth:`Model.penalty_rows`: which rows a batch's weight regulariser (N3 or L2) measures;
- :meth:`Model.n3`: its nuclear 3-norm of those rows.

A new model is one file in this package with one class decorated by
:func:`bt_robot.kge.models.register` (see the package's docstring).
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch import nn

Tables = dict[str, torch.Tensor]
Work = dict[Any, Any]  # buffers a training keeps across its batches: see Model.fast_queries


def work_buffer(work: Work | None, key: str, shape: tuple[int, ...], like: torch.Tensor,
                dtype: torch.dtype | None = None) -> torch.Tensor:
    """A ``shape`` tensor of ``dtype`` (default: ``like``'s) kept in ``work`` under ``key`` (reused
    by the next batch; made again if the shape or dtype changes), else (no ``work``) a fresh one."""
    dtype = like.dtype if dtype is None else dtype
    if work is None:
        return like.new_empty(shape, dtype=dtype)
    buf = work.get(key)
    if buf is None or buf.shape != shape or buf.dtype != dtype:
        buf = work[key] = like.new_empty(shape, dtype=dtype)
    return buf


class Model(nn.Module):
    """The protocol of a model, with what is common to every one (see the module docstring)."""

    name: ClassVar[str] = ""  # the registry's name, ``KGEConfig.model``
    summary: ClassVar[str] = ""  # one line for docs and ``--help``
    has_fast_path: ClassVar[bool] = False
    # whether each row of rank_queries is computed alone (elementwise over the batch's rows), so
    # that ranking may score a batch's distinct queries only (evaluation.ValidRanker); RESCAL's
    # grouped per-relation products depend on how many rows each relation has
    rank_rows_alone: ClassVar[bool] = True

    def __init__(self, n_entities: int, n_relations: int, dim: int, reciprocal: bool = True,
                 init_scale: float = 0.1, generator: torch.Generator | None = None) -> None:
        super().__init__()
        self.dim = dim
        self.reciprocal = reciprocal
        self.init_scale = init_scale
        self.setup()
        self.ent = nn.Parameter(self._init(n_entities, self.dim, generator))
        self.rel = nn.Parameter(self._init(n_relations, self.rel_width, generator))
        self.rel_inv = nn.Parameter(self._init(n_relations if reciprocal else 0, self.rel_width, generator))

    def setup(self) -> None:
        """Model-specific set-up before the tables are made (buffers, the block layout)."""

    @property
    def rel_width(self) -> int:
        """Floats per relation row (``dim`` unless the model says otherwise)."""
        return self.dim

    def _init(self, n: int, width: int, generator: torch.Generator | None) -> torch.Tensor:
        return torch.randn(n, width, generator=generator) * self.init_scale

    @property
    def n_entities(self) -> int:
        """Rows of the entity table."""
        return self.ent.shape[0]

    @property
    def n_relations(self) -> int:
        """Rows of the (forward) relation table."""
        return self.rel.shape[0]

    # -- the score function: what a model writes ----------------------------------------
    def tail_query(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """q with ``score(h, r, t) = q . t`` for every t (rows of h and r, broadcast)."""
        raise NotImplementedError

    def head_query(self, t: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """p with ``score(h, r, t) = h . p`` for every h."""
        raise NotImplementedError

    def tail_query_nograd(self, h: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
        """:meth:`tail_query` without autograd (a model may write a cheaper form)."""
        with torch.no_grad():
            return self.tail_query(h, r)

    # -- the fast path (models with ``has_fast_path``) ------------------------------------
    def fast_queries(self, ent: torch.Tensor, rel: torch.Tensor, rel_inv: torch.Tensor, e: torch.Tensor,
                     rq: torch.Tensor, tail: torch.Tensor | None, w: float,
                     work: Work | None = None) -> tuple[torch.Tensor, torch.Tensor | None, Any]:
        """Without autograd: the tail queries ``q`` of ``(e, rq)`` (reciprocal: ``rq >= len(rel)``
        asks ``rel_inv``), the N3 of the rows the batch uses when ``w > 0`` (else None) — the
        query entities, the answers ``tail`` (single targets, or None) and the query relations,
        each counted once per query, as :meth:`penalty_rows` and :meth:`n3` measure them — and
        what :meth:`fast_query_grads` needs.

        ``work``: a dict the caller keeps across batches whose step completes (gradients and
        optimiser step) before the next call; a model may keep its buffers there and return
        tensors in them, overwritten by the next call.  None: fresh tensors."""
        raise NotImplementedError(f"{type(self).__name__} has no fast path")

    def fast_dq_out(self, saved: Any) -> torch.Tensor | None:
        """A buffer of ``q``'s shape for the loss's gradient w.r.t. ``q`` to be written into
        before :meth:`fast_query_grads` (None: the caller allocates it)."""
        return None

    def fast_query_grads(self, d_ent: torch.Tensor, dq: torch.Tensor, saved: Any,
                         pen: float | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Given ``dq``, the loss's gradient w.r.t. :meth:`fast_queries`' ``q``: add the
        gradients of the query entity rows and ``pen / 3`` times N3's gradient (``pen = 3 w
        grad / B``) into ``d_ent`` in place; return the gradients of ``rel`` and ``rel_inv``."""
        raise NotImplementedError(f"{type(self).__name__} has no fast path")

    def penalty_rows(self, ee: torch.Tensor, rr: torch.Tensor, tail: torch.Tensor | None) -> list[torch.Tensor]:
        """The row sets a batch's weight regulariser measures: the query entities ``ee``, the
        query relations ``rr`` and the single targets ``tail`` (1-N, negative sampling)."""
        return [torch.cat([ee, rr] + ([tail] if tail is not None else []), 0)]

    def n3(self, *xs: torch.Tensor) -> torch.Tensor:
        """Nuclear 3-norm of the rows ``xs`` (Lacroix et al. 2018); here ``sum |x|^3`` per float."""
        total = xs[0].new_zeros(())
        for x in xs:
            total = total + (x.abs() ** 3).sum()
        return total

    # -- written once over the queries ----------------------------------------------------
    def score_hrt(self, h: torch.Tensor, r: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """Scores of id triples (forward relations)."""
        return (self.tail_query(self.ent[h], self.rel[r]) * self.ent[t]).sum(-1)

    def score_tails(self, h: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores of (h, r, every entity)."""
        e = self.ent if ent is None else ent
        return self.tail_query(e.index_select(0, h), self.rel.index_select(0, r)) @ e.T

    def score_heads(self, t: torch.Tensor, r: torch.Tensor, ent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, n_entities) scores for (every entity, r, t): via r^-1 when reciprocal."""
        e = self.ent if ent is None else ent
        rows = e.index_select(0, t)
        if self.reciprocal:
            return self.tail_query(rows, self.rel_inv.index_select(0, r)) @ e.T
        return self.head_query(rows, self.rel.index_select(0, r)) @ e.T

    def rank_queries(self, anchor: torch.Tensor, r: torch.Tensor, heads: bool) -> torch.Tensor:
        """Without autograd, the queries ``q`` whose product ``q @ ent.T`` is :meth:`score_heads`
        (``heads``) or :meth:`score_tails` of ``(anchor, r)``, bit for bit: what ranking writes
        into a buffer of its own (:class:`bt_robot.kge.evaluation.ValidRanker`).  A model
        whose scores are not such a product of its own queries writes its own form."""
        with torch.no_grad():
            rows = self.ent.index_select(0, anchor)
            if not heads:
                return self.tail_query(rows, self.rel.index_select(0, r))
            if self.reciprocal:
                return self.tail_query(rows, self.rel_inv.index_select(0, r))
            return self.head_query(rows, self.rel.index_select(0, r))

    def all_relations(self) -> torch.Tensor:
        """Forward rows then inverse rows: query index ``r + n_relations`` is ``r^-1``."""
        return torch.cat([self.rel, self.rel_inv], 0) if self.reciprocal else self.rel

    # -- growth and copies ----------------------------------------------------------------
    def grow(self, n_entities: int, n_relations: int, generator: torch.Generator | None = None) -> dict[str, int]:
        """Append rows up to the given sizes; earlier rows are copied bit for bit.

        Returns the old row counts by parameter name (for moving optimiser state).
        """
        old = {"ent": self.n_entities, "rel": self.n_relations, "rel_inv": self.rel_inv.shape[0]}
        want = {"ent": n_entities, "rel": n_relations, "rel_inv": n_relations if self.reciprocal else 0}
        for name, n in want.items():
            p: nn.Parameter = getattr(self, name)
            if n > p.shape[0]:
                extra = self._init(n - p.shape[0], p.shape[1], generator)
                setattr(self, name, nn.Parameter(torch.cat([p.data, extra], 0)))
        return old

    def init_entities_like(self, rows: dict[int, list[tuple[int, float]]]) -> None:
        """Set each entity row ``i`` of ``rows`` to the weighted mean of its neighbours' rows
        (``[(row, weight), ...]``, weights > 0). The whole row is averaged, so every part of it
        (ANALOGY's and ComplEx's blocks, RESCAL's vector) starts near its neighbours."""
        with torch.no_grad():
            for i, like in rows.items():
                ids = torch.tensor([j for j, _ in like], dtype=torch.long)
                w = torch.tensor([float(x) for _, x in like], dtype=self.ent.dtype)
                self.ent.data[i] = (w[:, None] * self.ent.data[ids]).sum(0) / w.sum()

    def load_tables(self, tables: Tables, requires_grad: bool = True) -> None:
        """Take ``tables`` (``ent``, ``rel``, ``rel_inv``) as this model's parameters."""
        for name, table in tables.items():
            setattr(self, name, nn.Parameter(table, requires_grad=requires_grad))

    @classmethod
    def frozen(cls, tables: Tables, dim: int, reciprocal: bool) -> Model:
        """A model of this class over ``tables`` without gradients (a distillation teacher)."""
        m = cls(0, 0, dim, reciprocal)
        m.load_tables(tables, requires_grad=False)
        return m
