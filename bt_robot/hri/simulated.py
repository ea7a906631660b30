"""A simulated person: answers from the household truth, in varied natural phrasings.

Seeded and deterministic. ``error_rate``: the share of answers that are wrong (a yes for a false
guess, a no for a true one, a wrong name); ``dont_know_rate``: the share of "I don't know";
``silence_rate``: the share of questions never answered; ``lists``: at most this many tails
named in one answer to an open question ("to drink and to pour"; 1, the default: one, as before;
above 1, a seeded draw of 1 to ``lists`` of the tails she knows and the question leaves open); ``delay``: (min, max) simulated seconds
before an answer arrives; ``typo_rate``: the share of names typed with a letter missing (which
makes the robot check back); ``correction_rate``: the share of "no"s that name the right
answer; ``closed_world``: what the truth lacks is false (a yes/no guess about a (head, relation)
with no true tails gets "no" instead of "I don't know"). The truth's withheld tails (the run's
exams) are answered as any triple she does not hold: a yes/no guess of one gets what a guess of
any false tail of that (head, relation) gets (a "no", perhaps naming a tail she knows, or "I don't
know" where she knows no tail at all), so her answers tell no rule where the exams lie; an open
question whose only true tails are withheld gets "I don't know", and she never names one, not
even by mistake (a wrong "yes" to a guess of one is an error like any other: the run counts such a
triple as ``exam_taught`` and drops it from its exam). An open question that says what the robot
knows ("Besides pouring, what else is a mug used for?", :attr:`Question.known`) is understood as a
real person would: she names none of the tails it says (not even by mistake), and where she knows
no other she says so ("nothing else"). Every answer is logged in
:attr:`SimulatedHuman.log` with what the person meant, so a run can score the robot's understanding.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from bt_robot.hri.questions import Question
from bt_robot.hri.truth import HouseholdTruth
from bt_robot.language.english import join_and
from bt_robot.ontology import Ontology

YES = ("yes", "yep", "yeah", "sure is", "correct", "that's right", "yes, {ans}", "uh huh", "of course", "Yes.",
       "absolutely", "yes indeed", "yeah, {ans}", "right", "I think so")
NO = ("no", "nope", "nah", "not really", "wrong", "No.", "I don't think so", "definitely not", "no way")
NO_WITH = ("no, {ans}", "no it's {ans}", "nope, {ans}", "{ans}", "no, {ans} I think", "wrong, it's {ans}",
           "no - {ans}", "nah, {ans}", "it's not, it's {ans}", "no, actually {ans}")
OPEN = ("{ans}", "{ans} I think", "it's {ans}", "{bare}", "probably {ans}", "um, {ans}", "I'd say {ans}",
        "definitely {ans}", "{ans}, obviously", "hmm, {bare} maybe")
NOTHING_ELSE = ("nothing else", "that's all", "nothing else I know of", "only that", "that's it")
DONT_KNOW = ("no idea", "dunno", "I don't know", "not sure", "no clue", "hmm, can't remember", "idk")

# How a person names a tail of each relation ("{t}": the tail's name).
ANSWER_FORM = {
    "ObjInRoom": "in the {t}", "LocInRoom": "in the {t}", "ObjInLoc": "in the {t}", "ObjOnLoc": "on the {t}",
    "HasMat": "made of {t}", "ObjUsedTo": "to {t}", "MatUsedTo": "to {t}", "ObjCanBe": "you can {t} it",
    "MatCanBe": "you can {t} it", "ObjhasState": "it can be {t}", "MathasState": "it can be {t}",
    "OperatesOn": "on a {t}", "HasEffect": "it is {t}", "InverseActionOf": "{t}", "InverseStateOf": "{t}",
}
BARE_FORM = {"ObjInRoom": "the {t}", "LocInRoom": "the {t}", "ObjInLoc": "the {t}", "ObjOnLoc": "the {t}",
             "OperatesOn": "a {t}"}


@dataclass(frozen=True)
class SimAnswer:
    """What the simulated person said and meant."""

    question_id: str
    text: str | None  # None: stays silent
    meant: str  # "yes" | "no" | "unknown" | "entity" | "silent"
    entity: str | None  # the tail named or confirmed
    truthful: bool  # False when the error rate made this answer wrong
    more: tuple[str, ...] = ()  # further tails an answer listing several named


class SimulatedHuman:
    """A seeded simulated person (see the module's docstring for the rates)."""

    def __init__(self, truth: HouseholdTruth, ontology: Ontology, error_rate: float = 0.0,
                 dont_know_rate: float = 0.0, delay: tuple[float, float] = (2.0, 8.0), silence_rate: float = 0.0,
                 seed: int = 0, typo_rate: float = 0.0, correction_rate: float = 0.6, closed_world: bool = False,
                 name: str = "simulated", lists: int = 1) -> None:
        for label, v in (("error_rate", error_rate), ("dont_know_rate", dont_know_rate),
                         ("silence_rate", silence_rate), ("typo_rate", typo_rate), ("correction_rate", correction_rate)):
            if not 0.0 <= v <= 1.0:
                from bt_robot.errors import UserError

                raise UserError(f"simulated human: {label}={v} must be between 0 and 1")
        if delay[0] < 0 or delay[1] < delay[0]:
            from bt_robot.errors import UserError

            raise UserError(f"simulated human: delay={delay} must be (min, max) with 0 <= min <= max seconds")
        self.name = name
        self.truth, self.ontology = truth, ontology
        self.error_rate, self.dont_know_rate, self.silence_rate = error_rate, dont_know_rate, silence_rate
        self.delay, self.typo_rate, self.correction_rate = delay, typo_rate, correction_rate
        self.closed_world = closed_world
        if not isinstance(lists, int) or lists < 1:
            from bt_robot.errors import UserError

            raise UserError(f"simulated human: lists={lists!r} must be a whole number of at least 1")
        self.lists = lists  # at most this many tails named in one answer to an open question
        self.rng = random.Random(seed)
        self.log: list[SimAnswer] = []
        self._pending: tuple[float, SimAnswer] | None = None

    # ---- the protocol ---------------------------------------------------------------------------
    def ask(self, q: Question, now: float) -> None:
        """Decides the answer now; it arrives after the person's delay."""
        answer = self.answer_for(q)
        self.log.append(answer)
        wait = self.rng.uniform(*self.delay)
        self._pending = (now + wait, answer) if answer.text is not None else None

    def poll(self, now: float) -> str | None:
        """The answer once its delay has passed, else None."""
        if self._pending is None or now < self._pending[0]:
            return None
        text = self._pending[1].text
        self._pending = None
        return text

    def close(self) -> None:
        """Forgets the pending answer."""
        self._pending = None

    # ---- deciding what to say --------------------------------------------------------------------
    def answer_for(self, q: Question) -> SimAnswer:
        """What the person says to ``q`` (and meant), drawing on the seeded rates."""
        rng = self.rng
        if rng.random() < self.silence_rate:
            return SimAnswer(q.id, None, "silent", None, True)
        true_tails = self.truth.preferred_tails(q.head, q.relation)
        withheld = sorted(self.truth.withheld_tails(q.head, q.relation))  # the exams: never told
        said = [t for t in q.known if t in true_tails] if q.kind == "open" else []
        if said:  # "besides the kitchen, where else?": she names none of those
            true_tails = [t for t in true_tails if t not in said]
        knows = bool(true_tails) or (self.closed_world and q.kind != "open")  # a withheld tail: one she does not hold
        if not knows or rng.random() < self.dont_know_rate:
            return SimAnswer(q.id, rng.choice(NOTHING_ELSE if said and not true_tails else DONT_KNOW), "unknown",
                             None, True)
        wrong = rng.random() < self.error_rate
        if q.kind == "open":
            tail = self._wrong_tail(q, true_tails + withheld + list(q.known)) if wrong else self._pick(true_tails, q)
            if tail is None:
                return SimAnswer(q.id, rng.choice(DONT_KNOW), "unknown", None, True)
            form = rng.choice(OPEN)
            extra = self._more(true_tails, tail, q) if not wrong and self.lists > 1 else []
            if extra:  # "to drink and to pour": each named as she names one
                names = [ANSWER_FORM.get(q.relation, "{t}").replace("{t}", self._name(t)) for t in (tail, *extra)]
                return SimAnswer(q.id, form.replace("{bare}", "{ans}").replace("{ans}", join_and(names)), "entity",
                                 tail, True, tuple(extra))
            return SimAnswer(q.id, self._fill(form, q, tail), "entity", tail, not wrong)
        guess_true = q.tail in true_tails
        says_yes = guess_true != wrong
        if says_yes:
            return SimAnswer(q.id, self._fill(rng.choice(YES), q, q.tail), "yes", q.tail, not wrong)
        correction = None
        if rng.random() < self.correction_rate:
            correction = self._wrong_tail(q, true_tails + withheld + [t for t in (q.tail,) if t]) if wrong else self._pick([t for t in true_tails if t != q.tail], q)
        if correction is None:
            return SimAnswer(q.id, rng.choice(NO), "no", None, not wrong)
        return SimAnswer(q.id, self._fill(rng.choice(NO_WITH), q, correction), "no", correction, not wrong)

    def _more(self, tails: list[str], first: str | None, q: Question) -> list[str]:
        """The further true tails an answer lists after ``first``: 0 to ``lists - 1`` of the
        others, as many as the seeded draw gives."""
        rest = sorted(t for t in tails if t != first)
        if not rest:
            return []
        n = self.rng.randint(0, min(self.lists - 1, len(rest)))
        return self.rng.sample(rest, n)

    def _pick(self, tails: list[str], q: Question | None = None) -> str | None:
        """A true tail; this home's (the scene's) four times out of five when it has any."""
        if not tails:
            return None
        prim = [t for t in tails if q is not None and t in self.truth.primary.get((q.head, q.relation), ())]
        if prim and self.rng.random() < 0.8:
            return self.rng.choice(prim)
        return self.rng.choice(tails)

    def _wrong_tail(self, q: Question, avoid: list[str]) -> str | None:
        kind = self.ontology.relation(q.relation).range
        options = sorted(e.key for e in self.ontology.entities_of_kind(kind) if e.key not in avoid and e.key != q.head)
        return self.rng.choice(options) if options else None

    def _name(self, key: str) -> str:
        e = self.ontology.entities.get(key)
        names = [e.label, *e.aliases] if e else [self.ontology.label(key)]
        name = names[0] if self.rng.random() < 0.7 else self.rng.choice(names)
        if len(name) >= 6 and " " not in name and self.rng.random() < self.typo_rate:
            i = self.rng.randrange(1, len(name) - 1)
            name = name[:i] + name[i + 1:]
        return name

    def _fill(self, form: str, q: Question, tail: str | None) -> str:
        if "{ans}" not in form and "{bare}" not in form:
            return form
        name = self._name(tail) if tail else ""
        ans = ANSWER_FORM.get(q.relation, "{t}").replace("{t}", name)
        bare = BARE_FORM.get(q.relation, "{t}").replace("{t}", name)
        return form.replace("{ans}", ans).replace("{bare}", bare)
