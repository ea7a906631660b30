"""Phases A, B and C of the method (Bartoli et al.), as plain functions over a RobotContext.

A: a detected object is recorded as experience, its class looked up (a new class becomes a new
entity: the embedding grows), a relation chosen, and its tail guessed by ANALOGY within the
relation's range (or taken from experience where the sighting itself says it).
B: the guess becomes a yes/no question. C: the answer is understood and the confirmed or
corrected fact stored, with its provenance, in one atomic write together with the answer.
The behaviours in :mod:`bt_robot.tree.interaction` call these; they hold no state of their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from bt_robot.ontology import Relation, indefinite
from bt_robot.tree.context import Guess, RobotContext
from bt_robot.tree.estimates import EXPERIENCE_RELATIONS, candidates, embedding_group, experience_first_tail, unlikely
from bt_robot.tree.resemble import like_for
from bt_robot.tree.worth import worth_asking
from bt_robot.vocabulary import CORRECTION_ID_PREFIX, Group, Outcome, QuestionKind, Source

if TYPE_CHECKING:
    from bt_robot.tree.rules import Option as _Option
    from bt_robot.world.api import Detection

def detection_id(ctx: RobotContext, det: Detection) -> str:
    """A detection's id: the instance (or label) and the simulated second it was seen."""
    return f"{det.instance or det.label}@{ctx.world.clock.elapsed:.1f}"


def ensure_entity(ctx: RobotContext, key: str, det: Detection | None = None) -> bool:
    """Makes ``key`` known to the ontology and the embedding (``det``: its sighting, from which a new
    class may start near the classes it resembles: bt_robot.tree.resemble). True when it was new."""
    kind = ctx.ontology.kind_of(key)
    new = key not in ctx.ontology.entities
    if new:
        ctx.ontology.add_entity(key, kind)
    if key not in set(ctx.learner.entities):
        ctx.learner.add_entities([key], like=like_for(ctx, key, det))
        return True
    return new


def observe(ctx: RobotContext, det: Detection, session: int, det_id: str) -> str | None:
    """Records the sighting as experience (SOSA-style observation with provenance)."""
    from bt_robot.kb import Observation

    if det.instance is None or det.location is None or det.room is None:
        return None
    spec = ctx.world.spec
    loc, room = spec.location(det.location), spec.room(det.room)
    obs = Observation(
        instance=det.instance, cls=det.label, location=det.location, location_cls=loc.cls,
        room=det.room, room_cls=room.cls, relation=det.relation or "on", time=ctx.world.clock.now,
        position=(float(det.position[0]), float(det.position[1]), float(det.position[2])), sensor="head_camera",
        confidence=float(det.confidence), session=session, detection_id=det_id,
    )
    return ctx.kb.record_observation(obs)


def open_tails(ctx: RobotContext, head: str, relation: Relation, known: set[str] | None = None) -> list[str]:
    """Range candidates not already known true nor rejected by a person nor left undecided by
    one ("I don't know" to that guess) (``known``: the KB's
    known tails of (head, relation), when the caller has them already)."""
    if known is None:
        known = ctx.kb.known_tails(head, relation.name)
    beliefs = ctx.beliefs
    return [c for c in candidates(ctx, relation) if c not in known and (head, relation.name, c) not in ctx.rejected
            and (head, relation.name, c) not in ctx.undecided
            and (beliefs is None or not beliefs.claimed((head, relation.name, c)))]


def closed(ctx: RobotContext, head: str, relation: str) -> bool:
    """Whether (head, relation) is closed: nobody could answer it, or a person said what the
    robot knows is the answer (the dialogue memory's ``unanswerable`` and ``complete``)."""
    return (head, relation) in ctx.unanswerable or (head, relation) in ctx.complete


