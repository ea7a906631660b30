"""The words the robot's records and its dialogue share, typed: where a fact came from, how a
question ended, what kind a question is, a claim's group, a belief's status.

Each is a :class:`Word` (a ``StrEnum``) whose values are the strings the KB and the run's jsonl files store, so a
member compares, hashes and serialises as its string. A leaf module: the KB's records
(:mod:`bt_robot.kb.records`), hri, the reasoner and the tree import it, and it imports nothing of
the project but :mod:`bt_robot.errors`.
"""

from __future__ import annotations

from enum import StrEnum


class Word(StrEnum):
    """A stored word: a ``StrEnum`` whose repr is its string's, so the tree's snapshots, logs and
    reprs of records read as they did when these were plain strings."""

    def __repr__(self) -> str:
        return repr(self.value)


class Source(Word):
    """Where a class-level fact came from ("fleet": a general fact people in another home of the
    robot's fleet confirmed, pooled on the fleet's shared server; see bt_robot.fleet)."""

    PRIOR = "prior"
    HUMAN_CONFIRMED = "human-confirmed"
    HUMAN_CORRECTED = "human-corrected"
    PREDICTED = "predicted"
    FLEET = "fleet"




class Outcome(Word):
    """How a question ended (stored as its value: ``bt:outcome``, qa.jsonl's ``outcome``)."""

    CONFIRMED = "confirmed"  # the guess, or the tail named, holds
    CORRECTED = "corrected"  # another tail than the guess's was named
    REJECTED = "rejected"  # a plain no
    UNKNOWN = "unknown"  # "I don't know"
    TIMEOUT = "timeout"  # no answer came
    UNPARSED = "unparsed"  # an answer the robot could not read (said so; nothing stored)
    UNSURE = "unsure"  # it named a tail the robot matched only loosely: its check-back is the next record

    @property
    def source(self) -> Source:
        """The source of the fact an answer with this outcome stores."""
        return Source.HUMAN_CONFIRMED if self is Outcome.CONFIRMED else Source.HUMAN_CORRECTED


OUTCOMES = tuple(o.value for o in Outcome)
"""Every :class:`Outcome`, as stored."""


class QuestionKind(Word):
    """The kind of a question: asked (yes_no, open, check_back) and recorded (yes_no, open,
    correction: a check-back is recorded as its open question's, after the answer it checks,
    which is recorded as unsure)."""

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


class Group(Word):
    """Where a claim's triple came from (``bt:claimGroup`` / ``bt:namedGroup``): a guess's
    source, a named tail's, or a doubted answer asked again."""

    EXPERIENCE = "experience"  # the robot's own sighting
    EMBEDDING = "embedding"  # the trained embedding's guess
    UNTRAINED = "untrained"  # the embedding's guess before any training
    OPEN = "open"  # a tail a person named
    OPEN_FIRST = "open_first"  # a tail a person named to an open question asked at once (no guess before it)
    CONTRADICTED = "contradicted"  # a named tail the robot's sightings contradict
    UNLIKELY = "unlikely"  # a named tail the embedding ranks outside its top share of the relation's range
    VERIFY = "verify"  # a doubted answer asked again


class BeliefStatus(Word):
    """Where a person-given triple stands (a :class:`BeliefRow`'s ``status``)."""

    HELD = "held"
    DOUBTED = "doubted"
    DISBELIEVED = "disbelieved"
    RETRACTED = "retracted"
