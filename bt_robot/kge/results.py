"""What the learner hands out: a session's result and a predicted answer (plain data, no torch)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Prediction", "SessionResult"]


@dataclass
class SessionResult:
    """What one :meth:`ContinualLearner.learn_session` call did."""

    session: int
    epochs_run: int
    best_epoch: int
    loss: list[float]
    valid_mrr: list[float]
    valid_hits10: list[float]
    seconds: float
    n_new_entities: int
    n_new_relations: int = 0
    n_train_triples: int = 0
    stopped: str = ""
    skipped_valid: int = 0
    triples_trained: int = 0  # training triples summed over epochs: a machine-independent cost


@dataclass
class Prediction:
    """A candidate answer: its name, sigmoid(score) in [0, 1], and whether it is a known fact."""

    entity: str
    score: float
    known: bool
