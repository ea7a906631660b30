"""The questions the robot asks a person, built from the relations' sentence templates.

Three kinds (the method's phase B and C):

* ``yes_no``: confirm a guess, "Is the mug in the kitchen?"
* ``open``: ask for the right tail after a no, "Where is the mug, then? Which room?"; where the
  robot knows tails of (head, relation) already it says them, and asks for another: "Besides
  pouring, what else is a mug used for?" (the question's ``known``)
* ``check_back``: make sure a loosely matched name was meant, "Did you mean the countertop?", or
  that a name the robot does not know is a thing of the kind wanted, "Is a garage a room?"
"""

from __future__ import annotations

import itertools
import uuid
from dataclasses import dataclass

from bt_robot.language.english import gerund, join_and
from bt_robot.ontology import Ontology, indefinite
from bt_robot.vocabulary import QuestionKind

QUESTION_KINDS = (QuestionKind.YES_NO, QuestionKind.OPEN, QuestionKind.CHECK_BACK)
"""The kinds of question the robot asks."""
THINGS = ("Object", "Location", "Room")
"""Range kinds whose members are named with "the" ("the kitchen"; a material is named in quotes)."""
_ids = itertools.count(1)
# A token of this process: ids are "q<session>-<token>-<n>", so the questions a resumed run asks
# never take the ids of those asked before it (each process counts from 1 again). A robot's run
# sets it with :func:`start_ids` to its own start count ("p1", then "p2" after a resume ...), so
# the same run gives the same ids; outside a run it is 48 random bits (two processes share one
# with a chance of about 1 in 2.8e14).
_PROCESS = uuid.uuid4().hex[:12]


def start_ids(token: str) -> None:
    """Question ids from here on are ``q<session>-<token>-<n>``, ``n`` counting from 1 again:
    for a run's process, ``token`` names that start of the run (unique within the run)."""
    global _PROCESS, _ids
    _PROCESS, _ids = token, itertools.count(1)


def new_id(session: int, prefix: str = "q") -> str:
    """A question id unique within a run: the prefix, the session, this process's token, a counter."""
    return f"{prefix}{session}-{_PROCESS}-{next(_ids)}"


def id_prefix(question_id: str) -> str:
    """The letters an id starts with ("q", or "m" for an "Anything else?"): a question that
    follows up on another (a check-back, the same question asked again) keeps them."""
    return question_id[:len(question_id) - len(question_id.lstrip("abcdefghijklmnopqrstuvwxyz"))] or "q"


ANYTHING_ELSE = "Anything else?"
"""The follow-up asked after an answer that named something new."""


def make_anything_else(head: str, relation: str, known: tuple[str, ...], *, session: int = 0,
                       detection_id: str | None = None, prefix: str = "m") -> Question:
    """'Anything else?' about (head, relation), after an answer that named a tail: an open
    question whose ``known`` tails (what the robot holds now, the one just named too) the person
    leaves out. Its id starts with ``prefix``, which marks a follow-up in the KB's record."""
    return Question(new_id(session, prefix=prefix), QuestionKind.OPEN, ANYTHING_ELSE, head, relation, None, session,
                    detection_id, tuple(sorted(known)))


@dataclass(frozen=True)
class Question:
    """One question; ``tail`` is the guessed tail (yes_no), the candidate (check_back) or None (open)."""

    id: str
    kind: QuestionKind  # one of QUESTION_KINDS
    text: str
    head: str
    relation: str
    tail: str | None
    session: int = 0
    detection_id: str | None = None
    known: tuple[str, ...] = ()  # (open) the tails the question says the robot knows: not those

    def __post_init__(self) -> None:
        if self.kind not in QUESTION_KINDS:
            raise ValueError(f"question kind {self.kind!r}: expected one of {', '.join(QUESTION_KINDS)}")
        object.__setattr__(self, "kind", QuestionKind(self.kind))