def answer_held(ctx: RobotContext, head: str, relation: str, tail: str, known: set[str] | None = None) -> bool:
    """Whether the robot holds the answer to the yes/no guess (head, relation, tail): the triple
    is a fact it holds (prior, told, pooled, or held by the belief model), or (head, relation) is
    :func:`closed`. Such a guess is never asked. ``known``: (head, relation)'s known tails where the
    caller has just read them from the KB (else they are read here)."""
    beliefs = ctx.beliefs
    if known is None:
        known = ctx.kb.known_tails(head, relation)
    return closed(ctx, head, relation) or tail in known or (
        beliefs is not None and (head, relation, tail) in beliefs.held)


def choose_relation(ctx: RobotContext, head: str, det: Detection | None = None) -> _Option | None:
    """A relation whose domain fits ``head``'s kind and that still has something to ask, with its
    open tails and its known tails (each relation's known tails read once), and how to ask it
    when the rule says (:class:`~bt_robot.tree.rules.Option`); None when nothing is left.
    ``det``: the sighting, whose own evidence a rule may weigh.

    The relation rule (``[run] relation_rule``, one of :data:`bt_robot.tree.rules.RELATION_RULES`)
    chooses among the options. With every rule, a (class, relation) a person answered "I don't
    know" about, or whose correction named a tail the robot already knew (complete), is not asked
    again.
    """
    from bt_robot.tree.rules import RELATION_RULES, Option

    kind = ctx.ontology.kind_of(head)
    options: list[Option] = []
    relations = [r for r in ctx.ontology.relations_with_domain(kind) if not closed(ctx, head, r.name)]
    knowns = ctx.kb.known_tails_of(head, [r.name for r in relations])  # one read
    for r in relations:
        known = knowns[r.name]
        tails = open_tails(ctx, head, r, known)
        if tails:
            options.append(Option(r, known, tails))
    if not options:
        return None
    return RELATION_RULES[ctx.config.relation_rule](ctx, head, det, options)


def _count_supply(ctx: RobotContext, head: str, relation: str, known: set[str]) -> bool | None:
    """With a simulated person (who has a ``truth``), count whether this question could be
    confirmed at all: ``guesses_answerable`` (the person knows some tail of (head, relation)) and
    ``guesses_nothing_left`` (every tail the person knows, the robot knew already: the only
    answer left is no). Returns whether it had something to find (a tail the person knows and the
    robot did not); None without a truth. A measurement of the run, never used to choose."""
    truth = getattr(ctx.human, "truth", None)  # only a simulated person has one
    if truth is None:
        return None
    true = truth.tails(head, relation)
    if true:
        ctx.count("guesses_answerable")
        if true <= known:
            ctx.count("guesses_nothing_left")
    return bool(true - known)


def guess(ctx: RobotContext, det: Detection, det_id: str) -> Guess | None:
    """Phase A for one detection: what to ask about it (None: nothing left to ask)."""
    head = det.label
    ensure_entity(ctx, head, det)
    if ctx.beliefs is not None:  # a doubted answer about this class: check it first
        pending = [p for p in ctx.beliefs.pending(head) if not answer_held(ctx, *p)]
        if pending:
            h, r, t = pending[0]
            return Guess(h, r, t, float(ctx.beliefs.belief(pending[0]) or 0.5), Group.VERIFY, det_id, det.instance,
                         None)
    chosen = choose_relation(ctx, head, det)
    if chosen is None:
        return None
    rel, tails, known, ask = chosen.relation, chosen.tails, chosen.known, chosen.ask
    if ask is not None and not worth_asking(ctx, ask.value):  # not worth a question: look further
        ctx.count("not_worth_asking")
        return None
    ctx.memory.asking(head, rel.name)
    findable = _count_supply(ctx, head, rel.name, known)
    exp = experience_first_tail(ctx, det, rel.name, tails)
    if exp is not None and not answer_held(ctx, head, rel.name, exp, known):
        ensure_entity(ctx, exp)
        return Guess(head, rel.name, exp, float(det.confidence), _asked_as(ask, Group.EXPERIENCE), det_id,
                     det.instance, findable, ask)
    # the best open tail by the model's share of belief over the relation's range (known tails
    # included), which is also its score
    probs = ctx.learner.tail_probabilities(head, rel.name, candidates=candidates(ctx, rel))
    open_ = [t for t in tails if t in probs]
    if not open_:
        return None
    best = max(open_, key=probs.__getitem__)
    if answer_held(ctx, head, rel.name, best, known):  # open_tails leaves none such; kept as the rule's guard
        return None
    source = embedding_group(ctx)
    return Guess(head, rel.name, best, float(probs[best]), _asked_as(ask, source), det_id, det.instance, findable,
                 ask)


