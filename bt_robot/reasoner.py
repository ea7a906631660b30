"""Answering people's questions from experience (the KB's sightings) or general knowledge.

Specific questions ("where is the mug?", "where is mug_2?", "which mugs did you see in the
kitchen today?", "what is on the counter?") go to experience, the KB's SPARQL queries:
"I saw mug_2 on the kitchen countertop at 10:31 (2 hours ago)." General ones ("where are mugs
usually?", "what is a mug made of?"), and specific ones the robot has no experience of, go to
general knowledge: the facts the KB holds (told as known) and the embedding's predictions (told
as guesses). Each tail's score is the embedding's share of belief in it: a softmax of its scores
over the relation's range (tails; heads for "what is on the counter usually?"), known ones
included, so "kitchen (score 0.79), bedroom (0.10)" says how the model divides its belief, where
a per-triple sigmoid says 0.99 for nearly everything. A question it cannot parse gets a helpful
answer, never an exception.

``parse_question`` is pure and fast; :class:`Reasoner` needs a ``bt_robot.kb.KnowledgeBase``
(or anything with the same read methods) and a ``bt_robot.kge.ContinualLearner`` or None.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from datetime import datetime
from typing import Any

from bt_robot.errors import UserError
from bt_robot.kge.results import Prediction
from bt_robot.language.english import join_and as _and
from bt_robot.language.english import join_or as _join
from bt_robot.language.english import plural as _plural
from bt_robot.language.questions import (
    EXAMPLES,
    FORMS,
    GENERAL_MARKERS,
    QUESTION_WORDS,
    RELATION_OF,
    SEE_VERBS,
    SUBJECT_KINDS,
    Form,
    ParsedQuestion,
    parse_question,
)
from bt_robot.language.times import when_said as _when_said
from bt_robot.language.times import when_short as _when_short
from bt_robot.language.times import window as _window
from bt_robot.language.wording import examples as _examples
from bt_robot.language.wording import suggestions
from bt_robot.language.wording import topic as _topic
from bt_robot.ontology import Ontology, indefinite
from bt_robot.vocabulary import BeliefStatus

ROUTES = ("experience", "general", "help")
UNSURE = (BeliefStatus.DOUBTED, BeliefStatus.RETRACTED)
"""What people said that the robot is not sure of, or no longer believes."""


@dataclass(frozen=True)
class ReasonerAnswer:
    """An answer: its text, the route it took, the facts and predictions it rests on, the parsed question."""

    text: str
    route: str  # "experience" | "general" | "help"
    facts: list = field(default_factory=list)  # Sightings (experience) or known (h, r, t) triples (general)
    predictions: list = field(default_factory=list)  # the embedding's Predictions not known as facts
    question: ParsedQuestion | None = None


class Reasoner:
    """Answers questions; ``answer`` never raises (a bad question gets a helpful answer)."""

    def __init__(self, kb: Any, learner: Any, ontology: Ontology, now: Callable[[], datetime],
                 k: int = 5, min_score: float = 0.05) -> None:
        self.kb, self.learner, self.ontology, self.now = kb, learner, ontology, now
        self.k, self.min_score = k, min_score
        self._learn_names_from_kb()

    def _learn_names_from_kb(self) -> None:
        """Entities the run added (new classes people named) become askable by name."""
        keys: set[str] = set()
        try:
            keys |= {k for h, _, t in self.kb.general_facts() for k in (h, t)}
        except Exception:  # a fake or remote KB without facts
            pass
        try:
            keys |= {k for s in self.kb.instances() for k in (s.cls, s.location_cls, s.room_cls)}
        except Exception:
            pass
        for key in sorted(keys):
            if key not in self.ontology.entities and "." in key and key.rsplit(".", 1)[-1] in self.ontology.kinds:
                self.ontology.add_entity(key, key.rsplit(".", 1)[-1])

    # ---- the entry point ---------------------------------------------------------------------------
    def answer(self, text: str) -> ReasonerAnswer:
        """The answer to ``text``; never raises."""
        try:
            q = parse_question(text, self.ontology)
            if q is None:
                return self._help(text)
            if q.unknown_subject:
                self._learn_names_from_kb()  # the robot may have met it since this reasoner started
                if q.subject in self.ontology.entities:
                    q2 = parse_question(text, self.ontology)
                    if q2 is not None and not q2.unknown_subject:
                        return self.answer(text)
                return self._unknown_subject(q)
            return FORM_ROUTES.get(q.form, Reasoner._general)(self, q)
        except UserError as exc:
            return ReasonerAnswer(f"I could not answer that: {exc}", "help")
        except Exception as exc:  # never let a question crash the robot
            return ReasonerAnswer(f"Sorry, something went wrong while answering ({type(exc).__name__}: {exc}).", "help")

    # ---- the routes of the forms (FORM_ROUTES) ---------------------------------------------------------
    def _what_on(self, q: ParsedQuestion) -> ReasonerAnswer:
        """"what is on the counter?": what the robot saw there, else what is usually there."""
        ans = self._what_on_now(q) if q.specific else None
        return ans or self._what_on_usually(q)

    def _where(self, q: ParsedQuestion) -> ReasonerAnswer:
        """"where is the mug?": where the robot saw it, else what it knows and guesses."""
        if q.subject.endswith(".o") and q.specific:
            ans = self._where_seen(q)
            if ans is not None:
                return ans
        if q.instance is None:
            # "where is the fridge?": a piece of furniture the robot never saw as an object
            loc = next((k for k in q.alternatives if k.endswith(".l")), None)
            if loc is not None and not self._known_tails(q.subject, q.relation or "") \
                    and self._known_tails(loc, "LocInRoom"):
                return self._general(replace(q, subject=loc, relation="LocInRoom", specific=False, alternatives=()))
        return self._general(q, unseen=q.specific and q.subject.endswith(".o"))

    # ---- experience ----------------------------------------------------------------------------------
    @staticmethod
    def _read(read: Callable[..., Any], *args: Any) -> list:
        """What a KB read returns, as a list; [] when the KB refuses the name (a UserError)."""
        try:
            return list(read(*args))
        except UserError:
            return []

    def _place(self, s) -> str:
        room = self.ontology.label(s.room_cls)
        loc = self.ontology.label(s.location_cls)
        return f"{s.relation} the {room} {loc}"

    def _seen(self, s, now: datetime) -> str:
        return f"{s.instance} {self._place(s)} {_when_said(s.time, now)}"

    def _of_class(self, sightings: list, cls: str) -> list:
        """The sightings of instances the robot takes for ``cls`` (the KB's label fusion,
        :meth:`~bt_robot.kb.KnowledgeBase.instance_classes`: one misdetection does not make the
        bread a laptop)."""
        try:
            taken_for = self.kb.instance_classes()
        except UserError:
            return []
        return [s for s in sightings if taken_for.get(s.instance) == cls]

    def _where_seen(self, q: ParsedQuestion) -> ReasonerAnswer | None:
        now = self.now()
        if q.instance:
            sightings = self._read(self.kb.last_seen, q.instance)
        else:  # every instance taken for that class, each where it was last seen
            sightings = self._of_class(self._read(self.kb.instances), q.subject)
        if not sightings:
            return None
        shown = sightings[:3]
        text = "I saw " + _and([self._seen(s, now) for s in shown])
        if q.asked_tail:
            there = any(q.asked_tail in (s.room_cls, s.location_cls) for s in sightings)
            text = ("Yes: " if there else "Not when I last saw it: ") + text
        if q.guessed_from:
            text = f"(I took \"{q.guessed_from}\" to mean the {self.ontology.label(q.subject)}.) " + text
        if len(sightings) > len(shown):
            text += f", and {len(sightings) - len(shown)} more {_plural(self.ontology.label(q.subject))}"
        # what people told it that its own eyes contradict ("I was told ..., but I saw ...")
        seen_places = {p for s in sightings for p in (s.room_cls, s.location_cls)}
        told = [r for r in self._told(q.subject, ("ObjInRoom", "ObjOnLoc", "ObjInLoc"), (BeliefStatus.HELD, BeliefStatus.DOUBTED))
                if r.tail not in seen_places]
        if told:
            said = _and([self._phrase(r.relation, q.subject, [self.ontology.label(r.tail)]) + self._by(r)
                         for r in told[:2]])
            text = f"I was told that {said}, but " + text[0].lower() + text[1:]
        return ReasonerAnswer(text + ".", "experience", facts=sightings, question=q)

    def _what_on_now(self, q: ParsedQuestion) -> ReasonerAnswer | None:
        now = self.now()
        read = self.kb.in_room_now if q.subject.endswith(".r") else self.kb.on_now
        sightings = self._read(read, q.instance or q.subject)
        if not sightings:
            return None
        prep = "in" if q.relation in ("ObjInLoc", "ObjInRoom") else "on"
        place = q.instance or f"the {self.ontology.label(q.subject)}"
        items = [f"{s.instance} ({_when_short(s.time, now)})" for s in sightings[:6]]
        more = f" and {len(sightings) - 6} more" if len(sightings) > 6 else ""
        text = f"{prep.capitalize()} {place} I last saw {_and(items)}{more}."
        return ReasonerAnswer(text, "experience", facts=sightings, question=q)

    def _seen_in(self, q: ParsedQuestion) -> ReasonerAnswer:
        now = self.now()
        start, end = _window(q.when, now)
        read = self.kb.seen_in_room if q.subject.endswith(".r") else self.kb.seen_on
        sightings = self._read(read, q.subject, start, end)
        if q.filter_cls:
            sightings = self._of_class(sightings, q.filter_cls)
        latest: dict[str, Any] = {}
        for s in sightings:  # newest first: keep each instance's latest
            latest.setdefault(s.instance, s)
        place = f"the {self.ontology.label(q.subject)}"
        prep = "on" if q.relation == "ObjOnLoc" else "in"
        when = f" {q.when}" if q.when else ""
        what = _plural(self.ontology.label(q.filter_cls)) if q.filter_cls else "anything"
        if not latest:
            thing = f"any {self.ontology.label(q.filter_cls)}" if q.filter_cls else "anything"
            return ReasonerAnswer(f"I have not seen {thing} {prep} {place}{when}.", "experience", facts=[], question=q)
        items = [f"{s.instance} ({_when_short(s.time, now)})" for s in list(latest.values())[:6]]
        more = f" and {len(latest) - 6} more" if len(latest) > 6 else ""
        n = len(latest)
        count = f"{n} {what if q.filter_cls else ('thing' if n == 1 else 'things')}" if q.filter_cls or n > 1 else ""
        if q.filter_cls and n == 1:
            count = f"1 {self.ontology.label(q.filter_cls)}"
        head = f"{prep.capitalize()} {place}{when} I saw " + (f"{count}: " if count else "")
        return ReasonerAnswer(head + _and(items) + more + ".", "experience", facts=list(latest.values()), question=q)

    def _seen_all(self, q: ParsedQuestion) -> ReasonerAnswer:
        """Every instance seen (of a class, in a time window), each at its latest sighting."""
        now = self.now()
        start, end = _window(q.when, now)
        try:
            current = list(self.kb.instances())
            if q.when is None:
                seen = current
            else:  # every sighting in the window, room by room (an instance seen since counts too)
                seen = []
                for room in sorted({s.room_cls for s in current}):
                    seen += self.kb.seen_in_room(room, start, end)
                seen.sort(key=lambda s: s.time, reverse=True)
        except UserError:
            seen = []
        if q.filter_cls is not None:
            seen = self._of_class(seen, q.filter_cls)
        by_instance: dict[str, Any] = {}
        for s in seen:
            if (start is None or s.time >= start) and (end is None or s.time < end):
                by_instance.setdefault(s.instance, s)
        latest = list(by_instance.values())
        when = f" {q.when}" if q.when else ""
        label = self.ontology.label(q.filter_cls) if q.filter_cls else None
        if not latest:
            thing = f"any {_plural(label)}" if label else "anything"
            said = f"I did not see {thing}{when}." if q.when else f"I have not seen {thing}."
            return ReasonerAnswer(said, "experience", facts=[], question=q)
        n = len(latest)
        what = (label if n == 1 else _plural(label)) if label else ("thing" if n == 1 else "things")
        items = [f"{s.instance} ({self._place(s)}, {_when_short(s.time, now)})" for s in latest[:6]]
        more = f" and {n - 6} more" if n > 6 else ""
        lead = f"{q.when.capitalize()} I saw" if q.when else "I have seen"
        return ReasonerAnswer(f"{lead} {n} {what}: {_and(items)}{more}.", "experience", facts=latest, question=q)

    # ---- what people said that the robot doubts -------------------------------------------------------
    def _told(self, head: str, relations: tuple[str, ...], statuses: tuple[str, ...]) -> list:
        """Belief rows (bt_robot.kb.records.BeliefRow) of what people said about ``head`` through
        ``relations`` whose status is one of ``statuses``; [] when the KB keeps no beliefs."""
        try:
            rows = self.kb.beliefs()
        except Exception:  # a fake or a KB without a belief graph
            return []
        return [r for r in rows if r.head == head and r.relation in relations and r.status in statuses]

    def _by(self, row) -> str:
        return f" (by {_and(list(row.people))})" if row.people else ""

    def _unsure(self, head: str, relation: str) -> str:
        """"I was told ..., but I am not sure yet (belief 0.62)." for each doubted answer."""
        out = []
        for r in self._told(head, (relation,), UNSURE):
            said = self._phrase(relation, head, [self.ontology.label(r.tail)])
            why = "I no longer believe it" if r.status == BeliefStatus.RETRACTED else "I am not sure yet"
            out.append(f"I was told that {said}{self._by(r)}, but {why} (belief {r.belief:.2f}).")
        return " ".join(out)

    # ---- general knowledge ---------------------------------------------------------------------------
    def _known_tails(self, head: str, relation: str) -> set[str]:
        return set(self._read(self.kb.known_tails, head, relation))

    def _predict(self, anchor: str, relation: str, known: set[tuple[str, str, str]], side: str = "tail") -> list:
        """The embedding's best candidates, each scored by its share of the model's belief (see
        :meth:`_belief`), best first; ``known`` marks the known ones."""
        belief = self._belief(anchor, relation, side)
        ranked = sorted(belief, key=lambda e: -belief[e])[: self.k + len(known)]
        return [Prediction(e, belief[e], ((anchor, relation, e) if side == "tail" else (e, relation, anchor)) in known)
                for e in ranked]

    def _belief(self, anchor: str, relation: str, side: str = "tail") -> dict[str, float]:
        """The model's share of belief in each candidate of (anchor, relation): a softmax over the
        relation's range (or domain, ``side="head"``); {} when it cannot say."""
        lr = self.learner
        if lr is None or anchor not in set(lr.entities) or relation not in set(lr.relations):
            return {}
        fn = lr.tail_probabilities if side == "tail" else lr.head_probabilities
        try:
            return dict(fn(anchor, relation))
        except UserError:
            return {}

    def _phrase(self, relation: str, head: str, tails: list[str]) -> str:
        rel = self.ontology.relation(relation)
        h = self.ontology.label(head)
        if rel.general_template.startswith("{head}") and rel.domain.name in ("Object", "Location"):
            h = indefinite(h)
        if '"{tail}"' in rel.general_template and len(tails) > 1:
            return "; ".join(rel.general_phrase(h, t) for t in tails)
        return rel.general_phrase(h, _join(tails))

    def _yes_no_general(self, q: ParsedQuestion) -> ReasonerAnswer:
        """'is the mug in the kitchen?' with no sighting: what is known, else the embedding's score."""
        head, rel, tail = q.subject, q.asked_relation or "ObjInRoom", q.asked_tail or ""
        label = self.ontology.label
        seen = f"I have not seen {q.instance or indefinite(label(head))}, but " if q.specific else ""
        statement = self._phrase(rel, head, [label(tail)])
        if tail in self._known_tails(head, rel):
            return ReasonerAnswer(f"{seen}I know that {statement}.", "general", facts=[(head, rel, tail)], question=q)
        doubted = [r for r in self._told(head, (rel,), UNSURE) if r.tail == tail]
        if doubted:
            r = doubted[0]
            why = "I no longer believe it" if r.status == BeliefStatus.RETRACTED else "I am not sure yet"
            return ReasonerAnswer(f"{seen}I was told that {statement}{self._by(r)}, but {why} (belief {r.belief:.2f}).",
                                  "general", question=q)
        belief = self._belief(head, rel) if tail in set(getattr(self.learner, "entities", ())) else {}
        if tail not in belief:
            return ReasonerAnswer(f"{seen}I do not know whether {statement}.".replace("but I do not", "and I do not"),
                                  "general", question=q)
        share, best = belief[tail], max(belief, key=lambda e: belief[e])
        # yes when the model believes in it about as much as in its best answer (a relation may have
        # several true tails: a laptop is in the bedroom and in the living room)
        verdict = "probably yes" if share >= 0.5 * belief[best] else "probably not"
        than = "" if best == tail else f"; {self.ontology.label(best)} has {belief[best]:.2f}"
        preds = [Prediction(tail, share, False)]
        return ReasonerAnswer(f"{seen}nobody has told me whether {statement}; my guess (from the embedding, not "
                              f"confirmed): {verdict} (score {share:.2f}{than}).", "general", predictions=preds,
                              question=q)

    def _general(self, q: ParsedQuestion, unseen: bool = False) -> ReasonerAnswer:
        """What the robot knows and guesses of (subject, relation); ``unseen``: first say the
        robot has not seen the object asked about."""
        if q.asked_tail:
            return self._yes_no_general(q)
        if q.relation is None:
            return self._help_about(q)
        head, rel = q.subject, q.relation
        known = self._known_tails(head, rel)
        preds = self._predict(head, rel, {(head, rel, t) for t in known})
        score = {p.entity: p.score for p in preds}
        known_sorted = sorted(known, key=lambda t: (-score.get(t, -1.0), t))
        guesses = [p for p in preds if not p.known and p.entity not in known and p.entity != head
                   and p.score >= self.min_score][:3]
        label = self.ontology.label
        parts: list[str] = []
        if unseen:
            parts.append(f"I have not seen {q.instance or indefinite(label(head))}.")
        if known_sorted:
            tails = [label(t) + (f" (score {score[t]:.2f})" if t in score else "") for t in known_sorted[:5]]
            parts.append("I know: " + self._phrase(rel, head, tails) + ".")
        if guesses:
            tails = [f"{label(p.entity)} ({p.score:.2f})" for p in guesses]
            lead = "My guess" if not known_sorted else "I would also guess"
            parts.append(f"{lead} (from the embedding, not confirmed): " + self._phrase(rel, head, tails) + ".")
        unsure = self._unsure(head, rel)
        if unsure:
            parts.append(unsure)
        if not known_sorted and not guesses and not unsure:
            parts.append(f"I know nothing yet about {_topic(q.form, label(head))}"
                         + ("; I have no trained model to guess from." if self.learner is None else "."))
        if q.guessed_from:
            parts.insert(0, f"(I took \"{q.guessed_from}\" to mean the {label(head)}.)")
        return ReasonerAnswer(" ".join(parts), "general", facts=[(head, rel, t) for t in known_sorted],
                              predictions=guesses, question=q)

    def _what_on_usually(self, q: ParsedQuestion) -> ReasonerAnswer:
        place, rel = q.subject, q.relation or "ObjOnLoc"
        label = self.ontology.label
        heads = sorted({h for h, r, t in self._read(self.kb.general_facts) if r == rel and t == place})
        preds = self._predict(place, rel, {(h, rel, place) for h in heads}, side="head")
        guesses = [p for p in preds if not p.known and p.entity not in heads and p.score >= self.min_score][:3]
        prep = "in" if rel in ("ObjInLoc", "ObjInRoom") else "on"
        parts = []
        if q.specific:
            parts.append(f"I have not seen anything {prep} the {label(place)}.")
        if heads:
            shown = [_plural(label(h)) for h in heads[:8]]
            parts.append(f"I know these are usually {prep} the {label(place)}: {', '.join(shown)}"
                         + (f" and {len(heads) - 8} more" if len(heads) > 8 else "") + ".")
        if guesses:
            parts.append("My guess (from the embedding, not confirmed): "
                         + _join([f"{_plural(label(p.entity))} ({p.score:.2f})" for p in guesses])
                         + f" {'also ' if heads else ''}go {prep} the {label(place)}.")
        if not heads and not guesses:
            parts.append(f"I know nothing yet about what goes {prep} the {label(place)}.")
        return ReasonerAnswer(" ".join(parts), "general", facts=[(h, rel, place) for h in heads],
                              predictions=guesses, question=q)

    # ---- help ----------------------------------------------------------------------------------------
    def _unknown_subject(self, q: ParsedQuestion) -> ReasonerAnswer:
        label = self.ontology.label(q.subject)
        near = suggestions(label, self.ontology, SUBJECT_KINDS.get(q.form, ""))
        hint = f" Did you mean {_join(near)}?" if near else ""
        return ReasonerAnswer(f"I do not know what {indefinite(label)} is: I have never seen one and nobody has told me "
                              f"about {_plural(label)}.{hint}", "general", question=q)

    def _help_about(self, q: ParsedQuestion) -> ReasonerAnswer:
        kind = self.ontology.kind_of(q.subject).label
        return ReasonerAnswer(f"I cannot answer that kind of question about {indefinite(kind)} "
                              f"(\"{self.ontology.label(q.subject)}\"). " + _examples(), "help", question=q)

    def _help(self, text: str) -> ReasonerAnswer:
        if not text.strip():
            return ReasonerAnswer("Ask me something. " + _examples(), "help")
        return ReasonerAnswer(f"I did not understand \"{text.strip()}\". " + _examples(), "help")


FORM_ROUTES: dict[str, Callable[[Reasoner, ParsedQuestion], ReasonerAnswer]] = {
    Form.SEEN_IN: Reasoner._seen_in,
    Form.SEEN: Reasoner._seen_all,
    Form.WHAT_ON: Reasoner._what_on,
    Form.WHERE: Reasoner._where,
}
"""How each question form is answered; a form not here is answered from general knowledge
(:meth:`Reasoner._general`). A new form: its words in :mod:`bt_robot.language.questions` and,
when general knowledge does not answer it, one method registered here."""

__all__ = ["EXAMPLES", "FORM_ROUTES", "FORMS", "Form", "GENERAL_MARKERS", "QUESTION_WORDS", "RELATION_OF", "ROUTES", "SEE_VERBS",
           "SUBJECT_KINDS", "ParsedQuestion", "Reasoner", "ReasonerAnswer", "parse_question"]
