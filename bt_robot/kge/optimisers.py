"""The optimisers of the embedding tables, registered by name (``KGEConfig.optimiser``).

Each one runs torch's own fused CPU kernel (``torch._fused_adagrad_``, ``torch._fused_adam_``)
on state laid out as ``torch.optim.Adagrad`` / ``Adam`` keep it (``state_dict`` in torch's
format, so checkpoints read either way), and so computes bit for bit what
``torch.optim.Adagrad(fused=True)`` / ``Adam(fused=True)`` compute
(``tests/kge/test_optimisers.py``).  They are not ``torch.optim.Optimizer`` subclasses: that
class's ``add_param_group`` / ``state_dict`` / ``zero_grad`` are wrapped by
``torch._disable_dynamo``, whose first call imports ``torch._dynamo`` (about 2-4 s of a
command's start-up on this machine, for nothing: no graph is compiled here).

:meth:`TableOptimiser.step_with` takes the gradients as a list (the fast path's hand-written
ones) instead of reading ``.grad``.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import Any, ClassVar, TypeVar

import torch

__all__ = ["REGISTRY", "Adagrad", "Adam", "TableOptimiser", "make_optimiser", "register"]

State = dict[str, Any]
log = logging.getLogger(__name__)


class TableOptimiser:
    """One parameter group over the model's tables; ``state[p]`` holds each table's tensors."""

    name: ClassVar[str] = ""
    defaults: ClassVar[dict[str, Any]] = {}
    row_wise: ClassVar[bool] = False  # has step_rows: a step of some rows equals a dense one (kge/sparse.py)

    def __init__(self, params: Iterable[torch.nn.Parameter], lr: float) -> None:
        self.params: list[torch.Tensor] = list(params)
        self.group: dict[str, Any] = {**self.defaults, "lr": lr}
        self.state: dict[torch.Tensor, State] = {}

    @property
    def param_groups(self) -> list[dict[str, Any]]:
        """torch's view: one group, its settings and ``params``."""
        return [{**self.group, "params": self.params}]

    def zero_grad(self, set_to_none: bool = True) -> None:
        """Drop the tables' gradients."""
        for p in self.params:
            if set_to_none:
                p.grad = None
            elif p.grad is not None:
                p.grad.zero_()

    def step(self) -> None:
        """One step on the tables' ``.grad`` (tables without a gradient are left alone)."""
        with_grad = [p for p in self.params if p.grad is not None]
        if with_grad:
            self._step(with_grad, [p.grad for p in with_grad])  # type: ignore[misc]

    def step_rows(self, rows: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]) -> None:
        """A step of some rows only (optimisers with ``row_wise``)."""
        raise NotImplementedError(f"{self.name} has no row-wise step")

    def step_with(self, grads: list[torch.Tensor]) -> None:
        """One step with ``grads``, one per table in order."""
        self._step(self.params, grads)

    def _step(self, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        raise NotImplementedError

    def scale_state(self, keep: float) -> None:
        """Multiply the accumulated state (Adagrad's sums, Adam's moments; not the step counts,
        which are 0-d) by ``keep``: 0 restarts the adaptive step sizes."""
        for st in self.state.values():
            for v in st.values():
                if torch.is_tensor(v) and v.dim() >= 1:
                    v.mul_(keep)

    def state_dict(self) -> dict[str, Any]:
        """torch's layout: ``state`` by parameter index, ``param_groups`` with the indices."""
        index = {id(p): i for i, p in enumerate(self.params)}
        return {"state": {index[id(p)]: dict(st) for p, st in self.state.items()},
                "param_groups": [{**self.group, "params": list(range(len(self.params)))}]}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Restore :meth:`state_dict`'s output (or a ``torch.optim`` one of the same kind)."""
        self.state = {self.params[int(i)]: {k: (v.clone() if torch.is_tensor(v) else v) for k, v in st.items()}
                      for i, st in d["state"].items()}
        groups = d.get("param_groups") or [{}]
        self.group.update({k: v for k, v in groups[0].items() if k in self.group})


REGISTRY: dict[str, type[TableOptimiser]] = {}
Opt = TypeVar("Opt", bound=type[TableOptimiser])


def register(cls: Opt) -> Opt:
    """Class decorator: make ``cls`` the optimiser of its ``name``."""
    if not cls.name or cls.name in REGISTRY:
        raise ValueError(f"optimiser {cls.__name__}: needs a new name, got {cls.name!r}")
    REGISTRY[cls.name] = cls
    return cls


def _step_tensor(p: torch.Tensor) -> torch.Tensor:
    return torch.zeros((), dtype=torch.float32, device=p.device)  # a fused kernel's step count


@register
class Adagrad(TableOptimiser):
    """Adagrad (Duchi et al. 2011): ``sum += g^2; p -= lr g / (sqrt(sum) + eps)``."""

    name = "adagrad"
    row_wise = True
    defaults = {"lr": 0.01, "lr_decay": 0.0, "eps": 1e-10, "weight_decay": 0.0, "initial_accumulator_value": 0.0,
                "foreach": None, "maximize": False, "differentiable": False, "fused": True}

    def __init__(self, params: Iterable[torch.nn.Parameter], lr: float) -> None:
        super().__init__(params, lr)
        for p in self.params:  # as torch.optim.Adagrad: state made at construction
            self.state[p] = {"step": _step_tensor(p), "sum": torch.zeros_like(p, memory_format=torch.preserve_format)}
        self._pack_steps()

    def _pack_steps(self) -> None:
        """Make the tables' step counts (0-d, as torch keeps them) views of one tensor, so that a
        step of every table counts with one kernel instead of ``_foreach_add_``'s one per table
        (a float32 ``+ 1`` either way: the same counts)."""
        steps = [self.state[p]["step"] for p in self.params]
        self._steps: torch.Tensor | None = None
        if steps and all(st.dim() == 0 and st.dtype == steps[0].dtype for st in steps):
            self._steps = torch.stack(steps)
            for i, p in enumerate(self.params):
                self.state[p]["step"] = self._steps[i]
        self._all_steps = [self.state[p]["step"] for p in self.params]

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Restore the state (see :meth:`TableOptimiser.load_state_dict`); the step counts packed again."""
        super().load_state_dict(d)
        self._pack_steps()

    def _count(self, params: list[torch.Tensor]) -> list[torch.Tensor]:
        """Add one to the step counts of ``params``; their count tensors, for the kernel."""
        if self._steps is not None and len(params) == len(self.params) and all(
                a is b for a, b in zip(params, self.params)):
            self._steps.add_(1)
            return self._all_steps
        steps = [self.state[p]["step"] for p in params]
        torch._foreach_add_(steps, 1)
        return steps

    def step_rows(self, rows: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]) -> None:
        """One step that changes only the given rows: ``(table, row ids (unique), their
        gradient)`` per table.  The same kernel on those rows' floats, so the same result as a
        dense step with a gradient that is zero elsewhere (whose rows a dense step leaves as
        they are: their sum gains 0, they move by 0)."""
        g = self.group
        steps = self._count([p for p, _, _ in rows])
        with torch.no_grad():
            for (p, ids, grad), step in zip(rows, steps):
                if not ids.shape[0]:
                    continue
                total = self.state[p]["sum"]
                part, sums = p.index_select(0, ids), total.index_select(0, ids)
                torch._fused_adagrad_([part], [grad], [sums], [step], lr=g["lr"], lr_decay=g["lr_decay"],
                                      weight_decay=g["weight_decay"], eps=g["eps"], maximize=g["maximize"],
                                      grad_scale=None, found_inf=None)
                p.index_copy_(0, ids, part)
                total.index_copy_(0, ids, sums)

    def _step(self, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        g = self.group
        steps = self._count(params)
        torch._fused_adagrad_(params, grads, [self.state[p]["sum"] for p in params], steps, lr=g["lr"],
                              lr_decay=g["lr_decay"], weight_decay=g["weight_decay"], eps=g["eps"],
                              maximize=g["maximize"], grad_scale=None, found_inf=None)


@register
class Adam(TableOptimiser):
    """Adam (Kingma and Ba 2015), betas (0.9, 0.999), eps 1e-8, no weight decay, no AMSGrad."""

    name = "adam"
    defaults = {"lr": 0.001, "betas": (0.9, 0.999), "eps": 1e-8, "weight_decay": 0.0, "amsgrad": False,
                "maximize": False, "foreach": None, "capturable": False, "differentiable": False, "fused": True,
                "decoupled_weight_decay": False}

    def _step(self, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        g = self.group
        for p in params:  # as torch.optim.Adam: state made at a table's first step
            if not self.state.get(p):
                self.state[p] = {"step": _step_tensor(p), "exp_avg": torch.zeros_like(p), "exp_avg_sq": torch.zeros_like(p)}
        steps = [self.state[p]["step"] for p in params]
        torch._foreach_add_(steps, 1)
        beta1, beta2 = g["betas"]
        torch._fused_adam_(params, grads, [self.state[p]["exp_avg"] for p in params],
                           [self.state[p]["exp_avg_sq"] for p in params], [], steps, amsgrad=False, lr=g["lr"],
                           beta1=beta1, beta2=beta2, weight_decay=g["weight_decay"], eps=g["eps"],
                           maximize=g["maximize"], grad_scale=None, found_inf=None)


class TorchFallback(TableOptimiser):
    """A ``torch.optim`` optimiser behind the same interface, for a torch without the private
    kernels (it imports ``torch._dynamo``; the fused kernel inside is the same one)."""

    def __init__(self, name: str, params: Iterable[torch.nn.Parameter], lr: float) -> None:
        super().__init__(params, lr)
        cls = {"adagrad": torch.optim.Adagrad, "adam": torch.optim.Adam}[name]
        self.inner = cls(self.params, lr=lr, fused=True)
        self.state = self.inner.state

    def step(self) -> None:
        """``torch.optim``'s step."""
        self.inner.step()

    def _step(self, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        for p, g in zip(params, grads):
            p.grad = g
        self.inner.step()

    def state_dict(self) -> dict[str, Any]:
        """``torch.optim``'s state dict."""
        return self.inner.state_dict()

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """``torch.optim``'s load."""
        self.inner.load_state_dict(d)
        self.state = self.inner.state


def _has_kernels() -> bool:
    """Whether this torch has the private kernels the registered optimisers call (torch 2.13 does)."""
    return all(callable(getattr(torch, n, None)) for n in ("_foreach_add_", "_fused_adagrad_", "_fused_adam_"))


KERNELS = _has_kernels()
_said_fallback = False


def make_optimiser(name: str, params: Iterable[torch.nn.Parameter], lr: float) -> TableOptimiser:
    """The registered optimiser ``name`` over ``params`` (``torch.optim``'s, said once in the log,
    when this torch lacks the kernels)."""
    global _said_fallback
    if not KERNELS:
        if not _said_fallback:
            _said_fallback = True
            log.warning("torch %s has no torch._fused_adagrad_ / _fused_adam_ / _foreach_add_: the embedding "
                        "trains with torch.optim's %s (same results; torch._dynamo is imported)", torch.__version__, name)
        return TorchFallback(name, params, lr)
    return REGISTRY[name](params, lr)