def _asked_as(ask, group: Group) -> Group:
    """A guess's source: its group, or ``open`` when the open question is asked at once (the
    guess is not asked, so nobody judges it)."""
    return Group.OPEN if ask is not None and ask.form is QuestionKind.OPEN else group


@dataclass(frozen=True)
class Stored:
    """What phase C stored (``fact`` None: nothing) and the sentence said back."""

    outcome: Outcome
    fact: tuple[str, str, str] | None
    statement: str | None
    new: bool  # False when the fact was already known (nothing stored twice)
    doubted: bool = False  # the answer's fact is kept as an answer the robot doubts, not as a fact
    belief: float | None = None  # the robot's belief in the answer's fact
    retracted: tuple[tuple[str, str, str], ...] = ()  # held facts this answer's evidence retracted
    more_new: tuple[tuple[str, str, str], ...] = ()  # the further facts a list answer stored, new ones


SAYS_OF_GUESS = {Outcome.CONFIRMED: True, Outcome.REJECTED: False, Outcome.CORRECTED: False}
"""What an answer to a yes/no question says of its guess, by the answer's outcome (the others
say nothing of it)."""


def answer_claims(question, outcome: Outcome, fact: tuple[str, str, str] | None) -> list[tuple[str, bool]]:
    """What an answer says of (head, relation, tail): a yes or no to a yes/no question's guess,
    and the tail it named ("no, the bedroom": the guess does not hold, the bedroom does)."""
    out: list[tuple[str, bool]] = []
    holds = SAYS_OF_GUESS.get(Outcome(outcome))
    if question.kind is QuestionKind.YES_NO and question.tail is not None and holds is not None:
        out.append((question.tail, holds))
    if fact is not None and (fact[2], True) not in out:
        out.append((fact[2], True))
    return out


def said_known(ctx: RobotContext, head: str, relation: str) -> tuple[tuple[str, ...], int]:
    """The known tails of (head, relation) an open question names, and how many more it knows
    and does not name: every one, unless there are more than ``[run] besides_at_most``; then
    that many, this home's first (what its people said of it), then the embedding's likeliest
    (the ones a person is likeliest to name), ties by key. A person is told only those named."""
    known = ctx.kb.known_tails(head, relation)
    cap = int(ctx.config.besides_at_most)
    if not cap or len(known) <= cap:
        return tuple(known), 0
    from bt_robot.kb.records import HUMAN_SOURCES

    home = ctx.kb.known_tails(head, relation, sources=HUMAN_SOURCES) & known
    rest = sorted(known - home)
    score: dict[str, float] = {}
    entities = set(ctx.learner.entities)
    if rest and head in entities:
        cands = [t for t in rest if t in entities]
        if cands:
            score = dict(ctx.learner.tail_probabilities(head, relation, candidates=cands))
    order = sorted(home) + sorted(rest, key=lambda t: (-score.get(t, -1.0), t))
    return tuple(order[:cap]), len(known) - cap


def seen_tails(ctx: RobotContext, head: str, relation: str) -> set[str]:
    """The tails of a spatial relation that the robot's own sightings of ``head``'s instances
    show now (rooms for ObjInRoom, furniture for ObjOnLoc / ObjInLoc)."""
    from bt_robot.errors import UserError

    try:
        sightings = ctx.kb.last_seen(head)
    except UserError:
        return set()
    if relation == "ObjInRoom":
        return {s.room_cls for s in sightings}
    want = {"ObjOnLoc": "on", "ObjInLoc": "in"}.get(relation)
    return {s.location_cls for s in sightings if s.relation == want} if want else set()


