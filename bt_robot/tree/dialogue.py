"""What the dialogue remembers, by one rule set: :class:`DialogueMemory`.

Every answer the robot records goes through :meth:`DialogueMemory.record`, once, as it is
stored (live, from :func:`bt_robot.tree.phases.store_answer` and
:func:`~bt_robot.tree.phases.apply_correction`). A resumed run builds its memory by replaying
the same method over the KB's answers (:meth:`DialogueMemory.replay`), so what the robot will not
ask again after a resume is what it would not have asked again had it not stopped.

The memory::

    rejected      (class, relation, tail) guesses a person said no to (or took back)
    undecided     guesses a person answered "I don't know" to (not no: the open question follows)
    asked         (class, relation) -> times the robot chose to ask about it
    dont_know     (class, relation) -> who answered "I don't know" to its open question
    unanswerable  (class, relation) nobody could answer: not asked again
    complete      (class, relation) a person answered with a tail the robot already knew
    follow_ups    "Anything else?" asked, and follow_ups_new those whose answer named a new tail
    worth         what each kind of question has bought so far (:class:`Worth`): the share of
                  yes/no guesses confirmed by the guess's group, of open questions that named a new
                  tail by relation and by whether a tail was known, of follow-ups by relation

An answer that named a tail only loosely is recorded as unsure, with no claim, and its
check-back's answer is the next record: the dialogue's open answer (for a yes/no guess, the
guess's). Neither the live memory nor a replay counts the unsure record as an answer.

What a replay cannot know, because the KB's answers do not say it (the case is rare; see
docs/robot.md, "Phase C"): whether an answer with no claims was to a doubted answer asked again
(the KB keeps a question's group with its claims only).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Protocol

from bt_robot.vocabulary import Group, Outcome, QuestionKind, Source

Triple = tuple[str, str, str]
Pair = tuple[str, str]

DONT_KNOW_ASKS = 2
"""People asked about a (class, relation) before their "I don't know"s close it (one in a
household of one) ..."""
RETRY_WORTH = 0.25
"""... while asking someone else after an "I don't know" pays: the share of such second askings
that got an answer, (answered + 1) / (asked + 2), at least this. Members of a household mostly
know the same things; where nobody knows, the robot learns to stop asking round."""
FOLLOW_UP_WORTH = 0.25
"""Ask "Anything else?" after an answer that named something new while the share of such
follow-ups that named a new tail, (new + 1) / (asked + 2), is at least this (as for asking a
second person, :data:`RETRY_WORTH`)."""
FOLLOW_UP_ID_PREFIX = "m"
"""The id of an "Anything else?" starts with this (its record's kind is "open"): a replay
tells a follow-up from a dialogue's first open question by it."""
NAMES_A_TAIL = frozenset({Outcome.CONFIRMED, Outcome.CORRECTED})
"""Outcomes of an answer that named a tail (the guess's, or another)."""
OPEN_QUESTION_FOLLOWS = frozenset({Outcome.REJECTED, Outcome.UNKNOWN})
"""Outcomes of a yes/no answer after which the robot asks the open question."""


@dataclass(frozen=True)
class Answer:
    """One recorded answer, as the dialogue memory reads it.

    ``kind``: yes_no, open (a check-back's answer is recorded as its open question's) or
    correction ("no, I meant the bathroom" after a say-back). ``guess``: the triple the yes/no
    question asked about (for a correction: the fact taken back); None when not known (an open
    answer's is the yes/no answer's before it). ``known``: the answer's fact's tail was known to
    the robot before the answer. ``verify``: the question asked a doubted answer again.
    """

    kind: QuestionKind
    outcome: Outcome
    head: str | None
    relation: str | None
    person: str
    guess: Triple | None = None
    fact: Triple | None = None
    known: bool = False
    verify: bool = False
    follow_up: bool = False  # the answer to an "Anything else?"
    group: str | None = None  # a yes/no question's guess group (experience, embedding, ...)
    had_known: bool = False  # a tail of (head, relation) was known when the question was asked
    stored_new: bool = False  # the answer stored a fact new to the robot (believed, not doubted)

    @property
    def final(self) -> bool:
        """Whether the answer ends its dialogue: all do but a "no" or "I don't know" to a guess's
        yes/no question, after which the robot asks the open question."""
        return not (self.kind is QuestionKind.YES_NO and not self.verify and self.outcome in OPEN_QUESTION_FOLLOWS)

    @staticmethod
    def from_record(qa: "AnswerRecord", given: set[Triple], last_fact: dict[Pair, Triple]) -> "Answer":
        """The answer a KB record holds, ``given`` the facts known before it and ``last_fact`` the
        last fact recorded for each (class, relation) (what a correction takes back)."""
        fact = _triple(qa.fact)
        outcome, kind = Outcome(qa.outcome), QuestionKind.of_record(qa.kind, qa.question_id)
        if fact is None and outcome in NAMES_A_TAIL and qa.head and qa.relation:
            # the tail the answer named, from its claims (the KB links an answer to a fact record
            # only when the answer stored it: not when the robot held the triple already)
            named = [t for t, holds in qa.claims if holds]
            fact = (qa.head, qa.relation, named[-1]) if named else None
        person = qa.person or "?"
        if kind is QuestionKind.CORRECTION:
            taken_back = last_fact.get((qa.head, qa.relation)) if qa.head and qa.relation else None
            if outcome is Outcome.REJECTED and qa.head and qa.relation and qa.tail:
                taken_back = (qa.head, qa.relation, qa.tail)
            return Answer(kind, outcome, qa.head, qa.relation, person, taken_back, fact)
        guess = (qa.head, qa.relation, qa.tail) if kind is QuestionKind.YES_NO and qa.head and qa.relation \
            and qa.tail else None
        return Answer(kind, outcome, qa.head, qa.relation, person, guess, fact,
                      known=fact is not None and fact in given, verify=qa.group == Group.VERIFY,
                      follow_up=kind is QuestionKind.OPEN and qa.question_id.startswith(FOLLOW_UP_ID_PREFIX),
                      group=qa.group, stored_new=qa.fact is not None and _triple(qa.fact) not in given)


class AnswerRecord(Protocol):
    """What :meth:`Answer.from_record` reads of a KB answer (``bt_robot.kb.QA``)."""

    question_id: str
    session: int | None
    kind: QuestionKind
    outcome: Outcome
    head: str | None
    relation: str | None
    tail: str | None
    person: str | None
    group: str | None
    claims: tuple[tuple[str, bool], ...]

    @property
    def fact(self) -> object | None:
        """The fact the answer produced (head, relation, tail attributes), or None."""


def _triple(fact: object | None) -> Triple | None:
    if fact is None:
        return None
    return (getattr(fact, "head"), getattr(fact, "relation"), getattr(fact, "tail"))


Tally = list[int]  # [asked, paid]


def share(tally: Tally | None) -> float:
    """(paid + 1) / (asked + 2): the share a tally's questions paid, as the run has seen it (a
    half before any)."""
    asked, paid = tally if tally is not None else (0, 0)
    return (paid + 1) / (asked + 2)


@dataclass
class Worth:
    """What each kind of question has bought so far in this run: the yes/no guesses confirmed of
    those a person judged (yes, no, or another tail), by the guess's group; the open questions (a dialogue's first, or after a no) that stored a fact
    new to the robot (believed, not doubted), by (relation, whether a tail of it was known); the
    "Anything else?" that stored one, by relation. Each a :data:`Tally`, read through
    :func:`share`."""

    guessed: dict[str, Tally] = field(default_factory=dict)
    opened: dict[tuple[str, bool], Tally] = field(default_factory=dict)
    followed: dict[str, Tally] = field(default_factory=dict)

    @staticmethod
    def _add(table: dict, key, paid: bool) -> None:
        t = table.setdefault(key, [0, 0])
        t[0] += 1
        t[1] += int(paid)

    def record(self, a: Answer) -> None:
        """Counts one answer (not one asked again, timed out or to a doubted answer asked again)."""
        if a.outcome in (Outcome.UNPARSED, Outcome.TIMEOUT) or a.verify or a.relation is None \
                or a.kind is QuestionKind.CORRECTION:
            return
        new = a.stored_new
        if a.kind is QuestionKind.YES_NO:
            if a.outcome is not Outcome.UNKNOWN and a.group is not None:  # judged (the KB keeps a group with a claim)
                self._add(self.guessed, a.group, a.outcome is Outcome.CONFIRMED)
        elif a.follow_up:
            self._add(self.followed, a.relation, new)
        else:
            self._add(self.opened, (a.relation, a.had_known), new)


@dataclass
class DialogueMemory:
    """What the robot remembers of its conversations (see the module's docstring)."""

    members: int = 1  # people in the household (who can be asked again after an "I don't know")
    rejected: set[Triple] = field(default_factory=set)
    undecided: set[Triple] = field(default_factory=set)
    asked: dict[Pair, int] = field(default_factory=dict)
    unanswerable: set[Pair] = field(default_factory=set)
    complete: set[Pair] = field(default_factory=set)
    dont_know: dict[Pair, set[str]] = field(default_factory=dict)
    retries: int = 0  # answers to a (class, relation) someone else had answered "I don't know" to ...
    retries_answered: int = 0  # ... and of those, the ones that were not "I don't know" again
    follow_ups: int = 0  # answers to "Anything else?" ...
    follow_ups_new: int = 0  # ... and of those, the ones that named a tail the robot did not know
    worth: Worth = field(default_factory=Worth)
    _pending: Triple | None = None  # the guess whose open question is being answered
    _unread: tuple[QuestionKind, Triple | None] | None = None  # the last answer, when it was not read
    _checking: Pair | None = None  # (class, relation) of the last answer when it named a tail loosely: its check-back's comes next

    def asking(self, head: str, relation: str) -> None:
        """The robot chose to ask about (head, relation)."""
        self.asked[(head, relation)] = self.asked.get((head, relation), 0) + 1

    def retry_pays(self) -> bool:
        """Whether to ask another member after an "I don't know" (see :data:`RETRY_WORTH`)."""
        return (self.retries_answered + 1) / (self.retries + 2) >= RETRY_WORTH

    def follow_up_pays(self) -> bool:
        """Whether to ask "Anything else?" after an answer that named something new (see
        :data:`FOLLOW_UP_WORTH`)."""
        return (self.follow_ups_new + 1) / (self.follow_ups + 2) >= FOLLOW_UP_WORTH

    def record(self, a: Answer) -> None:
        """The one rule set: what one answer changes in the memory."""
        if a.kind is QuestionKind.CORRECTION:  # the person took back the fact the robot said back
            if a.guess is not None:
                self.rejected.add(a.guess)
            return
        if a.outcome is Outcome.UNPARSED:  # not read: the question is asked again (once), or left
            unread = (a.kind, a.guess)
            self._unread = None if self._unread == unread else unread
            return
        if a.outcome is Outcome.UNSURE:  # a name heard loosely: the check-back's answer is the next record
            self._checking = (a.head, a.relation) if a.head and a.relation else None
            if a.kind is QuestionKind.YES_NO and a.guess is not None:
                self._pending = a.guess  # the check-back's answer belongs to this guess
            return
        self._unread, self._checking = None, None
        self.worth.record(a)
        if a.follow_up:
            self.follow_ups += 1
            if a.outcome in NAMES_A_TAIL and a.fact is not None and not a.known:
                self.follow_ups_new += 1
        guess = a.guess
        if guess is None and a.kind is not QuestionKind.YES_NO and self._pending is not None \
                and self._pending[:2] == (a.head, a.relation):
            guess = self._pending  # the open question's answer belongs to the guess before it
        if not a.final:  # a "no" or "I don't know" to the guess: the open question follows
            if guess is not None:
                (self.undecided if a.outcome is Outcome.UNKNOWN else self.rejected).add(guess)
            self._pending = guess
            return
        self._pending = None
        # a correction naming a tail the robot already knew: the person says what it knows is the
        # answer, so that (class, relation) is complete and is not asked again
        if a.outcome is Outcome.CORRECTED and a.fact is not None and a.known:
            self.complete.add((a.fact[0], a.fact[1]))
        # a correction rejects the guess, unless the person had said "I don't know" to it
        if guess is not None and (a.outcome is Outcome.REJECTED
                                  or (a.outcome is Outcome.CORRECTED and guess not in self.undecided)):
            self.rejected.add(guess)
        if a.verify or a.head is None or a.relation is None:
            return
        pair = (a.head, a.relation)
        if self.dont_know.get(pair):  # someone else had not known: did this one?
            self.retries += 1
            if a.outcome is not Outcome.UNKNOWN:
                self.retries_answered += 1
        if a.outcome is Outcome.UNKNOWN:
            # "I don't know": ask someone else (once: members share most of what they know, so a
            # third asking rarely finds more, and only while that pays); then it is closed
            who = self.dont_know.setdefault(pair, set())
            who.add(a.person)
            if len(who) >= min(DONT_KNOW_ASKS, self.members) or not self.retry_pays():
                self.unanswerable.add(pair)

    @classmethod
    def replay(cls, answers: Iterable[AnswerRecord], prior: Iterable[Triple] = (), members: int = 1,
               taken_in: Iterable[tuple[Triple, int]] = ()) -> "DialogueMemory":
        """The memory a run that recorded ``answers`` (oldest first) holds, with ``prior`` the facts
        it knew before any and ``taken_in`` (fact, session) those it took in at a session's start
        (a fleet's pooled facts): :meth:`record` over each answer, and :meth:`asking` for each
        dialogue's first answer."""
        import dataclasses

        memory = cls(members=members)
        given = set(prior)
        pairs = {t[:2] for t in given}  # the (class, relation) of which a tail is known
        later = sorted(taken_in, key=lambda ts: ts[1])
        last_fact: dict[Pair, Triple] = {}
        for qa in answers:
            while later and later[0][1] <= (qa.session or 0):  # held from the start of its session
                t = later.pop(0)[0]
                given.add(t)
                pairs.add(t[:2])
            a = Answer.from_record(qa, given, last_fact)
            if a.head is not None and a.relation is not None and (a.head, a.relation) in pairs:
                a = dataclasses.replace(a, had_known=True)
            # the question asked again, or a check-back: not a dialogue's first answer
            # (a check-back's answer is about the answer checked's pair: a run killed before it came
            # goes on with another dialogue, whose first answer is a new asking)
            again = (memory._unread is not None and memory._unread == (a.kind, a.guess)) \
                or (memory._checking is not None and memory._checking == (a.head, a.relation))
            if a.kind is not QuestionKind.CORRECTION and not a.verify and not a.follow_up and a.head and a.relation \
                    and not again and (
                    a.kind is QuestionKind.YES_NO or memory._pending is None
                    or memory._pending[:2] != (a.head, a.relation)):
                memory.asking(a.head, a.relation)  # a dialogue's first answer
            memory.record(a)
            stored = _triple(qa.fact)
            if stored is not None:
                given.add(stored)
                pairs.add(stored[:2])
            if a.kind is not QuestionKind.CORRECTION and a.fact is not None:  # what the robot said back
                last_fact[(a.fact[0], a.fact[1])] = a.fact
        return memory

    @classmethod
    def from_kb(cls, kb: "_AnswersKB", members: int = 1) -> "DialogueMemory":
        """:meth:`replay` over a KB's answers, with its prior facts and a fleet's pooled ones (as
        the live dialogue knew them: every source a known tail is read from)."""
        rows = kb.fact_rows(sources=[Source.PRIOR, Source.FLEET])
        prior = [(h, r, t) for h, r, t, src, _ in rows if src == Source.PRIOR]
        pooled = [((h, r, t), s) for h, r, t, src, s in rows if src == Source.FLEET]
        return cls.replay(kb.answers(), prior, members, taken_in=pooled)


class _AnswersKB(Protocol):
    def fact_rows(self, sources: Iterable[str] | None = None) -> Iterable[tuple[str, str, str, str, int]]: ...

    def answers(self, session: int | None = None) -> list: ...

