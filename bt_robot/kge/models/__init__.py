"""The embedding models, one file each, behind :class:`bt_robot.kge.models.base.Model`.

A model is a module of this package (its file name is its name, ``KGEConfig.model``) holding
one :class:`~bt_robot.kge.models.base.Model` subclass decorated with :func:`register`.
:data:`MODEL_NAMES` lists the files without importing torch (the CLI and ``KGEConfig`` read
it); :func:`resolver` imports every model once and resolves names through a
``class_resolver.ClassResolver`` (as PyKEEN does): case-insensitive, with the valid choices
in the error.  ``tests/kge/test_models.py`` trains, grows, continues and checkpoints every
registered model, and checks that the files and the registry agree.

The models: ``analogy`` (the default), ``complex``, ``distmult`` (both special cases of
ANALOGY), ``rescal`` (full bilinear); each with its hand-written gradient (the fast path).
"""

from __future__ import annotations

import importlib
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    from class_resolver import ClassResolver

    from bt_robot.kge.models.base import Model

__all__ = ["DEFAULT", "MODEL_NAMES", "REGISTRY", "model_class", "register", "resolver"]

_NOT_MODELS = {"base", "block"}  # shared code, not models
MODEL_NAMES = tuple(sorted(p.stem for p in Path(__file__).parent.glob("*.py")
                           if not p.stem.startswith("_") and p.stem not in _NOT_MODELS))
DEFAULT = "analogy"
REGISTRY: dict[str, type[Model]] = {}
M = TypeVar("M", bound="type[Model]")


def register(cls: M) -> M:
    """Class decorator: make ``cls`` the model of its file (``cls.name`` is the file's name)."""
    module = cls.__module__.rsplit(".", 1)[-1]
    if not cls.name or cls.name in REGISTRY or cls.name != module:
        raise ValueError(f"model {cls.__name__}: its name must be new and its file's ({module!r}), got {cls.name!r}")
    REGISTRY[cls.name] = cls
    return cls


@cache
def resolver() -> ClassResolver[Model]:
    """The resolver of every model of this package (imports them, and so torch)."""
    from class_resolver import ClassResolver

    from bt_robot.kge.models.base import Model

    for name in MODEL_NAMES:
        importlib.import_module(f"{__name__}.{name}")
    return ClassResolver([REGISTRY[n] for n in MODEL_NAMES], base=Model, default=REGISTRY[DEFAULT],
                         base_as_suffix=False)


def model_class(name: str) -> type[Model]:
    """The model class of ``name`` (a :class:`bt_robot.errors.UserError` naming the choices if none)."""
    from bt_robot.errors import UserError

    try:
        return resolver().lookup(name)
    except (KeyError, ValueError):
        raise UserError(f"KGE model {name!r} is not known; expected one of {', '.join(MODEL_NAMES)}") from None