def store_answer(ctx: RobotContext, question, answer_text: str | None, outcome: Outcome,
                 fact: tuple[str, str, str] | None, asked_at, guess_: Guess | None, hedged: bool = False,
                 follow_up: bool = False, more: tuple[str, ...] = ()) -> Stored:
    """Phase C's write: the answer, what it says, and the fact it produced if the robot believes
    it, in ONE atomic KB write (with any held fact its evidence retracts and the belief graph's
    changed rows, bt_robot.tree.believing).

    Only after the write returned is the fact reported (said back, counted, published).
    ``follow_up``: the answer is to an "Anything else?" (``guess_`` None: it says nothing of the
    guess). ``more``: the further tails of (head, relation) an answer listing several named ("to
    drink and to pour"): each a claim, each believed one a fact of its own with the answer's
    provenance, in the same write; the dialogue memory reads the answer by ``fact``, its first.
    """
    from bt_robot.belief import Claim, hedge_weight
    from bt_robot.kb import QA, Fact
    from bt_robot.tree.dialogue import Answer

    outcome = Outcome(outcome)
    # whether a correction names a tail the robot already held (read before the write)
    # (and whether a follow-up's named tail was held: a follow-up counts as new only when not)
    held = ctx.kb.known_tails(fact[0], fact[1]) if fact is not None else set()  # read once, before the write
    known = (outcome is Outcome.CORRECTED or follow_up) and fact is not None and fact[2] in held
    now = ctx.world.clock.now
    session = ctx.kb.current_session
    person = ctx.human.name
    pairs = answer_claims(question, outcome, fact) if question.head and question.relation else []
    more = tuple(t for t in more if fact is not None and t != fact[2])
    pairs += [(t, True) for t in more if (t, True) not in pairs]
    asked_group = guess_.source if guess_ is not None and question.kind is QuestionKind.YES_NO else None
    judgement = None
    # a tail named to an open question asked at once has a group of its own (bt_robot.tree.worth)
    opened = Group.OPEN_FIRST if guess_ is not None and not follow_up and guess_.form is QuestionKind.OPEN \
        else Group.OPEN
    share = ctx.beliefs.config.plausible_share if ctx.beliefs is not None else 0.0
    if share and fact is not None and (asked_group is None or fact[2] != question.tail):
        # a named tail the embedding ranks far down is its own group, doubted more: a slip of the
        # tongue mostly names such a tail, a true answer mostly does not (bt_robot.tree.estimates)
        if fact[2] not in held and unlikely(ctx, fact[0], ctx.ontology.relation(fact[1]), fact[2], held, share):
            opened = Group.UNLIKELY
    named_group = opened if fact is not None and (asked_group is None or fact[2] != question.tail) else None
    if ctx.beliefs is not None and pairs:
        weight = hedge_weight(hedged, ctx.beliefs.config)
        claims = [Claim((question.head, question.relation, tail), person, holds,
                        (asked_group or Group.EMBEDDING) if tail == question.tail and asked_group else opened,
                        weight, question.id, hedged) for tail, holds in pairs]
        # a place it was seen at that the robot already holds does not contradict another one
        # named ("what else does the alarm clock go on, besides the side table?" where it saw one
        # on the side table): only the sightings the KB does not yet hold speak against a name
        judgement = ctx.beliefs.judge(claims, fact, lambda h, r: seen_tails(ctx, h, r) - (
            held if fact is not None and (h, r) == fact[:2] else ctx.kb.known_tails(h, r)))
        if judgement.contradiction is not None and named_group is opened:
            named_group = Group.CONTRADICTED
        elif named_group is opened and fact is not None and fact[1] in EXPERIENCE_RELATIONS \
                and fact[2] in seen_tails(ctx, fact[0], fact[1]):
            named_group = Group.EXPERIENCE
    # believed: held by this answer's evidence, or held already (an answer that names a held
    # person-given triple again affirms it; it is not doubted)
    believed = fact is not None and (judgement is None or judgement.hold == fact
                                     or (ctx.beliefs is not None and fact in ctx.beliefs.held))
    fact_rec = None
    if believed and fact is not None:
        fact_rec = Fact(fact[0], fact[1], fact[2], outcome.source, session=session, time=now, person=person,
                        question_id=question.id, detection_id=guess_.detection_id if guess_ else None,
                        confidence=round(judgement.belief, 4) if judgement and judgement.belief is not None else 1.0)
    more_recs, more_new = _more_facts(ctx, fact, more, judgement, question, outcome, session, now, person, guess_)
    kind = question.kind.recorded  # a check-back belongs to the open question
    # whether a tail of (head, relation) was known when an open question was asked (read before
    # the write: what the run's tally of open questions is kept by, bt_robot.tree.dialogue.Worth)
    had_known = kind is QuestionKind.OPEN and not follow_up and bool(question.head and question.relation) \
        and bool(ctx.kb.known_tails(question.head, question.relation))
    qa = QA(question_id=question.id, text=question.text, kind=kind, asked=asked_at, answer=answer_text,
            answered=now if answer_text is not None else None, person=person, outcome=outcome,
            session=session, head=question.head, relation=question.relation, tail=question.tail,
            claims=tuple(pairs), hedged=hedged, group=asked_group, named_group=named_group)
    retract = tuple(judgement.retract) if judgement else ()
    was_new = ctx.kb.record_answer(qa, fact_rec, retract=retract, beliefs=judgement.rows if judgement else (),
                                   reliabilities=judgement.reliabilities if judgement else (), more=more_recs)
    if retract:
        forget = getattr(ctx.learner, "forget", None)
        if forget is not None:
            forget(list(retract))
        ctx.count("retracted", len(retract))
        for t in retract:  # a retraction is the belief model's: ctx.beliefs is set
            belief = ctx.beliefs.belief(t) if ctx.beliefs is not None else None
            ctx.log(f"[s{session}] retracted ({', '.join(t)}): belief {belief:.2f} after {person}'s answer")
    ctx.memory.record(Answer(kind, outcome, question.head,
                             question.relation, person,
                             (guess_.head, guess_.relation, guess_.tail) if guess_ is not None else None, fact, known,
                             verify=guess_ is not None and guess_.source == Group.VERIFY, follow_up=follow_up,
                             group=asked_group, had_known=had_known,
                             stored_new=fact_rec is not None and bool(was_new)))
    new = bool(was_new) if fact_rec is not None else False
    statement = None
    doubted = fact is not None and not believed
    belief = judgement.belief if judgement else None
    if fact is not None:
        rel = ctx.ontology.relation(fact[1])
        said = rel.statement(ctx.ontology.label(fact[0]), ctx.ontology.label(fact[2]))
        if doubted:
            ctx.count("doubted")
            statement = "Thank you. I am not sure yet (" + said.removeprefix("OK: ").rstrip(".") + "); I will check."
            if judgement is not None and judgement.contradiction:
                statement += f" I saw it elsewhere ({judgement.contradiction})."
                ctx.count("contradictions")
        else:
            statement = said
            if not new:
                statement += " (I knew that already.)"
        for f in more_recs:  # a list answer: each further fact said back too
            statement += " " + rel.statement(ctx.ontology.label(f.head), ctx.ontology.label(f.tail))
    return Stored(outcome, fact if believed else None, statement, new, doubted, belief, retract, tuple(more_new))