def make_yes_no(head: str, relation: str, tail: str, ontology: Ontology, *, session: int = 0,
                detection_id: str | None = None, id: str | None = None) -> Question:
    """'Is the mug in the kitchen?' for (mug.o, ObjInRoom, kitchen.r)."""
    rel = ontology.relation(relation)
    text = rel.yes_no_question(ontology.label(head), ontology.label(tail))
    return Question(id or new_id(session), QuestionKind.YES_NO, text, head, rel.name, tail, session, detection_id)


def known_names(relation: str, tails: list[str] | tuple[str, ...], ontology: Ontology) -> list[str]:
    """The known tails of ``relation`` as an open question names them, each: "the kitchen",
    "the bedroom" (rooms, furniture), "a knife" (objects), "pouring" (actions), "glass"
    (materials, states), '"close"' (an action or state named as a word, as the inverse relations'
    questions do); where the question's template says "{tail} it", each action with the object
    after its verb: "washing it", "picking it up"."""
    rel = ontology.relation(relation)
    quoted = '"{head}"' in rel.yes_no_template
    pronoun = "it" if rel.names_done_to_it else None  # "Besides washing it and picking it up, ..."
    names = []
    for t in tails:
        label = ontology.label(t)
        if quoted:
            names.append(f'"{label}"')
        elif rel.range.name in ("Room", "Location"):
            names.append(f"the {label}")
        elif rel.range.name == "Object":
            names.append(indefinite(label))
        elif rel.range.name == "Action":
            names.append(gerund(label, pronoun))
        else:
            names.append(label)
    return names


def name_known(relation: str, tails: list[str] | tuple[str, ...], ontology: Ontology) -> str:
    """The known tails of ``relation`` as an open question names them, in a list: "the kitchen
    and the bedroom" (:func:`known_names` joined)."""
    return join_and(known_names(relation, tails, ontology))


def make_open(head: str, relation: str, ontology: Ontology, *, session: int = 0,
              detection_id: str | None = None, id: str | None = None, known: tuple[str, ...] = (),
              first: bool = False, more: int = 0) -> Question:
    """'Where is the mug, then? Which room?' for (mug.o, ObjInRoom); with ``known`` tails (the
    robot's, sorted by label) it says them and asks for another: 'Where else is the mug, besides
    the kitchen? Which room?'; ``more``: how many other tails it knows and does not name ('...,
    besides the kitchen, the hall and 3 more?'). ``first``: no guess was asked before it ('Where
    is the mug? Which room?')."""
    rel = ontology.relation(relation)
    known = tuple(sorted(known, key=ontology.label))
    if known and rel.open_else_template:
        names = known_names(relation, known, ontology)
        said = f"{', '.join(names)} and {more} more" if more else join_and(names)
        text = rel.open_else_question(ontology.label(head), said)
    else:
        text, known = rel.open_question(ontology.label(head), first=first), ()
    return Question(id or new_id(session), QuestionKind.OPEN, text, head, rel.name, None, session, detection_id,
                    known)


def make_check_back(candidate_key: str, question: Question, ontology: Ontology, *, new: bool | None = None,
                    id: str | None = None) -> Question:
    """'Did you mean the countertop?' about the answer to ``question``; about a name the robot
    does not know (``new``, by default: the key is not in the ontology), whether it is a thing of
    the kind the relation's range wants: 'Is a garage a room?'.
    """
    rel = ontology.relation(question.relation)
    label = ontology.label(candidate_key)
    if new is None:
        new = candidate_key not in ontology.entities
    if new:
        text = f"Is {indefinite(label)} {indefinite(rel.range.label)}?"
    else:
        name = f"the {label}" if rel.range.name in THINGS else f'"{label}"'
        text = f"Did you mean {name}?"
    return Question(id or new_id(question.session, prefix=id_prefix(question.id)), QuestionKind.CHECK_BACK, text,
                    question.head, rel.name, candidate_key, question.session, question.detection_id, question.known)


def say_back(head: str, relation: str, tail: str, ontology: Ontology) -> str:
    """What the robot says after storing a fact: 'OK: the mug is in the kitchen.'"""
    rel = ontology.relation(relation)
    return rel.statement(ontology.label(head), ontology.label(tail))
