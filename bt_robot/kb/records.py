"""The records the knowledge base stores and returns (plain dataclasses, keys not IRIs).

Keys: class-level entities by household-graph key (``mug.o``, ``countertop.l``, ``kitchen.r``),
instances by name (``mug_2``, ``countertop_1``, ``kitchen_1``), relations by name (``ObjInRoom``).
Times are timezone-aware :class:`datetime.datetime`.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum


class Source(StrEnum):
    """Where a class-level fact came from ("fleet": a general fact people in another home of the
    robot's fleet confirmed, pooled on the fleet's shared server; see bt_robot.fleet)."""

    PRIOR = "prior"
    HUMAN_CONFIRMED = "human-confirmed"
    HUMAN_CORRECTED = "human-corrected"
    PREDICTED = "predicted"
    FLEET = "fleet"


SOURCES = tuple(s.value for s in Source)
"""Every :class:`Source`, as stored."""
HELD_SOURCES = ("prior", "human-confirmed", "human-corrected", "fleet")
"""The sources of what the robot holds true (a prediction is not held)."""
HUMAN_SOURCES = ("human-confirmed", "human-corrected")
"""The sources of what people in the robot's home told it."""


class Outcome(StrEnum):
    """How a question ended (stored as its value: ``bt:outcome``, qa.jsonl's ``outcome``)."""

    CONFIRMED = "confirmed"  # the guess, or the tail named, holds
    CORRECTED = "corrected"  # another tail than the guess's was named
    REJECTED = "rejected"  # a plain no
    UNKNOWN = "unknown"  # "I don't know"
    TIMEOUT = "timeout"  # no answer came
    UNPARSED = "unparsed"  # an answer the robot could not read (said so; nothing stored)

    @property
    def source(self) -> Source:
        """The source of the fact an answer with this outcome stores."""
        return Source.HUMAN_CONFIRMED if self is Outcome.CONFIRMED else Source.HUMAN_CORRECTED


OUTCOMES = tuple(o.value for o in Outcome)
"""Every :class:`Outcome`, as stored."""


class QuestionKind(StrEnum):
    """The kind of a question: asked (yes_no, open, check_back) and recorded (yes_no, open,
    correction: a check-back is recorded as its open question's)."""

    YES_NO = "yes_no"  # "Is the mug in the kitchen?"
    OPEN = "open"  # "Where is the mug, then?"
    CHECK_BACK = "check_back"  # "Did you mean the garage?"
    CORRECTION = "correction"  # "no, I meant the bathroom" after the robot said back a fact

    @property
    def recorded(self) -> QuestionKind:
        """The kind an answer to this question is recorded as."""
        return QuestionKind.OPEN if self is QuestionKind.CHECK_BACK else self

    @classmethod
    def of_record(cls, kind: str, question_id: str) -> QuestionKind:
        """The kind of a stored answer, read from ``kind`` and ``question_id``: runs made before
        corrections had their kind stored them as "open" with an id starting
        :data:`CORRECTION_ID_PREFIX`, and are read as corrections."""
        from bt_robot.errors import UserError

        try:
            k = cls(kind)
        except ValueError:
            raise UserError(f"question {question_id}: kind {kind!r} is not one of "
                            f"{', '.join(QUESTION_KINDS)} (bt-robot check reports what else is wrong)") from None
        if k is QuestionKind.OPEN and question_id.startswith(CORRECTION_ID_PREFIX):
            return QuestionKind.CORRECTION
        return k


QUESTION_KINDS = (QuestionKind.YES_NO.value, QuestionKind.OPEN.value, QuestionKind.CORRECTION.value)
"""The kinds the KB records."""
CORRECTION_ID_PREFIX = "c"
"""The id of a correction's record starts with this (questions' with "q")."""


class Group(StrEnum):
    """Where a claim's triple came from (``bt:claimGroup`` / ``bt:namedGroup``): a guess's
    source, a named tail's, or a doubted answer asked again."""

    EXPERIENCE = "experience"  # the robot's own sighting
    EMBEDDING = "embedding"  # the trained embedding's guess
    UNTRAINED = "untrained"  # the embedding's guess before any training
    OPEN = "open"  # a tail a person named
    CONTRADICTED = "contradicted"  # a named tail the robot's sightings contradict
    VERIFY = "verify"  # a doubted answer asked again


class BeliefStatus(StrEnum):
    """Where a person-given triple stands (a :class:`BeliefRow`'s ``status``)."""

    HELD = "held"
    DOUBTED = "doubted"
    DISBELIEVED = "disbelieved"
    RETRACTED = "retracted"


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