def _more_facts(ctx: RobotContext, fact, more: tuple[str, ...], judgement, question, outcome: Outcome, session: int,
                now, person: str, guess_: Guess | None) -> tuple[list, list[tuple[str, str, str]]]:
    """The fact records of a list answer's further tails that the robot believes (with the belief
    model: those its evidence now holds; their rows join ``judgement.rows``), and those of them
    new to the robot (read before the write)."""
    from bt_robot.kb import Fact

    if fact is None or not more:
        return [], []
    recs, new = [], []
    rows = {r.triple: r for r in judgement.rows} if judgement is not None else {}
    for t in more:
        triple = (fact[0], fact[1], t)
        belief = None
        if ctx.beliefs is not None:
            j = ctx.beliefs.judge([], triple)  # its claim is in already: is it held now?
            for r in j.rows:
                rows[r.triple] = r
            if judgement is not None:
                judgement.retract += [x for x in j.retract if x not in judgement.retract]
            if not (j.hold == triple or triple in ctx.beliefs.held):
                ctx.count("doubted")
                continue
            belief = j.belief
        if t not in ctx.kb.known_tails(fact[0], fact[1]):
            new.append(triple)
        recs.append(Fact(*triple, outcome.source, session=session, time=now, person=person, question_id=question.id,
                         detection_id=guess_.detection_id if guess_ else None,
                         confidence=round(belief, 4) if belief is not None else 1.0))
    if judgement is not None:
        judgement.rows = list(rows.values())
    return recs, new


