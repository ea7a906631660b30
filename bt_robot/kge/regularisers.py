"""The continual regularisers, one registry: a class per regulariser, registered by its name.

A regulariser adds a penalty to a session's loss that holds what the previous sessions
learnt. It is one class with the methods of :class:`Regulariser` (``start_session``,
``penalty``, ``after_session``, ``state_dict`` / ``load_state_dict``), decorated with
:func:`register`; its ``name`` then joins a strategy with ``+`` (``"replay+<name>"``), and
strategy parsing, ``KGEConfig`` validation, ``ALL_STRATEGIES`` (``experiment sessions
--strategy all``) and the docs' table (checked by a test) read it from :data:`REGISTRY`.
``tests/kge/test_regularisers.py`` trains every registered entry.

The entries: ``l2``, ``ewc``, ``distill``. This module does not import torch (the CLI and
``KGEConfig`` read the names); a regulariser's methods receive tensors and import what else
they need when they run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, TypeVar

from bt_robot.kge.config import DistillMode, DistillOver, DistillQueries

if TYPE_CHECKING:
    import numpy as np
    import torch

    from bt_robot.kge.models.base import Model
    from bt_robot.kge.strategies import Distiller

__all__ = ["EWC", "L2", "REGISTRY", "Distill", "Regulariser", "Settings", "register"]

Tables = dict[str, "torch.Tensor"]  # parameter name (ent, rel, rel_inv) -> its rows
GradFn = Callable[[], Tables]  # squared gradients of the session's loss, per parameter (EWC's Fisher)


@dataclass(frozen=True)
class Settings:
    """What a regulariser is built with (the continual fields of ``KGEConfig``)."""

    weight: float = 1.0
    distill_queries: str = "buffer"
    distill_over: str = "all"
    distill_every: int = 2
    distill_mode: str = "merged"
    model: str = "analogy"  # the model's name (a distillation teacher is one of its kind)


class Regulariser:
    """The protocol of a continual regulariser, with do-nothing defaults.

    ``start_session`` is called when a session that has a previous one begins, with the
    previous session's tables (``anchor``), the replay buffer (possibly empty) and the
    session's own generator; ``penalty(model)`` then gives the penalty with its autograd graph
    (called once per training batch); ``after_session`` runs when the session has ended (the
    model is the session's best); ``state_dict`` / ``load_state_dict`` save and restore what
    it carries across sessions (tensors and plain values), exactly.

    Optional: ``hand_gradient = True`` with :meth:`value_and_grads` (the same value with its
    gradient written by hand, so the fast path needs no autograd graph), and :attr:`in_batch`
    (soft targets trained inside the training batch, see ``training.InBatch``).
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""  # one line: the penalty, for docs and help
    hand_gradient: ClassVar[bool] = False

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.weight = settings.weight
        self.anchor: Tables = {}

    def start_session(self, anchor: Tables, buffer: np.ndarray, gen: torch.Generator) -> None:
        """A session with a previous one begins: ``anchor`` holds the previous session's tables."""
        self.anchor = anchor

    def penalty(self, model: Model) -> torch.Tensor:
        """The penalty of ``model`` now, with its autograd graph."""
        raise NotImplementedError

    def value_and_grads(self, model: Model) -> tuple[torch.Tensor | None, tuple[torch.Tensor, ...] | None]:
        """(penalty, its gradient w.r.t. the first rows of ent, rel, rel_inv), or (None, None)."""
        raise NotImplementedError

    @property
    def in_batch(self) -> Distiller | None:
        """What the training batch trains on for this penalty (None: a separate penalty)."""
        return None

    def after_session(self, model: Model, grad_fn: GradFn | None) -> None:
        """The session ended with ``model``; ``grad_fn`` gives the squared gradients of its loss."""

    def state_dict(self) -> dict[str, object]:
        """What this regulariser carries across sessions (saved with the model)."""
        return {}

    def load_state_dict(self, d: dict[str, object]) -> None:
        """Restore :meth:`state_dict`'s output."""


REGISTRY: dict[str, type[Regulariser]] = {}
R = TypeVar("R", bound=type[Regulariser])


def register(cls: R) -> R:
    """Class decorator: make ``cls`` a regulariser strategies can name (``cls.name``)."""
    if not cls.name or cls.name in REGISTRY or "+" in cls.name or cls.name != cls.name.lower():
        raise ValueError(f"regulariser {cls.__name__}: needs a new lower-case name without '+', got {cls.name!r}")
    REGISTRY[cls.name] = cls
    return cls


def _squared_distance(reg: Regulariser, model: Model, importance: Tables | None) -> torch.Tensor:
    """``weight * sum I (theta - theta_prev)^2`` over the rows that existed before (I = 1 without
    ``importance``)."""
    total = model.ent.new_zeros(())
    for name, a in reg.anchor.items():
        d2 = (getattr(model, name)[: a.shape[0]] - a) ** 2
        total = total + (d2 if importance is None else importance[name] * d2).sum()
    return reg.weight * total


@register
class L2(Regulariser):
    """``w * sum (theta - theta_prev)^2`` over the rows that existed before the session."""

    name = "l2"
    summary = "`w * sum (theta - theta_prev)^2` over rows that existed before"

    def penalty(self, model: Model) -> torch.Tensor:
        """The squared distance to the previous session's rows."""
        return _squared_distance(self, model, None)


@register
class EWC(Regulariser):
    """Elastic weight consolidation (Kirkpatrick et al. 2017): ``w * sum F (theta - theta_prev)^2``,
    F the diagonal empirical Fisher (squared gradients), accumulated over sessions, each
    session's normalised to mean 1."""

    name = "ewc"
    summary = ("`w * sum F (theta - theta_prev)^2`, F = diagonal empirical Fisher, accumulated over sessions, "
               "normalised to mean 1")

    def __init__(self, settings: Settings) -> None:
        super().__init__(settings)
        self.fisher: Tables = {}

    def penalty(self, model: Model) -> torch.Tensor:
        """The Fisher-weighted squared distance to the previous session's rows."""
        return _squared_distance(self, model, self.fisher)

    def after_session(self, model: Model, grad_fn: GradFn | None) -> None:
        """Add this session's normalised squared gradients to the importances."""
        if grad_fn is None:
            return
        for n, f in grad_fn().items():
            f = f / f.mean().clamp_min(1e-12)
            old = self.fisher.get(n)
            self.fisher[n] = f if old is None else _pad_rows(old, f.shape[0]) + f

    def state_dict(self) -> dict[str, object]:
        """The importances."""
        return {"fisher": self.fisher}

    def load_state_dict(self, d: dict[str, object]) -> None:
        """Restore the importances."""
        self.fisher = dict(d.get("fisher", {}))  # type: ignore[call-overload]


@register
class Distill(Regulariser):
    """Knowledge distillation from the previous session's model (learning without forgetting,
    Li & Hoiem 2016): ``w * KL(p_prev || p)``; see :class:`bt_robot.kge.strategies.Distiller`
    for its two modes (merged into the training batch, or a separate batch)."""

    name = "distill"
    summary = "`w * KL(p_prev || p)` (knowledge distillation; merged into the training batch or a separate batch)"
    hand_gradient = True

    def __init__(self, settings: Settings) -> None:
        super().__init__(settings)
        self.distiller: Distiller | None = None

    def start_session(self, anchor: Tables, buffer: np.ndarray, gen: torch.Generator) -> None:
        """The session's teacher: the previous session's model, frozen."""
        from bt_robot.kge.strategies import Distiller

        super().start_session(anchor, buffer, gen)
        s = self.settings
        from_buffer = DistillQueries(s.distill_queries) is DistillQueries.BUFFER
        pool = buffer if from_buffer and buffer.shape[0] else None
        self.distiller = Distiller(anchor, self.weight, gen, pool=pool,
                                   over_all=DistillOver(s.distill_over) is DistillOver.ALL, every=s.distill_every,
                                   merged=DistillMode(s.distill_mode) is DistillMode.MERGED, model=s.model)

    def penalty(self, model: Model) -> torch.Tensor:
        """``w * KL`` on a fresh batch of earlier queries (0 when merged into the training batch)."""
        assert self.distiller is not None
        return self.distiller.loss(model)

    def value_and_grads(self, model: Model) -> tuple[torch.Tensor | None, tuple[torch.Tensor, ...] | None]:
        """The same with its gradient by hand."""
        assert self.distiller is not None
        return self.distiller.value_and_grads(model)

    @property
    def in_batch(self) -> Distiller | None:
        """The teacher's rows, trained inside the batch when merged."""
        return self.distiller


def _pad_rows(x: torch.Tensor, n: int) -> torch.Tensor:
    """``x`` with zero rows appended up to ``n`` rows."""
    import torch

    if x.shape[0] >= n:
        return x
    return torch.cat([x, x.new_zeros((n - x.shape[0],) + tuple(x.shape[1:]))], 0)
