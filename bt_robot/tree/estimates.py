"""What phase A estimates before it asks: the candidates of a relation's range, the tail a
sighting itself gives, and the chance a person confirms a guess. The relation rules
(:mod:`bt_robot.tree.rules`) and phase A (:mod:`bt_robot.tree.phases`) both read these.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from bt_robot.ontology import Relation
from bt_robot.tree.context import RobotContext

if TYPE_CHECKING:
    from bt_robot.vocabulary import Group
    from bt_robot.world.api import Detection

# Relations whose tail a sighting itself tells (the room, the furniture it is on / in).
EXPERIENCE_RELATIONS = {"ObjInRoom": "room", "ObjOnLoc": "on", "ObjInLoc": "in"}


def experience_tail(ctx: RobotContext, det: Detection, relation: str) -> str | None:
    """The tail a sighting itself gives for a spatial relation, if it gives one."""
    how = EXPERIENCE_RELATIONS.get(relation)
    if how is None or det.location is None or det.room is None:
        return None
    spec = ctx.world.spec
    if how == "room":
        return spec.room(det.room).cls
    if (det.relation or "on") == how:
        return spec.location(det.location).cls
    return None


def experience_first_tail(ctx: RobotContext, det: Detection | None, relation: str, tails: list[str]) -> str | None:
    """The tail phase A guesses first from a sighting: the sighting's own, where the tail rule
    takes it first and it is among the open ``tails``; else None."""
    from bt_robot.config import TailRule

    if det is None or TailRule(ctx.config.tail_rule) is not TailRule.EXPERIENCE_FIRST:
        return None
    seen = experience_tail(ctx, det, relation)
    return seen if seen is not None and seen in tails else None


def embedding_group(ctx: RobotContext) -> "Group":
    """The group of the embedding's guess: ``untrained`` before its first session, else ``embedding``."""
    from bt_robot.vocabulary import Group

    return Group.EMBEDDING if ctx.learner.session > 0 else Group.UNTRAINED


def candidates(ctx: RobotContext, relation: Relation) -> list[str]:
    """The entities of the relation's range kind that the embedding knows."""
    vocab = set(ctx.learner.entities)
    return [e.key for e in ctx.ontology.entities_of_kind(relation.range) if e.key in vocab]


def answered_rate(ctx: RobotContext, relation: str) -> float:
    """The share of the questions about ``relation`` asked so far that did not leave a class the
    person could not answer about, (asked - unanswerable + 1) / (asked + 2): how often this person
    knows something of that relation."""
    asked = sum(n for (h, r), n in ctx.asked.items() if r == relation)
    unknown = sum(1 for (h, r) in ctx.unanswerable if r == relation)
    return (max(asked - unknown, 0) + 1) / (asked + 2)


def expected_confirmation(ctx: RobotContext, head: str, relation: Relation, n_known: int,
                          tails: list[str]) -> tuple[str | None, float]:
    """The best open tail of (head, relation) and the chance a person confirms it, as the robot
    estimates it: the embedding's share of belief in that tail (a softmax over the relation's
    range, known tails included: where the known tails take most of it, little is left to find),
    times the chance the person can answer at all (1 once a tail is known; else the relation's
    :func:`answered_rate`)."""
    probs = ctx.learner.tail_probabilities(head, relation.name, candidates=candidates(ctx, relation))
    open_ = [t for t in tails if t in probs]
    if not open_:
        return None, 0.0
    best = max(open_, key=lambda t: probs[t])
    p_answer = 1.0 if n_known else answered_rate(ctx, relation.name)
    return best, probs[best] * p_answer


def named_rank(ctx: RobotContext, head: str, relation: Relation, tail: str, known: set[str]) -> tuple[int, int] | None:
    """Where the embedding ranks a tail a person named among the relation's range: (rank, of how
    many), filtered (the ``known`` tails left out, the named one kept); None when the embedding
    does not know the tail or the head."""
    cands = [c for c in candidates(ctx, relation) if c not in known or c == tail]
    if tail not in cands or head not in set(ctx.learner.entities):
        return None
    probs = ctx.learner.tail_probabilities(head, relation.name, candidates=cands)
    mine = probs[tail]
    return 1 + sum(1 for c in cands if probs[c] > mine), len(cands)


def unlikely(ctx: RobotContext, head: str, relation: Relation, tail: str, known: set[str], share: float) -> bool:
    """Whether a named tail is ranked outside the top ``share`` of the range (at least the top
    one): a random slip of the tongue mostly is, a true tail mostly is not. False when ``share``
    is 0 (off) or the embedding cannot rank it."""
    if share <= 0.0:
        return False
    ranked = named_rank(ctx, head, relation, tail, known)
    if ranked is None:
        return False
    rank, n = ranked
    return rank > max(1, math.ceil(share * n))