def apply_correction(ctx: RobotContext, text: str) -> str | None:
    """"No, I meant the bathroom" after the robot said back a stored fact: retract that fact and
    store the right one (one atomic write), recorded as a correction. None when ``text`` is not a
    correction of it. A right tail the robot does not know is not made an entity from a
    correction (nothing checks it back there): the fact is retracted, nothing stored instead."""
    from bt_robot.hri import parse_correction
    from bt_robot.hri.questions import new_id
    from bt_robot.kb import QA, Fact
    from bt_robot.tree.dialogue import Answer

    if ctx.last_stored is None:
        return None
    h, r, t = ctx.last_stored
    got = parse_correction(text, h, r, t, ctx.ontology)
    if got is None:
        return None
    right = got.entity if got.entity and got.entity != t and not got.new else None
    if right is not None:
        ensure_entity(ctx, right)
    now = ctx.world.clock.now
    session = ctx.kb.current_session
    rel = ctx.ontology.relation(r)
    said = rel.statement(ctx.ontology.label(h), ctx.ontology.label(t))
    qid = new_id(session, prefix=CORRECTION_ID_PREFIX)
    qa = QA(question_id=qid, text=said, kind=QuestionKind.CORRECTION, asked=now, answer=text, answered=now,
            person=ctx.human.name, outcome=Outcome.CORRECTED if right else Outcome.REJECTED, session=session,
            head=h, relation=r, tail=right or t)
    fact = Fact(h, r, right, Source.HUMAN_CORRECTED, session=session, time=now, person=ctx.human.name,
                question_id=qid, confidence=1.0) if right else None
    ctx.kb.correct_fact(qa, (h, r, t), fact)
    ctx.memory.record(Answer(QuestionKind.CORRECTION, Outcome(qa.outcome), h, r, ctx.human.name, (h, r, t),
                             (h, r, right) if right else None))
    if ctx.beliefs is not None:  # the person took it back: it is no longer held
        ctx.beliefs.held.discard((h, r, t))
        ctx.beliefs.retracted.add((h, r, t))
    ctx.last_stored = (h, r, right) if right else None
    ctx.count("corrections")
    reply = f"Sorry, I removed that ({said.removeprefix('OK: ')})"
    if right:
        reply += " " + rel.statement(ctx.ontology.label(h), ctx.ontology.label(right))
    elif got.new and got.entity:
        reply += f". I do not know {indefinite(ctx.ontology.label(got.entity))}, so I stored nothing in its place."
    ctx.log(f"[s{session}] correction {text!r}: retracted ({h}, {r}, {t})" + (f", stored=({h}, {r}, {right})" if right else ""))
    return reply
