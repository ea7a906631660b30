"""Which known classes a class new to the robot resembles, from what it knows when it first sees one.

When the robot first sees a class its embedding lacks, the class's row can start at the weighted
mean of the rows of the classes it resembles instead of at random (``[run] new_class_init =
"resemblance"``; Daruna et al.'s ISI, which reports +41 % immediate query performance for the
idea). The resemblance is read from three kinds of evidence, each a score in [0, 1]:

- **places**: the room and furniture classes the new class was seen in or on (the detection's
  room and location), against those each known class was seen in or on (the KB's sightings) or
  is held to be in or on (its ``ObjInRoom`` / ``ObjOnLoc`` / ``ObjInLoc`` facts): the share of
  the new class's places the other shares;
- **size**: the largest side of the seen thing against that of the known class's seen things,
  ``min / max`` (no score when either is unknown: a class only the prior knows was never seen);
- **facts**: the (relation, tail) pairs people gave about the new class that the other holds too,
  as a share of the new class's.

:func:`resemblance` and :func:`neighbours` are pure; :func:`like_for` gathers the evidence from a
running robot and is called where phase A adds the new class (:func:`bt_robot.tree.phases.ensure_entity`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from bt_robot.config import NewClassInit

if TYPE_CHECKING:
    from bt_robot.tree.context import RobotContext
    from bt_robot.world.api import Detection

PLACE_RELATIONS = ("ObjInRoom", "ObjOnLoc", "ObjInLoc")
"""The relations whose tails are places (rooms and furniture classes)."""
WEIGHTS = {"places": 1.0, "size": 0.5, "facts": 1.0}
"""How much each kind of evidence counts in :func:`resemblance`."""
NEIGHBOURS = 8
"""How many of the most resembling classes a new row is averaged over."""

Triple = tuple[str, str, str]


@dataclass(frozen=True)
class ClassEvidence:
    """What the robot knows of one class: where it is (``places``), its ``size`` (largest side in
    metres, None when never seen), and the (relation, tail) pairs held about it (``facts``)."""

    places: frozenset[str] = frozenset()
    size: float | None = None
    facts: frozenset[tuple[str, str]] = field(default_factory=frozenset)


def resemblance(new: ClassEvidence, other: ClassEvidence, weights: Mapping[str, float] = WEIGHTS) -> float:
    """How much ``other`` resembles ``new``: the weighted sum of the places, size and facts
    scores (each in [0, 1]; a kind of evidence ``new`` lacks scores 0)."""
    score = 0.0
    if new.places:
        score += weights["places"] * len(new.places & other.places) / len(new.places)
    if new.size is not None and other.size is not None and new.size > 0 and other.size > 0:
        score += weights["size"] * min(new.size, other.size) / max(new.size, other.size)
    if new.facts:
        score += weights["facts"] * len(new.facts & other.facts) / len(new.facts)
    return score


def neighbours(new: ClassEvidence, known: Mapping[str, ClassEvidence], k: int = NEIGHBOURS,
               weights: Mapping[str, float] = WEIGHTS) -> list[tuple[str, float]]:
    """The ``k`` known classes that most resemble ``new`` with a score > 0, best first (ties by
    name), each with its score as its weight; [] when none resembles it at all."""
    scored = [(name, resemblance(new, ev, weights)) for name, ev in known.items()]
    scored = [(n, s) for n, s in scored if s > 0]
    scored.sort(key=lambda x: (-x[1], x[0]))
    return scored[:k]


def evidence(facts: Iterable[Triple], sightings: Iterable[tuple[str, str, str, float | None]]) -> dict[str, ClassEvidence]:
    """Each class's evidence from held ``facts`` (head, relation, tail) and ``sightings``
    (class, room class, location class, size or None); a class's size is the mean of its seen
    things'."""
    places: dict[str, set[str]] = {}
    pairs: dict[str, set[tuple[str, str]]] = {}
    sizes: dict[str, list[float]] = {}
    for h, r, t in facts:
        pairs.setdefault(h, set()).add((r, t))
        if r in PLACE_RELATIONS:
            places.setdefault(h, set()).add(t)
    for cls, room, loc, size in sightings:
        places.setdefault(cls, set()).update((room, loc))
        if size is not None:
            sizes.setdefault(cls, []).append(size)
    names = set(places) | set(pairs) | set(sizes)
    return {n: ClassEvidence(frozenset(places.get(n, ())), sum(sizes[n]) / len(sizes[n]) if n in sizes else None,
                             frozenset(pairs.get(n, ()))) for n in names}


def like_for(ctx: RobotContext, key: str, det: Detection | None) -> dict[str, list[tuple[str, float]]] | None:
    """``{key: neighbours}`` for :meth:`bt_robot.kge.ContinualLearner.add_entities` when the run
    starts new classes by resemblance and ``det`` (the sighting of ``key``) says where it is;
    None otherwise (the row starts at random)."""
    if NewClassInit(ctx.config.new_class_init) is not NewClassInit.RESEMBLANCE or det is None or det.room is None or det.location is None:
        return None
    from bt_robot.kb.records import HELD_SOURCES
    from bt_robot.world.layout import object_size

    spec = ctx.world.spec
    things = {o.name: o for o in spec.objects}

    def size_of(instance: str | None) -> float | None:  # what a detector measures of a seen thing
        thing = things.get(instance) if instance else None
        return max(object_size(thing)) if thing is not None else None

    facts = [(h, r, t) for h, r, t, src, _ in ctx.kb.fact_rows() if src in HELD_SOURCES]
    seen = [(s.cls, s.room_cls, s.location_cls, size_of(s.instance)) for s in ctx.kb.instances()]
    known_ev = evidence(facts, seen)
    suffix = key.rsplit(".", 1)[-1]
    vocab = set(ctx.learner.entities)
    known = {n: ev for n, ev in known_ev.items() if n != key and n in vocab and n.rsplit(".", 1)[-1] == suffix}
    own = known_ev.get(key, ClassEvidence())
    new = ClassEvidence(own.places | {spec.room(det.room).cls, spec.location(det.location).cls},
                        size_of(det.instance), own.facts)
    near = neighbours(new, known)
    return {key: near} if near else None
