"""Knowledge-graph embeddings (ANALOGY by default; :mod:`bt_robot.kge.models`) learnt in sessions
without forgetting (see docs/kge.md).

The library reads triples and knows nothing of the robot.  Main entry points:
:class:`KGEConfig`, :class:`ContinualLearner` (``learn_session``, ``evaluate``,
``predict_tails`` / ``predict_heads``, ``add_entities`` / ``add_relations``, ``save`` /
``load``), :class:`TriplesFactory` and :func:`load_tsv`.

Names are imported lazily (PEP 562), so ``import bt_robot.kge.config`` does not load torch.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_WHERE = {
    "DataFileError": "bt_robot.errors", "UnknownNameError": "bt_robot.errors", "UserError": "bt_robot.errors",
    "KGEConfig": "bt_robot.kge.config",
    "Metrics": "bt_robot.kge.evaluation", "RankSummary": "bt_robot.kge.evaluation",
    "fair_ranks": "bt_robot.kge.evaluation",
    "ContinualLearner": "bt_robot.kge.learner", "Prediction": "bt_robot.kge.results",
    "SessionResult": "bt_robot.kge.results",
    "Analogy": "bt_robot.kge.models.analogy", "Model": "bt_robot.kge.models.base",
    "MODEL_NAMES": "bt_robot.kge.models", "model_class": "bt_robot.kge.models",
    "ALL_STRATEGIES": "bt_robot.kge.strategy_names", "Strategy": "bt_robot.kge.strategies",
    "parse_strategy": "bt_robot.kge.strategy_names",
    "Triple": "bt_robot.kge.triples", "TriplesFactory": "bt_robot.kge.triples", "Vocabulary": "bt_robot.kge.triples",
    "kind_of": "bt_robot.kge.triples", "load_tsv": "bt_robot.kge.triples",
}
# a literal list (not ``sorted(_WHERE)``) so linters see the lazy names as re-exports
__all__ = [
    "ALL_STRATEGIES", "Analogy", "ContinualLearner", "DataFileError", "KGEConfig", "MODEL_NAMES", "Metrics", "Model",
    "Prediction",
    "RankSummary", "SessionResult", "Strategy", "Triple", "TriplesFactory", "UnknownNameError", "UserError",
    "Vocabulary", "fair_ranks", "kind_of", "load_tsv", "model_class", "parse_strategy",
]

if TYPE_CHECKING:
    from bt_robot.errors import DataFileError, UnknownNameError, UserError
    from bt_robot.kge.config import KGEConfig
    from bt_robot.kge.evaluation import Metrics, RankSummary, fair_ranks
    from bt_robot.kge.learner import ContinualLearner
    from bt_robot.kge.models import MODEL_NAMES, model_class
    from bt_robot.kge.models.analogy import Analogy
    from bt_robot.kge.models.base import Model
    from bt_robot.kge.results import Prediction, SessionResult
    from bt_robot.kge.strategies import Strategy
    from bt_robot.kge.strategy_names import ALL_STRATEGIES, parse_strategy
    from bt_robot.kge.triples import Triple, TriplesFactory, Vocabulary, kind_of, load_tsv


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'bt_robot.kge' has no attribute {name!r}")
