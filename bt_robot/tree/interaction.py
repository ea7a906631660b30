"""Behaviours for one detection: query the KB (A), ask the human (B), update the KB (C).

The conversation about a guess is a subtree (:func:`dialogue_subtree`), one behaviour a step, so
the tree's snapshots show where it stands; the blackboard's ``conversation`` holds its state (a
:class:`Conversation`), and what the robot remembers of it afterwards is the context's
:class:`~bt_robot.tree.dialogue.DialogueMemory`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from datetime import datetime
from typing import TYPE_CHECKING

import py_trees
from py_trees.common import Status
from typing_extensions import override

from bt_robot.hri.answers import NAMED, AnswerKind
from bt_robot.language.typed import as_kept
from bt_robot.tree import composites, phases
from bt_robot.tree import context as K
from bt_robot.tree.behaviour import RobotBehaviour
from bt_robot.tree.context import Guess, RobotContext
from bt_robot.vocabulary import BeliefStatus, Group, Outcome, QuestionKind, Source, Word

if TYPE_CHECKING:
    from bt_robot.hri import ParsedAnswer, Question
    from bt_robot.tree.phases import Stored


class NextDetection(RobotBehaviour):
    """Takes the next detection from the last look: SUCCESS with one, FAILURE when none is left."""

    def __init__(self, ctx: RobotContext, name: str = "NextDetection"):
        super().__init__(name, ctx, writes=(K.DETECTIONS, K.DETECTION))

    @override
    def update(self) -> Status:
        pending = list(self.bb.get(K.DETECTIONS) or [])
        if not pending:
            self.feedback_message = "no detection left"
            return Status.FAILURE
        det = pending.pop(0)
        self.bb.set(K.DETECTIONS, pending)
        self.bb.set(K.DETECTION, det)
        self.feedback_message = f"{det.instance or det.label}"
        return Status.SUCCESS


class QueryKB(RobotBehaviour):
    """Phase A: record the sighting, look the class up, choose a relation and guess its tail."""

    def __init__(self, ctx: RobotContext, name: str = "QueryKB"):
        super().__init__(name, ctx, reads=(K.DETECTION, K.SESSION), writes=(K.GUESS, K.ACTIVITY))

    @override
    def update(self) -> Status:
        det = self.bb.get(K.DETECTION)
        det_id = phases.detection_id(self.ctx, det)
        phases.observe(self.ctx, det, self.bb.get(K.SESSION), det_id)
        g = phases.guess(self.ctx, det, det_id)
        self.bb.set(K.GUESS, g)
        self.bb.set(K.ACTIVITY, "asking" if g else "exploring")
        self.feedback_message = f"{g.head} {g.relation} {g.tail} ({g.source})" if g else "nothing to ask"
        return Status.SUCCESS


SORRY = "Sorry, I did not get that."
"""What the robot says to an answer it cannot read (before asking again, or moving on)."""


class Verdict(Word):
    """The person's judgement of a guess, counted by the guess's source (``<source>_<verdict>``)."""

    CONFIRMED = "confirmed"  # the guess holds
    OTHER = "other"  # another tail was named
    UNANSWERED = "unanswered"  # neither


@dataclass(frozen=True)
class Conversation:
    """Where the conversation about a guess stands (the blackboard's ``conversation``).

    ``stage``: the kind of the question asked last, ``question`` and ``asked_at`` that question;
    ``text`` and ``parsed`` its answer (``timed_out``: none came); ``hedged``: the last answer
    parsed was hedged ("I think so"); ``verdict``: the person's judgement of the guess;
    ``tail``: the tail to store once named for sure; ``outcome``: how it ended (None while under
    way); ``follow_up``: the question is an "Anything else?"; ``stored_new``: the last answer
    stored a tail new to the robot.
    """

    guess: Guess
    stage: QuestionKind = QuestionKind.YES_NO
    question: Question | None = None
    asked_at: datetime | None = None
    text: str | None = None
    parsed: ParsedAnswer | None = None
    timed_out: bool = False
    hedged: bool = False
    verdict: Verdict = Verdict.UNANSWERED
    tail: str | None = None
    outcome: Outcome | None = None
    more: tuple[str, ...] = ()  # further tails an answer listing several named ("to drink and to pour")
    follow_up: bool = False  # the question asked last is an "Anything else?"
    stored_new: bool = False  # the answer stored last named a tail new to the robot

    def __repr__(self) -> str:
        g = self.guess
        said = "timeout" if self.timed_out else repr(self.text) if self.text is not None else "waiting"
        end = f" -> {self.outcome}" if self.outcome else ""
        return f"{self.stage} ({g.head} {g.relation} {g.tail}): {said}{end}"

    def named(self) -> bool:
        """The last answer named a tail."""
        return self.parsed is not None and self.parsed.kind in NAMED and bool(self.parsed.entity)


GONE = frozenset({BeliefStatus.DISBELIEVED, BeliefStatus.RETRACTED})
"""Statuses of a guess no longer drawn on the live graph."""


class _Step(RobotBehaviour):
    """A step of the conversation: reads and writes the blackboard's conversation, and stores
    the conversation's answers (phase C) through :func:`bt_robot.tree.phases.store_answer`."""

    def __init__(self, name: str, ctx: RobotContext, reads: tuple[str, ...] = (), writes: tuple[str, ...] = ()):
        super().__init__(name, ctx, reads=(K.GUESS, K.SESSION) + reads,
                         writes=(K.CONVERSATION, K.OUTCOME, K.NEW_FACTS, K.ACTIVITY) + writes)

    @property
    def conv(self) -> Conversation:
        conv = self.bb.get(K.CONVERSATION)
        assert isinstance(conv, Conversation), "a dialogue step outside a conversation"
        return conv

    def _update_conv(self, **changes: object) -> Conversation:
        conv = dataclasses.replace(self.conv, **changes)  # type: ignore[arg-type]
        self.bb.set(K.CONVERSATION, conv)
        return conv

    def _finish(self, outcome: Outcome, fact: tuple[str, str, str] | None, text: str | None,
                reply: str | None = None, more: tuple[str, ...] = ()) -> Status:
        """Stores the conversation's last answer with ``outcome`` (and the further tails ``more``
        it listed), says back what was stored (or ``reply`` when nothing was), counts and logs
        it: the conversation ends (SUCCESS)."""
        conv = self.conv
        g, question, asked_at = conv.guess, conv.question, conv.asked_at
        memory = self.ctx.memory
        retries = memory.retries, memory.retries_answered
        stored = phases.store_answer(self.ctx, question, text, outcome, fact, asked_at, None if conv.follow_up else g,
                                     hedged=conv.hedged, follow_up=conv.follow_up, more=more)
        if memory.retries > retries[0]:  # someone else had not known: did this one?
            self.ctx.count("dont_know_retries")
            if memory.retries_answered > retries[1]:
                self.ctx.count("dont_know_retries_answered")
        said_back = stored.statement or reply
        if said_back:
            self.ctx.say(said_back)
        self.ctx.count("questions")
        src = f" [{g.source} guess {g.score:.2f}]"
        said = " ".join(self.ctx.transcript) or (question.text if question else "")
        self.ctx.log(f"[s{self.bb.get(K.SESSION)} q{self.ctx.counters['questions']}] {said} -> {outcome}"
                     + (f": {said_back}" if said_back else "") + src
                     + (f" stored=({', '.join(stored.fact)})" if stored.new and stored.fact else "")
                     + "".join(f" stored=({', '.join(f)})" for f in stored.more_new))
        self.ctx.transcript.clear()
        if stored.fact is not None and not stored.doubted:
            self.ctx.last_stored = stored.fact
        n_new = int(stored.new and stored.fact is not None) + len(stored.more_new)
        if n_new:
            self.bb.set(K.NEW_FACTS, (self.bb.get(K.NEW_FACTS) or 0) + n_new)
        if self.ctx.live is not None:
            self._publish(stored, outcome, fact, g)
        self.ctx.count(f"outcome_{outcome}")
        if conv.follow_up:  # an "Anything else?": no verdict on the guess
            self.ctx.count("follow_ups")
            if n_new:
                self.ctx.count("follow_ups_new")
        else:  # the person's verdict on the guess, by the guess's source
            self.ctx.count(f"{g.source}_{conv.verdict}")
        if g.findable and not conv.follow_up:  # simulated person: the question had something to find
            self.ctx.count("findable_questions")
            if conv.verdict is Verdict.CONFIRMED:
                self.ctx.count("findable_confirmed")
        self._update_conv(outcome=outcome, stored_new=bool(n_new))
        self.bb.set(K.OUTCOME, outcome)
        self.bb.set(K.ACTIVITY, "exploring")
        self.feedback_message = str(outcome)
        return Status.SUCCESS

    def _publish(self, stored: Stored, outcome: Outcome, fact: tuple[str, str, str] | None, g: Guess) -> None:
        """The live graph after an answer: a new fact, or a doubted answer, with its belief and who
        said it; a guess the answer made disbelieved, and retracted facts, are no longer drawn."""
        from bt_robot.live import GraphFact

        session = self.bb.get(K.SESSION)
        person = self.ctx.human.name
        src = outcome.source
        out = []
        if stored.new and stored.fact is not None:
            h, r, t = stored.fact
            out.append(GraphFact(h, r, t, src, session, new=True, belief=stored.belief, person=person))
        elif stored.doubted and fact is not None:
            h, r, t = fact
            out.append(GraphFact(h, r, t, src, session, belief=stored.belief, person=person,
                                 status=BeliefStatus.DOUBTED))
        out += [GraphFact(h, r, t, src, session, new=True, person=person) for h, r, t in stored.more_new]
        gone = list(stored.retracted)
        beliefs = self.ctx.beliefs
        if beliefs is not None and beliefs.policy.doubts:
            guess = (g.head, g.relation, g.tail)
            if beliefs.belief(guess) is not None and beliefs.status_of(guess) in GONE:
                gone.append(guess)
        out += [GraphFact(h, r, t, Source.HUMAN_CONFIRMED, session, belief=beliefs.belief((h, r, t)) if beliefs else None,
                          status=BeliefStatus.RETRACTED) for h, r, t in gone]
        if out and self.ctx.live is not None:
            self.ctx.live.add_facts(out)


class _Asking(_Step):
    """A step that poses a question and waits for its answer without blocking a tick.

    An answer it cannot read is recorded as unparsed, and the question asked once more, with an
    apology before it ("Sorry, I did not get that. Is the mug in the kitchen?"); what the person
    says to that is the answer, read or not.
    """

    def _pose(self, question: Question, again: bool = False) -> None:
        self._again = again
        self._question: Question | None = question
        self._asked_at = self.ctx.world.clock.now
        self._deadline = self.ctx.human_now() + self.ctx.config.answer_timeout
        self.ctx.human.ask(question, self.ctx.human_now())
        self.ctx.say(question.text)
        self.ctx.transcript.append(question.text)

    def _poll(self) -> tuple[str | None, bool]:
        """(answer text, timed out)."""
        text = self.ctx.human.poll(self.ctx.human_now())
        if text is not None:
            text = as_kept(text)  # no escapes nor control characters in the KB, the log or the page
            if self.ctx.live is not None:
                self.ctx.live.say("human", text)
                self.ctx.live.set_question(None)
            self.ctx.transcript.append(repr(text))
            return text, False
        if self.ctx.human_now() >= self._deadline:
            if self.ctx.live is not None:
                self.ctx.live.set_question(None)
            return None, True
        return None, False

    def _answer(self) -> Status | None:
        """RUNNING while waiting; None once the answer (or the timeout) is in the conversation."""
        text, timed_out = self._poll()
        if timed_out:
            self._update_conv(timed_out=True)
            self.feedback_message = "no answer"
            return None
        if text is None:
            self.feedback_message = "waiting for an answer"
            return Status.RUNNING
        from bt_robot.hri import parse_answer

        assert self._question is not None
        parsed = parse_answer(text, self._question, self.ctx.ontology)
        if parsed.kind is AnswerKind.UNPARSED and not self._again:
            self._ask_again(text)
            return Status.RUNNING
        self._update_conv(text=text, parsed=parsed, hedged=bool(parsed.hedged))
        return None

    def _ask_again(self, text: str) -> None:
        """Records ``text`` (to the question asked) as unparsed and asks the question once more."""
        from bt_robot.hri.questions import id_prefix, new_id

        q, conv = self._question, self.conv
        assert q is not None
        phases.store_answer(self.ctx, q, text, Outcome.UNPARSED, None, self._asked_at,
                            None if conv.follow_up else conv.guess, follow_up=conv.follow_up)
        self.ctx.count("asked_again")
        again = dataclasses.replace(q, id=new_id(q.session, prefix=id_prefix(q.id)), text=f"{SORRY} {q.text}")
        self._pose(again, again=True)
        self._update_conv(question=again, asked_at=self._asked_at)
        self.feedback_message = "not understood: asked again"


class NothingToAsk(RobotBehaviour):
    """SUCCESS when phase A found nothing to ask about the detection (no conversation)."""

    def __init__(self, ctx: RobotContext, name: str = "NothingToAsk?"):
        super().__init__(name, ctx, reads=(K.GUESS,), writes=(K.OUTCOME, K.CONVERSATION))

    @override
    def update(self) -> Status:
        if self.bb.get(K.GUESS) is not None:
            return Status.FAILURE
        self.bb.set(K.OUTCOME, None)
        self.bb.set(K.CONVERSATION, None)
        return Status.SUCCESS


class AskHuman(_Asking):
    """Phase B: asks "Is the mug in the kitchen?"; RUNNING until answered or timed out (SUCCESS
    either way: the answer, or the timeout, is in the conversation)."""

    def __init__(self, ctx: RobotContext, name: str = "AskHuman"):
        super().__init__(name, ctx, writes=(K.QUESTION,))

    @override
    def initialise(self) -> None:
        from bt_robot.hri import make_yes_no

        self._question = None
        g = self.bb.get(K.GUESS)
        self.bb.set(K.OUTCOME, None)
        if g.form is QuestionKind.OPEN:  # the open question at once (the gain rule: bt_robot.tree.worth)
            from bt_robot.hri import make_open

            said, more = phases.said_known(self.ctx, g.head, g.relation)
            q = make_open(g.head, g.relation, self.ctx.ontology, session=self.bb.get(K.SESSION),
                          detection_id=g.detection_id, known=said, first=True, more=more)
        else:
            q = make_yes_no(g.head, g.relation, g.tail, self.ctx.ontology, session=self.bb.get(K.SESSION),
                            detection_id=g.detection_id)
        self.bb.set(K.QUESTION, q)
        choose = getattr(self.ctx.human, "choose", None)  # a household: who is asked
        if choose is not None:
            if g.source == Group.VERIFY and self.ctx.beliefs is not None:  # someone who has not said yet
                choose(self.ctx.beliefs.people_on((g.head, g.relation, g.tail)))
            else:  # someone who has not said "I don't know" about it
                choose(self.ctx.dont_know.get((g.head, g.relation), set()))
        self.bb.set(K.CONVERSATION, Conversation(g, stage=q.kind))
        self._pose(q)
        self._update_conv(question=q, asked_at=self._asked_at)

    @override
    def update(self) -> Status:
        waiting = self._answer()
        if waiting is not None:
            return waiting
        conv = self.conv
        if conv.parsed is not None:
            kind = conv.parsed.kind
            self._update_conv(verdict=Verdict.CONFIRMED if kind is AnswerKind.YES
                              else Verdict.OTHER if kind in NAMED else Verdict.UNANSWERED)
            self.feedback_message = str(kind)
        return Status.SUCCESS


class NoAnswer(_Step):
    """No answer came: stored as a timeout (SUCCESS); FAILURE when one did."""

    def __init__(self, ctx: RobotContext, name: str = "NoAnswer"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        return self._finish(Outcome.TIMEOUT, None, None) if self.conv.timed_out else Status.FAILURE


VERIFIED = {AnswerKind.YES: Outcome.CONFIRMED, AnswerKind.NO: Outcome.REJECTED, AnswerKind.ENTITY: Outcome.REJECTED,
            AnswerKind.NEW_ENTITY: Outcome.REJECTED, AnswerKind.UNKNOWN: Outcome.UNKNOWN,
            AnswerKind.UNPARSED: Outcome.UNPARSED}
"""How the answer to a doubted answer asked again ends, by its kind (no follow-up question)."""


class Verified(_Step):
    """A doubted answer asked again: a yes confirms it, a no (or a name) rejects it, and nothing
    follows (SUCCESS); FAILURE when the guess is not a doubted answer."""

    def __init__(self, ctx: RobotContext, name: str = "Verified"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        g = conv.guess
        if g.source != Group.VERIFY:
            return Status.FAILURE
        assert conv.parsed is not None
        outcome = VERIFIED[conv.parsed.kind]
        fact = (g.head, g.relation, g.tail) if outcome is Outcome.CONFIRMED else None
        return self._finish(outcome, fact, conv.text, SORRY if outcome is Outcome.UNPARSED else None)


class Confirmed(_Step):
    """A yes: the guess stored as confirmed (SUCCESS); FAILURE on any other answer."""

    def __init__(self, ctx: RobotContext, name: str = "Confirmed"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        if conv.parsed is None or conv.parsed.kind is not AnswerKind.YES or conv.stage is not QuestionKind.YES_NO:
            return Status.FAILURE
        g = conv.guess
        return self._finish(Outcome.CONFIRMED, (g.head, g.relation, g.tail), conv.text)


class NotUnderstood(_Step):
    """An answer not understood when asked again: stored as unparsed and said so (SUCCESS);
    FAILURE on an answer that was understood."""

    def __init__(self, ctx: RobotContext, name: str = "NotUnderstood"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        if conv.parsed is None or conv.parsed.kind is not AnswerKind.UNPARSED:
            return Status.FAILURE
        return self._finish(Outcome.UNPARSED, None, conv.text, SORRY)


class Guessed(_Step):
    """SUCCESS when the conversation's first question was the guess (a yes/no question), so an
    open question may follow a no; FAILURE when the open question was asked at once."""

    def __init__(self, ctx: RobotContext, name: str = "Guessed?"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        return Status.SUCCESS if self.conv.stage is QuestionKind.YES_NO else Status.FAILURE


class TailNamed(_Step):
    """SUCCESS when the answer named a tail ("no, the bedroom", "the bedroom")."""

    def __init__(self, ctx: RobotContext, name: str = "TailNamed?"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        return Status.SUCCESS if self.conv.named() else Status.FAILURE


class RecordNo(_Step):
    """Stores a plain "no" to the guess (rejected), or an "I don't know" (which is not no: the
    guess is not asked again, but the person may still know another answer); SUCCESS."""

    def __init__(self, ctx: RobotContext, name: str = "RecordNo"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        said_unknown = conv.parsed is not None and conv.parsed.kind is AnswerKind.UNKNOWN
        outcome = Outcome.UNKNOWN if said_unknown else Outcome.REJECTED
        phases.store_answer(self.ctx, conv.question, conv.text, outcome, None, conv.asked_at, conv.guess,
                            hedged=conv.hedged)
        self.feedback_message = str(outcome)
        return Status.SUCCESS


class _FollowUp(_Asking):
    """A follow-up question: posed when the step starts, its answer read from the next tick on."""

    stage = QuestionKind.OPEN

    def _make(self, conv: Conversation) -> Question:
        raise NotImplementedError

    @override
    def initialise(self) -> None:
        self._question = None
        q = self._make(self.conv)
        self._pose(q)
        self._update_conv(stage=self.stage, question=q, asked_at=self._asked_at, text=None, parsed=None)
        self._posed_now = True

    def _settles(self, conv: Conversation) -> bool:
        raise NotImplementedError

    @override
    def update(self) -> Status:
        if self._posed_now:  # the question was just asked
            self._posed_now = False
            return Status.RUNNING
        waiting = self._answer()
        if waiting is not None:
            return waiting
        conv = self.conv
        return Status.SUCCESS if not conv.timed_out and self._settles(conv) else Status.FAILURE

    @override
    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._question is not None and self.ctx.live is not None:
            self.ctx.live.set_question(None)


class AskOpen(_FollowUp):
    """Asks "Where is the mug, then?" (saying the tails the robot knows: "Where else is the mug,
    besides the kitchen?"); RUNNING until answered; SUCCESS when the answer names a tail, FAILURE
    when it does not (or none came)."""

    stage = QuestionKind.OPEN

    def __init__(self, ctx: RobotContext, name: str = "AskOpen"):
        super().__init__(name, ctx)

    @override
    def _make(self, conv: Conversation) -> Question:
        from bt_robot.hri import make_open

        g = conv.guess
        said, more = phases.said_known(self.ctx, g.head, g.relation)
        return make_open(g.head, g.relation, self.ctx.ontology, session=self.bb.get(K.SESSION),
                         detection_id=g.detection_id, known=said, more=more)

    @override
    def _settles(self, conv: Conversation) -> bool:
        return conv.named()


class SureOfTail(_Step):
    """SUCCESS when the named tail was matched surely (it is the tail to store)."""

    def __init__(self, ctx: RobotContext, name: str = "Sure?"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        parsed = self.conv.parsed
        if parsed is None or not parsed.sure:
            return Status.FAILURE
        self._update_conv(tail=parsed.entity, more=parsed.more)
        return Status.SUCCESS


class CheckBack(_FollowUp):
    """Asks "Did you mean the garage?" about a loosely matched tail; SUCCESS with the tail to store
    on a yes (or a sure other name), FAILURE otherwise."""

    stage = QuestionKind.CHECK_BACK

    def __init__(self, ctx: RobotContext, name: str = "CheckBack"):
        super().__init__(name, ctx)

    @override
    def initialise(self) -> None:
        # the answer checked is recorded first, as unsure (no claim: what it named is not known
        # yet), so that each question the person was asked is one record; the check-back's answer
        # is the dialogue's open answer, recorded next (StoreTail, StoreUnanswered)
        conv = self.conv
        assert conv.question is not None
        phases.store_answer(self.ctx, conv.question, conv.text, Outcome.UNSURE, None, conv.asked_at,
                            None if conv.follow_up else conv.guess, hedged=conv.hedged, follow_up=conv.follow_up)
        self.ctx.count("checked_back")
        super().initialise()

    @override
    def _make(self, conv: Conversation) -> Question:
        from bt_robot.hri import make_check_back

        assert conv.parsed is not None and conv.parsed.entity is not None and conv.question is not None
        self._candidate = conv.parsed.entity
        return make_check_back(conv.parsed.entity, conv.question, self.ctx.ontology)

    @override
    def _settles(self, conv: Conversation) -> bool:
        p = conv.parsed
        if p is None:
            return False
        if p.kind is AnswerKind.YES:  # may be new ("Is a garage a room?")
            self._update_conv(tail=self._candidate, more=())
            return True
        if p.kind in NAMED and p.entity and p.sure:
            self._update_conv(tail=p.entity, more=())
            return True
        return False


class StoreTail(_Step):
    """Stores the named tail: confirmed when it is the guess's, else corrected (a new entity of
    the range's kind when the robot did not know it); SUCCESS."""

    def __init__(self, ctx: RobotContext, name: str = "StoreTail"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        g, key = conv.guess, conv.tail
        assert key is not None
        for t in (key, *conv.more):
            phases.ensure_entity(self.ctx, t)
        confirmed = key == g.tail and g.form is QuestionKind.YES_NO  # an open question asked at once confirms nothing
        return self._finish(Outcome.CONFIRMED if confirmed else Outcome.CORRECTED, (g.head, g.relation, key),
                            conv.text, more=conv.more)


class MorePays(_Step):
    """SUCCESS when the answer stored last named a tail new to the robot, (class, relation) is
    not closed, and asking "Anything else?" still pays (the run's share of follow-ups that named
    a new tail, :meth:`~bt_robot.tree.dialogue.DialogueMemory.follow_up_pays`); FAILURE ends the
    follow-ups."""

    def __init__(self, ctx: RobotContext, name: str = "MorePays?"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        g = conv.guess
        if not conv.stored_new or g.source == Group.VERIFY or phases.closed(self.ctx, g.head, g.relation):
            return Status.FAILURE
        if g.ask is not None:  # the gain rule: while this relation's follow-ups bring enough
            from bt_robot.tree.worth import follow_up_pays, threshold

            return Status.SUCCESS if follow_up_pays(self.ctx, g.relation) >= threshold(self.ctx) else Status.FAILURE
        return Status.SUCCESS if self.ctx.memory.follow_up_pays() else Status.FAILURE


class AskMore(_FollowUp):
    """Asks "Anything else?" about the guess's (class, relation) (the person leaves out every tail
    the robot holds, the one just named too); RUNNING until answered; SUCCESS when the answer
    names a tail, FAILURE when it does not (or none came)."""

    stage = QuestionKind.OPEN

    def __init__(self, ctx: RobotContext, name: str = "AnythingElse"):
        super().__init__(name, ctx)

    @override
    def initialise(self) -> None:
        conv = self.conv
        # what this conversation has said, the person's names too: all an "Anything else?" leaves
        # out once the question named only some of what the robot knows ([run] besides_at_most)
        self._said = set(conv.question.known if conv.question is not None else ()) | \
            {t for t in (conv.tail, *conv.more) if t is not None}
        self._update_conv(follow_up=True, stored_new=False, timed_out=False, hedged=False, tail=None, more=(),
                          outcome=None,
                          verdict=Verdict.UNANSWERED)
        super().initialise()

    @override
    def _make(self, conv: Conversation) -> Question:
        from bt_robot.hri.questions import make_anything_else
        from bt_robot.tree.dialogue import FOLLOW_UP_ID_PREFIX

        g = conv.guess
        known = self.ctx.kb.known_tails(g.head, g.relation)
        if self.ctx.config.besides_at_most and len(known) > int(self.ctx.config.besides_at_most):
            known &= self._said
        return make_anything_else(g.head, g.relation, tuple(known),
                                  session=self.bb.get(K.SESSION), detection_id=g.detection_id,
                                  prefix=FOLLOW_UP_ID_PREFIX)

    @override
    def _settles(self, conv: Conversation) -> bool:
        return conv.named()


class StoreUnanswered(_Step):
    """The follow-up brought no tail: stored as a timeout, an answer not understood (said so) or
    an "I don't know"; SUCCESS."""

    def __init__(self, ctx: RobotContext, name: str = "StoreUnanswered"):
        super().__init__(name, ctx)

    @override
    def update(self) -> Status:
        conv = self.conv
        if conv.timed_out:
            return self._finish(Outcome.TIMEOUT, None, None)
        if conv.parsed is not None and conv.parsed.kind is AnswerKind.UNPARSED:
            return self._finish(Outcome.UNPARSED, None, conv.text, SORRY)
        return self._finish(Outcome.UNKNOWN, None, conv.text)


def dialogue_subtree(ctx: RobotContext) -> py_trees.behaviour.Behaviour:
    """The conversation about phase A's guess (B and C), one behaviour a step::

        Dialogue (selector)
        |-- NothingToAsk?
        `-- Converse (sequence)
            |-- AskHuman                       B: "Is the mug in the kitchen?" (or, as the gain
            |                                     rule may choose, "Where is the mug?" at once)
            `-- UpdateKB (selector)            C: the first branch that ends the conversation
                |-- NoAnswer | Verified | Confirmed | NotUnderstood    (stored at once)
                |-- Correct (sequence)
                |   |-- Tail (selector): TailNamed? | OpenQuestion (sequence): Guessed? -> RecordNo -> AskOpen
                |   |-- SureOfTail (selector): Sure? | CheckBack
                |   `-- StoreTail
                `-- StoreUnanswered
            `-- More                           "Anything else?" while it pays (:func:`more_subtree`)

    A yes stores the guess as human-confirmed. A no, or "I don't know", is recorded and the
    person asked for the right tail ("Where is the mug, then?"); a tail named ("no, the bedroom"
    at once, or to the open question) is fuzzy-matched to an entity of the relation's range (a
    check-back question when unsure; a new entity of the right kind when none matches) and
    stored as human-corrected. "I don't know" to that, a timeout or an answer it cannot
    understand: nothing stored. A fact the robot already holds (prior or told before) is kept as
    an answer that affirms it, not stored again and not counted as new. Either way the robot
    says back what it stored. Each stored fact is one atomic write with its answer.
    """
    seq, sel = composites.Sequence, composites.Selector
    return sel("Dialogue", memory=True, children=[
        NothingToAsk(ctx),
        seq("Converse", memory=True, children=[
            AskHuman(ctx),
            sel("UpdateKB", memory=True, children=[
                NoAnswer(ctx), Verified(ctx), Confirmed(ctx), NotUnderstood(ctx),
                seq("Correct", memory=True, children=[
                    sel("Tail", memory=True, children=[
                        TailNamed(ctx),
                        seq("OpenQuestion", memory=True, children=[Guessed(ctx), RecordNo(ctx), AskOpen(ctx)]),
                    ]),
                    sel("SureOfTail", memory=True, children=[SureOfTail(ctx), CheckBack(ctx)]),
                    StoreTail(ctx),
                ]),
                StoreUnanswered(ctx),
            ]),
            more_subtree(ctx),
        ]),
    ])


def more_subtree(ctx: RobotContext) -> py_trees.behaviour.Behaviour:
    """"Anything else?" after an answer that named a tail new to the robot, again after each
    answer that names another, while it pays; always SUCCESS::

        More (FailureIsSuccess, Repeat until failure)
        `-- AnythingElse? (sequence)
            |-- MorePays?
            `-- (selector)
                |-- (sequence): AnythingElse -> MoreSure? | MoreCheckBack -> StoreMore
                `-- StoreNoMore
    """
    seq, sel = composites.Sequence, composites.Selector
    once = seq("AnythingElse?", memory=True, children=[
        MorePays(ctx),
        sel("MoreAnswer", memory=True, children=[
            seq("MoreNamed", memory=True, children=[
                AskMore(ctx), sel("SureOfMore", memory=True, children=[SureOfTail(ctx, "MoreSure?"),
                                                                        CheckBack(ctx, "MoreCheckBack")]),
                StoreTail(ctx, "StoreMore"),
            ]),
            StoreUnanswered(ctx, "StoreNoMore"),
        ]),
    ])
    return py_trees.decorators.FailureIsSuccess("More", py_trees.decorators.Repeat("MoreLoop", once, num_success=-1))
