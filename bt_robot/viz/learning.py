"""The learning panel's series, from the per-session dicts the robot publishes.

A session dict carries ``loss``, ``valid_mrr``, ``valid_hits10`` (lists per epoch) and its
figures either at the top level (``mrr``, ``hits10``) or, as :mod:`bt_robot.sessions` writes
them, under ``home_exam`` (the home exam) and ``thor_u_test``; ``confirmed_share``
is the share of yes/no guesses the human confirmed. Missing values are NaN (a gap).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class LearningSeries:
    """The learning sessions as plot series: per epoch (loss, validation) and per session (measures)."""

    epoch: np.ndarray  # running epoch number over all sessions
    loss: np.ndarray
    valid_mrr: np.ndarray
    valid_hits10: np.ndarray
    session: np.ndarray
    mrr: np.ndarray
    hits10: np.ndarray
    thor_mrr: np.ndarray
    confirmed_share: np.ndarray


def _num(value: Any) -> float:
    try:
        return float(value) if value is not None else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def _metric(s: dict, name: str) -> float:
    if s.get(name) is not None:
        return _num(s[name])
    own = s.get("home_exam")
    if isinstance(own, dict) and own.get(name) is not None:
        return _num(own[name])
    per_epoch = s.get("valid_" + name)
    if isinstance(per_epoch, list) and per_epoch:
        return _num(per_epoch[-1])
    return float("nan")


def _per_epoch(sessions: list[dict], name: str, n: int) -> np.ndarray:
    out: list[float] = []
    for s in sessions:
        values = list(s.get(name) or [])
        k = len(list(s.get("loss") or []))
        values = (values + [None] * k)[:k]
        out.extend(_num(v) for v in values)
    return np.array(out[:n], dtype=np.float64)


def learning_series(sessions: list[dict] | tuple[dict, ...]) -> LearningSeries:
    """The plot series of ``sessions`` (the records of sessions.jsonl)."""
    sessions = [s for s in sessions if isinstance(s, dict)]
    loss = np.array([_num(x) for s in sessions for x in (s.get("loss") or [])], dtype=np.float64)
    n = len(loss)
    thor = [(s.get("thor_u_test") or {}) if isinstance(s.get("thor_u_test"), dict) else {} for s in sessions]
    return LearningSeries(
        epoch=np.arange(1, n + 1, dtype=np.float64),
        loss=loss,
        valid_mrr=_per_epoch(sessions, "valid_mrr", n),
        valid_hits10=_per_epoch(sessions, "valid_hits10", n),
        session=np.array([_num(s.get("session", i + 1)) for i, s in enumerate(sessions)], dtype=np.float64),
        mrr=np.array([_metric(s, "mrr") for s in sessions], dtype=np.float64),
        hits10=np.array([_metric(s, "hits10") for s in sessions], dtype=np.float64),
        thor_mrr=np.array([_num(t.get("mrr")) for t in thor], dtype=np.float64),
        confirmed_share=np.array([_num(s.get("confirmed_share")) for s in sessions], dtype=np.float64),
    )
