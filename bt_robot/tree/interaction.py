"""Behaviours for one detection: query the KB (A), ask the human (B), update the KB (C)."""

from __future__ import annotations

import py_trees
from py_trees.common import Access, Status
from typing_extensions import override

from bt_robot.tree import context as K
from bt_robot.tree import phases
from bt_robot.tree.context import RobotContext

DONT_KNOW_ASKS = 2
"""People asked about a (class, relation) before their "I don't know"s close it (one in a
household of one) ..."""
RETRY_WORTH = 0.25
"""... while asking someone else after an "I don't know" pays: the share of such second askings
that got an answer, (answered + 1) / (asked + 2), at least this. Members of a household mostly
know the same things; where nobody knows, the robot learns to stop asking round."""


def retry_pays(ctx: RobotContext) -> bool:
    """Whether to ask another member after an "I don't know" (see :data:`RETRY_WORTH`)."""
    asked, answered = ctx.counters.get("dont_know_retries", 0), ctx.counters.get("dont_know_retries_answered", 0)
    return (answered + 1) / (asked + 2) >= RETRY_WORTH


class RobotBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour with the robot's context and a blackboard client in the tree's namespace."""

    def __init__(self, name: str, ctx: RobotContext, reads: tuple[str, ...] = (), writes: tuple[str, ...] = ()):
        super().__init__(name)
        self.ctx = ctx
        self.bb = self.attach_blackboard_client(name=name, namespace=ctx.namespace)
        for key in reads:
            self.bb.register_key(key=key, access=Access.READ)
        for key in writes:
            self.bb.register_key(key=key, access=Access.WRITE)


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


class _Dialogue(RobotBehaviour):
    """Poses a question to the human and waits for the answer without blocking a tick."""

    def _pose(self, question) -> None:
        self._question = question
        self._asked_at = self.ctx.world.clock.now
        self._deadline = self.ctx.human_now() + self.ctx.config.answer_timeout
        self.ctx.human.ask(question, self.ctx.human_now())
        self.ctx.say(question.text)
        self.ctx.transcript.append(question.text)

    def _poll(self) -> tuple[str | None, bool]:
        """(answer text, timed out)."""
        text = self.ctx.human.poll(self.ctx.human_now())
        if text is not None:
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


class AskHuman(_Dialogue):
    """Phase B: asks "Is the mug in the kitchen?"; RUNNING until answered or timed out.

    Writes the parsed answer to the blackboard as OUTCOME (a tuple: text, ParsedAnswer | None).
    A timeout is recorded as such and the robot moves on (SUCCESS).
    """

    def __init__(self, ctx: RobotContext, name: str = "AskHuman"):
        super().__init__(name, ctx, reads=(K.GUESS, K.SESSION), writes=(K.QUESTION, K.OUTCOME))

    @override
    def initialise(self) -> None:
        from bt_robot.hri import make_yes_no

        self._question = None
        g = self.bb.get(K.GUESS)
        self.bb.set(K.OUTCOME, None)
        if g is None:
            return
        q = make_yes_no(g.head, g.relation, g.tail, self.ctx.ontology, session=self.bb.get(K.SESSION),
                        detection_id=g.detection_id)
        self.bb.set(K.QUESTION, q)
        choose = getattr(self.ctx.human, "choose", None)  # a household: who is asked
        if choose is not None:
            if g.source == "verify" and self.ctx.beliefs is not None:  # someone who has not said yet
                choose(self.ctx.beliefs.people_on((g.head, g.relation, g.tail)))
            else:  # someone who has not said "I don't know" about it
                choose(self.ctx.dont_know.get((g.head, g.relation), set()))
        self._pose(q)

    @override
    def update(self) -> Status:
        if self._question is None:
            return Status.SUCCESS
        text, timed_out = self._poll()
        if timed_out:
            self.bb.set(K.OUTCOME, ("timeout", None, self._asked_at))
            self.feedback_message = "no answer: moving on"
            return Status.SUCCESS
        if text is None:
            self.feedback_message = "waiting for an answer"
            return Status.RUNNING
        from bt_robot.hri import parse_answer

        self.bb.set(K.OUTCOME, (text, parse_answer(text, self._question, self.ctx.ontology), self._asked_at))
        return Status.SUCCESS


class UpdateKB(_Dialogue):
    """Phase C: store the confirmed fact, or ask for the right one and store it as corrected.

    yes -> (mug, ObjInRoom, kitchen) human-confirmed. no, or "I don't know" -> "Where is the
    mug, then?", the answer fuzzy-matched to an entity of the relation's range (a check-back
    question when unsure; a new entity of the right kind when none matches) and stored as
    human-corrected. "I don't know" to that, a timeout or an answer it cannot understand:
    nothing stored. A fact the robot already holds (prior or told before) is kept as an
    answer that affirms it, not stored again and not counted as new. Either way the robot
    says back what it stored. Each stored fact is one atomic write with its answer.
    """

    def __init__(self, ctx: RobotContext, name: str = "UpdateKB"):
        super().__init__(name, ctx, reads=(K.GUESS, K.QUESTION, K.SESSION),
                         writes=(K.OUTCOME, K.NEW_FACTS, K.ACTIVITY))

    @override
    def initialise(self) -> None:
        self._question = None
        self._stage = "start"
        self._candidate: str | None = None
        self._verdict: str | None = None  # "confirmed" / "other" once the person judged the guess
        self._hedged = False  # the last answer parsed was hedged ("I think so")

    def _finish(self, outcome: str, fact, text, question, asked_at) -> Status:
        g = self.bb.get(K.GUESS)
        # a correction naming a tail the robot already knew: the person says what it knows is the
        # answer, so that (class, relation) is complete and is not asked again
        complete = (outcome == "corrected" and fact is not None
                    and fact[2] in self.ctx.kb.known_tails(fact[0], fact[1]))
        stored = phases.store_answer(self.ctx, question, text, outcome, fact, asked_at, g, hedged=self._hedged)
        if complete:
            self.ctx.complete.add((fact[0], fact[1]))
        # a correction rejects the guess, unless the person had said "I don't know" to it
        if outcome == "rejected" or (outcome == "corrected" and g is not None
                                     and (g.head, g.relation, g.tail) not in self.ctx.undecided):
            self.ctx.rejected.add((g.head, g.relation, g.tail))
        if g is not None and g.source != "verify" and self.ctx.dont_know.get((g.head, g.relation)):
            self.ctx.count("dont_know_retries")  # someone else had not known: did this one?
            if outcome != "unknown":
                self.ctx.count("dont_know_retries_answered")
        if outcome == "unknown" and g is not None and g.source != "verify":
            # "I don't know": ask someone else (once: members share most of what they know, so a
            # third asking rarely finds more, and only while that pays); then it is closed
            who = self.ctx.dont_know.setdefault((g.head, g.relation), set())
            who.add(self.ctx.human.name)
            if len(who) >= min(DONT_KNOW_ASKS, len(getattr(self.ctx.human, "members", [None]))) \
                    or not retry_pays(self.ctx):
                self.ctx.unanswerable.add((g.head, g.relation))
        if stored.statement:
            self.ctx.say(stored.statement)
        self.ctx.count("questions")
        src = f" [{g.source} guess {g.score:.2f}]" if g is not None else ""
        said = " ".join(self.ctx.transcript) or (question.text if question else "")
        self.ctx.log(f"[s{self.bb.get(K.SESSION)} q{self.ctx.counters['questions']}] {said} -> {outcome}"
                     + (f": {stored.statement}" if stored.statement else "") + src
                     + (f" stored=({', '.join(stored.fact)})" if stored.new and stored.fact else ""))
        self.ctx.transcript.clear()
        if stored.fact is not None and not stored.doubted:
            self.ctx.last_stored = stored.fact
        if stored.new and stored.fact is not None:
            self.bb.set(K.NEW_FACTS, (self.bb.get(K.NEW_FACTS) or 0) + 1)
        if self.ctx.live is not None:
            self._publish(stored, outcome, fact, g)
        self.ctx.count(f"outcome_{outcome}")
        if g is not None:  # the person's verdict on the guess, by the guess's source
            self.ctx.count(f"{g.source}_{self._verdict or 'unanswered'}")
            if g.findable:  # simulated person: the question had something to find
                self.ctx.count("findable_questions")
                if self._verdict == "confirmed":
                    self.ctx.count("findable_confirmed")
        self.bb.set(K.OUTCOME, outcome)
        self.bb.set(K.ACTIVITY, "exploring")
        self.feedback_message = outcome
        return Status.SUCCESS

    def _publish(self, stored, outcome: str, fact, g) -> None:
        """The live graph after an answer: a new fact, or a doubted answer, with its belief and who
        said it; a guess the answer made disbelieved, and retracted facts, are no longer drawn."""
        from bt_robot.live import GraphFact

        session = self.bb.get(K.SESSION)
        person = self.ctx.human.name
        src = "human-confirmed" if outcome == "confirmed" else "human-corrected"
        out = []
        if stored.new and stored.fact is not None:
            h, r, t = stored.fact
            out.append(GraphFact(h, r, t, src, session, new=True, belief=stored.belief, person=person))
        elif stored.doubted and fact is not None:
            h, r, t = fact
            out.append(GraphFact(h, r, t, src, session, belief=stored.belief, person=person, status="doubted"))
        gone = list(stored.retracted)
        beliefs = self.ctx.beliefs
        if g is not None and beliefs is not None and not beliefs.trust:
            guess = (g.head, g.relation, g.tail)
            if beliefs.belief(guess) is not None and beliefs.status_of(guess) in ("disbelieved", "retracted"):
                gone.append(guess)
        out += [GraphFact(h, r, t, "human-confirmed", session, belief=beliefs.belief((h, r, t)) if beliefs else None,
                          status="retracted") for h, r, t in gone]
        if out:
            self.ctx.live.add_facts(out)

    @override
    def update(self) -> Status:
        from bt_robot.hri import make_open, parse_answer

        g = self.bb.get(K.GUESS)
        if g is None:
            return Status.SUCCESS
        yn_question = self.bb.get(K.QUESTION)
        if self._stage == "start":
            outcome = self.bb.get(K.OUTCOME)
            text, parsed, asked_at = outcome
            if text == "timeout" and parsed is None:
                return self._finish("timeout", None, None, yn_question, asked_at)
            self._yn = (text, asked_at)
            kind = parsed.kind
            self._hedged = bool(parsed.hedged)
            if g.source == "verify":  # a doubted answer asked again: a yes or a no, no follow-up
                self._verdict = "confirmed" if kind == "yes" else "other" if kind in ("no", "entity", "new_entity") else None
                if kind == "yes":
                    return self._finish("confirmed", (g.head, g.relation, g.tail), text, yn_question, asked_at)
                if kind in ("no", "entity", "new_entity"):
                    return self._finish("rejected", None, text, yn_question, asked_at)
                return self._finish("unknown" if kind == "unknown" else "unparsed", None, text, yn_question, asked_at)
            self._verdict = "confirmed" if kind == "yes" else "other" if kind in ("no", "entity", "new_entity") else None
            if kind == "yes":
                return self._finish("confirmed", (g.head, g.relation, g.tail), text, yn_question, asked_at)
            if kind in ("no", "entity", "new_entity") and parsed.entity:  # "no, the bedroom" / "the bedroom"
                return self._take_entity(parsed, text, yn_question, asked_at)
            if kind == "unparsed":
                self.ctx.say("Sorry, I did not understand that.")
                return self._finish("unparsed", None, text, yn_question, asked_at)
            if kind == "unknown":
                # "I don't know" is not "no": that guess is not asked again, but the person may
                # still know another answer, so ask for it (an open "I don't know" closes the pair)
                phases.store_answer(self.ctx, yn_question, text, "unknown", None, asked_at, g, hedged=self._hedged)
                self.ctx.undecided.add((g.head, g.relation, g.tail))
            else:  # a plain "no": record it, then ask for the right answer
                phases.store_answer(self.ctx, yn_question, text, "rejected", None, asked_at, g, hedged=self._hedged)
                self.ctx.rejected.add((g.head, g.relation, g.tail))
            self._stage = "open"
            self._pose(make_open(g.head, g.relation, self.ctx.ontology, session=self.bb.get(K.SESSION),
                                 detection_id=g.detection_id))
            return Status.RUNNING
        if self._stage in ("open", "check_back"):
            text, timed_out = self._poll()
            if timed_out:
                return self._finish("timeout", None, None, self._question, self._asked_at)
            if text is None:
                return Status.RUNNING
            parsed = parse_answer(text, self._question, self.ctx.ontology)
            self._hedged = bool(parsed.hedged)
            if self._stage == "check_back":
                if parsed.kind == "yes" and self._candidate is not None:  # may be new ("Did you mean the garage?")
                    return self._store_entity(self._candidate, True, text, self._question, self._asked_at)
                if parsed.kind in ("entity", "new_entity", "no") and parsed.entity and parsed.sure:
                    return self._store_entity(parsed.entity, parsed.kind == "new_entity", text, self._question, self._asked_at)
                return self._finish("unknown", None, text, self._question, self._asked_at)
            if parsed.kind in ("entity", "new_entity", "no") and parsed.entity:
                return self._take_entity(parsed, text, self._question, self._asked_at)
            if parsed.kind == "unparsed":
                self.ctx.say("Sorry, I did not understand that.")
                return self._finish("unparsed", None, text, self._question, self._asked_at)
            return self._finish("unknown", None, text, self._question, self._asked_at)
        return Status.FAILURE

    def _take_entity(self, parsed, text, question, asked_at) -> Status:
        from bt_robot.hri import make_check_back

        if not parsed.sure:
            self._candidate = parsed.entity
            self._stage = "check_back"
            self._pose(make_check_back(parsed.entity, question, self.ctx.ontology))
            return Status.RUNNING
        return self._store_entity(parsed.entity, parsed.kind == "new_entity", text, question, asked_at)

    def _store_entity(self, key: str, new_entity: bool, text, question, asked_at) -> Status:
        g = self.bb.get(K.GUESS)
        phases.ensure_entity(self.ctx, key)
        outcome = "confirmed" if key == g.tail else "corrected"
        return self._finish(outcome, (g.head, g.relation, key), text, question, asked_at)

    @override
    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._question is not None and self.ctx.live is not None:
            self.ctx.live.set_question(None)
