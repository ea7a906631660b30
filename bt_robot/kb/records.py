"""The records the knowledge base stores and returns (plain dataclasses, keys not IRIs).

Keys: class-level entities by household-graph key (``mug.o``, ``countertop.l``, ``kitchen.r``),
instances by name (``mug_2``, ``countertop_1``, ``kitchen_1``), relations by name (``ObjInRoom``).
Times are timezone-aware :class:`datetime.datetime`.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from bt_robot.vocabulary import CORRECTION_ID_PREFIX as CORRECTION_ID_PREFIX
from bt_robot.vocabulary import OUTCOMES as OUTCOMES
from bt_robot.vocabulary import QUESTION_KINDS as QUESTION_KINDS
from bt_robot.vocabulary import BeliefStatus as BeliefStatus
from bt_robot.vocabulary import Group as Group
from bt_robot.vocabulary import Outcome as Outcome
from bt_robot.vocabulary import QuestionKind as QuestionKind
from bt_robot.vocabulary import Source as Source

SOURCES = tuple(s.value for s in Source)
"""Where a class-level fact came from: every :class:`~bt_robot.vocabulary.Source`, as stored."""
HELD_SOURCES = ("prior", "human-confirmed", "human-corrected", "fleet")
"""The sources of what the robot holds true (a prediction is not held)."""
HUMAN_SOURCES = ("human-confirmed", "human-corrected")
"""The sources of what people in the robot's home told it."""

SPATIAL_RELATIONS = ("on", "in")
"""How an observed instance relates to its location instance."""

Triple = tuple[str, str, str]


@dataclass(frozen=True)
class _Seen:
    """Where and when an instance was seen: the fields an observation and a sighting share."""

    instance: str
    cls: str
    location: str
    location_cls: str
    room: str
    room_cls: str
    relation: str
    time: datetime


@dataclass(frozen=True)
class Observation(_Seen):
    """One sighting of an object instance, as the robot's perception reports it.

    ``instance`` of class ``cls`` was seen ``relation`` ("on" | "in") location instance
    ``location`` (class ``location_cls``) in room instance ``room`` (class ``room_cls``) at
    ``time`` (tz-aware), at ``position`` (x, y, z in the world frame, metres), by ``sensor``
    (a sensor name such as "head_camera", or a person's name), with ``confidence`` in [0, 1],
    during learning session ``session`` (None: the KB's current session).
    """

    position: tuple[float, float, float]
    sensor: str = "head_camera"
    confidence: float = 1.0
    session: int | None = None
    detection_id: str | None = None


@dataclass(frozen=True)
class Fact:
    """A class-level fact ``(head, relation, tail)`` with its provenance.

    ``source`` is one of :data:`SOURCES`; ``session`` the learning session it was learnt in
    (0 for prior knowledge; None when writing: the KB's current session); ``time`` tz-aware.
    """

    head: str
    relation: str
    tail: str
    source: str
    session: int | None = None
    time: datetime | None = None
    person: str | None = None
    question_id: str | None = None
    detection_id: str | None = None
    confidence: float | None = None

    @property
    def triple(self) -> Triple:
        """(head, relation, tail)."""
        return (self.head, self.relation, self.tail)


@dataclass(frozen=True)
class QA:
    """One question the robot asked and how it was answered.

    ``kind`` is one of :data:`QUESTION_KINDS`; ``outcome`` one of :data:`OUTCOMES`. ``head``, ``relation``,
    ``tail`` name the guess asked about (if any); ``fact`` is the fact the answer produced
    (filled in when read back; pass the fact to :meth:`KnowledgeBase.record_answer`).
    """

    question_id: str
    text: str
    kind: str
    asked: datetime
    answer: str | None = None
    answered: datetime | None = None
    person: str | None = None
    outcome: str = "unknown"
    session: int | None = None
    head: str | None = None
    relation: str | None = None
    tail: str | None = None
    fact: Fact | None = None
    # what the answer says of (head, relation, tail): (tail, holds) pairs; "no, the bedroom" to
    # "is it in the kitchen?" says (kitchen, False) and (bedroom, True)
    claims: tuple[tuple[str, bool], ...] = ()
    hedged: bool = False  # "I think so": the person was not certain
    group: str | None = None  # where the asked triple came from (a guess's source, or "verify")
    named_group: str | None = None  # the named tail's ("open", or "experience" / "contradicted" by the sightings)


@dataclass(frozen=True)
class BeliefRow:
    """The robot's belief in one person-given triple, as the belief graph keeps it."""

    head: str
    relation: str
    tail: str
    belief: float  # P(true) given every answer about it
    status: str  # held / doubted / disbelieved / retracted
    support: int = 0  # answers saying it holds
    against: int = 0  # answers saying it does not
    people: tuple[str, ...] = ()  # who spoke of it

    @property
    def triple(self) -> Triple:
        """(head, relation, tail)."""
        return (self.head, self.relation, self.tail)


@dataclass(frozen=True)
class Sighting(_Seen):
    """Where an instance was seen (a past observation, or its current state)."""

    confidence: float
    session: int
    position: tuple[float, float, float] | None = None
    sensor: str | None = None
