"""Settings chosen on the validation split only, by an Optuna study (as PyKEEN's HPO chooses them).

:func:`tune` runs ``n_trials`` trainings, each proposed by Optuna's TPE sampler (seeded, so a
study re-runs the same), scored by the *validation* split's filtered MRR after early stopping
on that split; the test split is never read.  The study (every trial's setting, valid MRR,
epochs and seconds, the space and the sampler's seed) is returned as plain data for a JSON file
(``docs/results/kge/``).  ``bt-robot train --tune N`` runs it, then trains the chosen setting on
its ``--seeds`` and evaluates the test split once per seed.

Optuna is an optional dependency (the ``tune`` extra).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from typing import Any

from bt_robot.errors import UserError
from bt_robot.kge.config import KGEConfig
from bt_robot.kge.triples import Triple

__all__ = ["SPACE", "tune"]

# name -> (kind, choices or (low, high)); "log": log-uniform float, "float": uniform, "choice": categorical
SPACE: dict[str, tuple[str, tuple[Any, ...]]] = {
    "dim": ("choice", (50, 100, 200, 400)),
    "lr": ("log", (0.01, 0.5)),
    "reg_weight": ("log", (1e-4, 0.1)),
    "batch_size": ("choice", (64, 128, 256, 512)),
    "training": ("choice", ("1n", "kvsall")),
    "label_smoothing": ("float", (0.0, 0.2)),
}


def _suggest(trial: Any, name: str, kind: str, values: tuple[Any, ...]) -> Any:
    suggest = {"choice": lambda: trial.suggest_categorical(name, list(values)),
               "log": lambda: trial.suggest_float(name, values[0], values[1], log=True),
               "float": lambda: trial.suggest_float(name, values[0], values[1])}
    return suggest[kind]()


def tune(base: KGEConfig, train: Sequence[Triple], valid: Sequence[Triple], filter_triples: Sequence[Triple],
         entities: Sequence[str], n_trials: int, sampler_seed: int = 0,
         progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """The study: ``n_trials`` settings of :data:`SPACE` over ``base``, each trained on ``train``
    (every name of ``entities`` given a row) with seed ``base.seed`` and scored by its filtered
    MRR on ``valid``; ``best`` is the trial with the highest.  Raises :class:`UserError` when
    Optuna is not installed or ``valid`` is empty."""
    try:
        import optuna
    except ImportError:
        raise UserError("--tune needs Optuna: pip install 'bt-robot[tune]' (or pip install optuna)") from None
    if not valid:
        raise UserError("--tune chooses settings on the validation split: give --valid")
    from bt_robot.kge.learner import ContinualLearner

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows: list[dict[str, Any]] = []

    def objective(trial: Any) -> float:
        params = {name: _suggest(trial, name, kind, values) for name, (kind, values) in SPACE.items()}
        cfg = dataclasses.replace(base, **params)
        learner = ContinualLearner(cfg)
        learner.add_entities(entities)
        t0 = time.perf_counter()
        res = learner.learn_session(train, valid, filter_triples)
        m = learner.evaluate(valid, filter_triples)
        rows.append({"number": trial.number, "params": params, "valid_mrr": m.mrr, "valid_hits10": m.hits10,
                     "epochs": res.epochs_run, "best_epoch": res.best_epoch,
                     "seconds": round(time.perf_counter() - t0, 3)})
        if progress:
            progress(f"trial {trial.number:3d}: valid MRR {m.mrr:.4f}  {params}")
        return m.mrr

    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=sampler_seed))
    study.optimize(objective, n_trials=n_trials)
    best = max(rows, key=lambda r: r["valid_mrr"])
    return {"model": base.model, "n_trials": n_trials, "sampler": "optuna TPESampler", "sampler_seed": sampler_seed,
            "trial_seed": base.seed, "optuna": optuna.__version__,
            "space": {k: {"kind": kind, "values": list(v)} for k, (kind, v) in SPACE.items()},
            "fixed": {k: v for k, v in base.as_dict().items() if k not in SPACE},
            "selected_on": "valid filtered MRR (the test split is not read)", "trials": rows, "best": best}
