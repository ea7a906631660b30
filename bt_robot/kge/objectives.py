"""What a batch is trained on: training modes, losses and weight penalties, each a registered class.

- a **training mode** (``KGEConfig.training``) turns a batch of queries into scores and their
  targets: ``1n`` (each query against every entity, its one answer), ``kvsall`` (each unique
  query against every entity, all its known answers), ``negative`` (its answer and
  ``neg_samples`` random entities);
- a **loss** (``KGEConfig.loss``) compares them: ``ce`` (softmax cross-entropy) or ``bce``
  (binary cross-entropy per score, summed over the row);
- a **weight penalty** (``KGEConfig.regulariser``) measures the rows a batch used: ``n3``
  (the model's nuclear 3-norm), ``l2``, ``none``.

:func:`objective` gives the three of a config.  A class declares what the fast path
(:mod:`bt_robot.kge.fast`) needs to know of it (``all_entities``, ``softmax``,
``hand_written``); the fast path covers a configuration iff all three say yes.  This module
does not import torch at import time (``KGEConfig`` reads the registries' names).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar, NamedTuple, TypeVar

if TYPE_CHECKING:
    import torch

    from bt_robot.kge.config import KGEConfig
    from bt_robot.kge.examples import Examples
    from bt_robot.kge.models.base import Model

__all__ = ["LOSSES", "PENALTIES", "TRAININGS", "Loss", "Objective", "Penalty", "Training", "objective"]

C = TypeVar("C", bound=type)


def _registry(kind: str) -> tuple[dict[str, type], Callable[[C], C]]:
    table: dict[str, type] = {}

    def register(cls: C) -> C:
        name = getattr(cls, "name", "")
        if not name or name in table:
            raise ValueError(f"{kind} {cls.__name__}: needs a new name, got {name!r}")
        table[name] = cls
        return cls

    return table, register


# -- losses ---------------------------------------------------------------------------------
class Loss:
    """A loss of a batch's scores: ``softmax`` (the fast path's cross-entropy), and whether
    KvsAll's targets are each row divided by its number of answers (``normalised_targets``)."""

    name: ClassVar[str] = ""
    softmax: ClassVar[bool] = False
    normalised_targets: ClassVar[bool] = False

    def one(self, scores: torch.Tensor, target: torch.Tensor, ls: float) -> torch.Tensor:
        """The mean loss of rows whose answer is the entity ``target`` (label smoothing ``ls``)."""
        raise NotImplementedError

    def rows(self, scores: torch.Tensor, y: torch.Tensor, ls: float) -> torch.Tensor:
        """The mean loss of rows with target rows ``y``."""
        raise NotImplementedError

    def first(self, scores: torch.Tensor) -> torch.Tensor:
        """The mean loss of rows whose first score is the true one (negative sampling)."""
        raise NotImplementedError

    def first_and_grad(self, scores: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`first`'s value and its gradient w.r.t. ``scores``, by hand (no autograd)."""
        raise NotImplementedError


LOSSES, _register_loss = _registry("loss")


@_register_loss
class CrossEntropy(Loss):
    """Softmax cross-entropy over the row's scores."""

    name = "ce"
    softmax = True
    normalised_targets = True

    def one(self, scores: torch.Tensor, target: torch.Tensor, ls: float) -> torch.Tensor:
        """``-log softmax`` of the answer."""
        import torch.nn.functional as F

        return F.cross_entropy(scores, target, label_smoothing=ls)

    def rows(self, scores: torch.Tensor, y: torch.Tensor, ls: float) -> torch.Tensor:
        """Cross-entropy against the (normalised) target rows."""
        import torch.nn.functional as F

        return F.cross_entropy(scores, y, label_smoothing=ls)

    def first(self, scores: torch.Tensor) -> torch.Tensor:
        """Cross-entropy with the first column as the answer."""
        import torch
        import torch.nn.functional as F

        return F.cross_entropy(scores, torch.zeros(scores.shape[0], dtype=torch.long))

    def first_and_grad(self, scores: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``-mean log softmax[:, 0]`` and ``(softmax - e_0) / B``."""
        import torch

        B = scores.shape[0]
        logp = torch.log_softmax(scores, 1)
        ds = logp.exp()
        ds[:, 0] -= 1.0
        return -logp[:, 0].sum() / B, ds.div_(B)


@_register_loss
class BinaryCrossEntropy(Loss):
    """Binary cross-entropy of every score, summed over a row, averaged over rows."""

    name = "bce"

    def _bce(self, scores: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        import torch.nn.functional as F

        return F.binary_cross_entropy_with_logits(scores, y, reduction="sum") / scores.shape[0]

    def one(self, scores: torch.Tensor, target: torch.Tensor, ls: float) -> torch.Tensor:
        """A one-hot row, smoothed towards ``1 / N``."""
        import torch

        y = torch.zeros_like(scores)
        y[torch.arange(scores.shape[0]), target] = 1.0
        return self.rows(scores, y, ls)

    def rows(self, scores: torch.Tensor, y: torch.Tensor, ls: float) -> torch.Tensor:
        """0/1 target rows, smoothed towards ``1 / N``."""
        y = y * (1 - ls) + ls / scores.shape[1]
        return self._bce(scores, y)

    def first(self, scores: torch.Tensor) -> torch.Tensor:
        """1 for the first column, 0 for the sampled ones."""
        import torch

        y = torch.zeros_like(scores)
        y[:, 0] = 1.0
        return self._bce(scores, y)

    def first_and_grad(self, scores: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The value of :meth:`first` and ``(sigmoid - y) / B``."""
        import torch

        y = torch.zeros_like(scores)
        y[:, 0] = 1.0
        return self._bce(scores, y), torch.sigmoid(scores).sub_(y).div_(scores.shape[0])


# -- training modes ---------------------------------------------------------------------------
class Training:
    """A training mode: the examples it trains on (``kvsall``: one per unique query), whether a
    query is scored against every entity (``all_entities``), and a batch's loss."""

    name: ClassVar[str] = ""
    kvsall: ClassVar[bool] = False
    all_entities: ClassVar[bool] = True
    row_wise: ClassVar[bool] = False  # a batch reads some rows only: kge/sparse.py can step just those

    def loss(self, model: Model, q: torch.Tensor, ex: Examples, idx: torch.Tensor | slice, loss: Loss,
             cfg: KGEConfig, g: torch.Generator) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """(the batch's loss, its scores against every entity or None, the answers' rows or None)."""
        raise NotImplementedError

    def fast_targets(self, model: Model, ex: Examples, idx: torch.Tensor | slice) -> torch.Tensor:
        """The ``target`` argument of :func:`bt_robot.kge.fast.all_entities_ce`."""
        raise NotImplementedError


TRAININGS, _register_training = _registry("training mode")


@_register_training
class OneToN(Training):
    """1-N: each (triple, side) query scored against every entity, one answer."""

    name = "1n"

    def loss(self, model: Model, q: torch.Tensor, ex: Examples, idx: torch.Tensor | slice, loss: Loss,
             cfg: KGEConfig, g: torch.Generator) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """The loss of each query's one answer."""
        import torch.nn.functional as F

        scores = q @ model.ent.T
        tgt = ex.target[idx]
        return loss.one(scores, tgt, cfg.label_smoothing), scores, F.embedding(tgt, model.ent)

    def fast_targets(self, model: Model, ex: Examples, idx: torch.Tensor | slice) -> torch.Tensor:
        """The answers' ids."""
        return ex.target[idx]


@_register_training
class KvsAll(Training):
    """KvsAll: each unique query scored against every entity, all its known answers as targets."""

    name = "kvsall"
    kvsall = True

    def loss(self, model: Model, q: torch.Tensor, ex: Examples, idx: torch.Tensor | slice, loss: Loss,
             cfg: KGEConfig, g: torch.Generator) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """The loss against the multi-hot rows (normalised when the loss wants them so)."""
        from bt_robot.kge.examples import kvsall_targets

        scores = q @ model.ent.T
        y = kvsall_targets(ex, idx, q.shape[0], model.n_entities, model.ent.dtype, loss.normalised_targets)
        return loss.rows(scores, y, cfg.label_smoothing), scores, None

    def fast_targets(self, model: Model, ex: Examples, idx: torch.Tensor | slice) -> torch.Tensor:
        """The normalised multi-hot rows."""
        from bt_robot.kge.examples import kvsall_targets

        e = ex.ent[idx]
        return kvsall_targets(ex, idx, e.shape[0], model.n_entities, model.ent.dtype, True)


@_register_training
class NegativeSampling(Training):
    """Each query against its answer and ``neg_samples`` uniformly random entities."""

    name = "negative"
    all_entities = False
    row_wise = True

    def loss(self, model: Model, q: torch.Tensor, ex: Examples, idx: torch.Tensor | slice, loss: Loss,
             cfg: KGEConfig, g: torch.Generator) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """The loss with the answer in the first column."""
        import torch
        import torch.nn.functional as F

        tgt = ex.target[idx]
        B = tgt.shape[0]
        neg = torch.randint(0, model.n_entities, (B, cfg.neg_samples), generator=g)
        cand = torch.cat([tgt.view(-1, 1), neg], 1)
        scores = (q.unsqueeze(1) * F.embedding(cand, model.ent)).sum(-1)
        return loss.first(scores), None, F.embedding(tgt, model.ent)


# -- weight penalties -------------------------------------------------------------------------
class Penalty:
    """A penalty on the rows a batch used, ``weight * value / B``; ``hand_written``: the fast
    path computes it (as N3's, with ``fast_weight``)."""

    name: ClassVar[str] = ""
    hand_written: ClassVar[bool] = False

    def add(self, loss: torch.Tensor, model: Model, xs: list[torch.Tensor], weight: float, B: int) -> torch.Tensor:
        """``loss`` plus the penalty of the rows ``xs``."""
        raise NotImplementedError

    def fast_weight(self, weight: float) -> float:
        """The N3 weight the fast path uses for this penalty."""
        return 0.0


PENALTIES, _register_penalty = _registry("regulariser")


@_register_penalty
class N3(Penalty):
    """The model's nuclear 3-norm of the rows (Lacroix et al. 2018)."""

    name = "n3"
    hand_written = True

    def add(self, loss: torch.Tensor, model: Model, xs: list[torch.Tensor], weight: float, B: int) -> torch.Tensor:
        """``+ w N3 / B``."""
        return loss + weight * model.n3(*xs) / B

    def fast_weight(self, weight: float) -> float:
        """N3 is the fast path's own."""
        return weight if weight > 0 else 0.0


@_register_penalty
class L2(Penalty):
    """Squared L2 of the rows."""

    name = "l2"

    def add(self, loss: torch.Tensor, model: Model, xs: list[torch.Tensor], weight: float, B: int) -> torch.Tensor:
        """``+ w sum x^2 / B``."""
        return loss + weight * sum((x ** 2).sum() for x in xs) / B


@_register_penalty
class NoPenalty(Penalty):
    """No penalty."""

    name = "none"
    hand_written = True

    def add(self, loss: torch.Tensor, model: Model, xs: list[torch.Tensor], weight: float, B: int) -> torch.Tensor:
        """``loss`` as it is."""
        return loss


class Objective(NamedTuple):
    """The training mode, loss and weight penalty of a config."""

    training: Training
    loss: Loss
    penalty: Penalty


def objective(cfg: KGEConfig) -> Objective:
    """The registered classes ``cfg`` names (validated by ``KGEConfig``)."""
    return Objective(TRAININGS[cfg.training](), LOSSES[cfg.loss](), PENALTIES[cfg.regulariser]())
