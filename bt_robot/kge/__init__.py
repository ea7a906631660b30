"""ANALOGY knowledge-graph embeddings learnt in sessions without forgetting (see docs/kge.md).

The library reads triples and knows nothing of the robot.  Main entry points:
:class:`KGEConfig`, :class:`ContinualLearner` (``learn_session``, ``evaluate``,
``predict_tails`` / ``predict_heads``, ``add_entities`` / ``add_relations``, ``save`` /
``load``), :class:`TriplesFactory` and :func:`load_tsv`.
"""

from bt_robot.errors import DataFileError, UnknownNameError, UserError
from bt_robot.kge.config import KGEConfig
from bt_robot.kge.evaluation import Metrics, RankSummary, fair_ranks
from bt_robot.kge.learner import ContinualLearner, Prediction, SessionResult
from bt_robot.kge.model import Analogy
from bt_robot.kge.strategies import ALL_STRATEGIES, Strategy, parse_strategy
from bt_robot.kge.triples import Triple, TriplesFactory, Vocabulary, kind_of, load_tsv

__all__ = [
    "ALL_STRATEGIES", "Analogy", "ContinualLearner", "DataFileError", "KGEConfig", "Metrics", "Prediction",
    "RankSummary", "SessionResult", "Strategy", "Triple", "TriplesFactory", "UnknownNameError", "UserError",
    "Vocabulary", "fair_ranks", "kind_of", "load_tsv", "parse_strategy",
]
