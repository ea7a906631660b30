"""Belief in the tree: a real KB on disk (Oxigraph), scripted people who lie in known places."""

import itertools
import random
from datetime import datetime, timezone

import pytest

from bt_robot.config import RunConfig
from bt_robot.exam import Exam
from bt_robot.hri.household import Household
from bt_robot.kb import KnowledgeBase, Observation
from bt_robot.kge import ContinualLearner, KGEConfig
from bt_robot.ontology import default_ontology
from bt_robot.sessions import SessionManager
from bt_robot.tree import RobotContext, TrainingWorker, believing, build_tree, phases
from bt_robot.tree.believing import Beliefs
from bt_robot.tree.context import Guess

from .conftest import memory_state, tick
from .fakes import FakeWorld, mug_on_counter

_ns = itertools.count()
TRUE = {("mug.o", "ObjInRoom", "kitchen.r"), ("mug.o", "ObjOnLoc", "countertop.l"), ("mug.o", "HasMat", "ceramic.m"),
        ("mug.o", "ObjUsedTo", "pour.a"), ("mug.o", "ObjCanBe", "wash.a"), ("mug.o", "ObjhasState", "dirty.s")}


class KnownLiar:
    """Answers from ``TRUE``, but says yes to every false guess when ``liar`` (and, honest or not,
    names a true tail to an open question, or does not know)."""

    def __init__(self, name: str, liar: bool):
        self.name, self.liar = name, liar
        self.asked: list = []
        self._due = None

    def ask(self, q, now: float) -> None:
        self.asked.append(q)
        if q.kind == "yes_no":
            true = (q.head, q.relation, q.tail) in TRUE
            text = "yes" if true or self.liar else "no"
        else:
            tails = sorted(t for h, r, t in TRUE if (h, r) == (q.head, q.relation))
            text = tails[0].split(".")[0] if tails else "I don't know"
        self._due = (now + 1.0, text)

    def poll(self, now: float):
        if self._due and now >= self._due[0]:
            text, self._due = self._due[1], None
            return text
        return None

    def close(self) -> None:
        pass


@pytest.fixture
def robot(tmp_path, monkeypatch):
    monkeypatch.setattr(believing, "RECHECK_AFTER", 0)  # ask again at once (a test's patience)
    made = []

    def make(people, model="dawid_skene", live=None, belief=None):
        # yes/no guesses are what a liar lies to: the guess-first rule
        config = RunConfig(answer_timeout=10.0, facts_per_session=50, belief={"model": model, **(belief or {})},
                           relation_rule="least_known").validate()
        onto = default_ontology()
        kb = KnowledgeBase.open(tmp_path / f"kb{len(made)}", onto)
        kb.begin_session(1)
        learner = ContinualLearner(KGEConfig(dim=8, epochs=2, patience=1, strategy="finetune", seed=0))
        learner.add_relations(sorted(onto.relations))
        learner.add_entities(sorted(onto.entities))
        beliefs = Beliefs(config.belief_config(), config.belief_model)
        beliefs.load(kb)
        ctx = RobotContext(config=config, ontology=onto, world=FakeWorld([mug_on_counter()]), kb=kb, learner=learner,
                           human=Household(people), trainer=TrainingWorker(), log=lambda s: None,
                           namespace=f"/belief{next(_ns)}", rng=random.Random(0), beliefs=beliefs, live=live)
        ctx.sessions = SessionManager(ctx, tmp_path, Exam((), (), (), 0, 0), known_true=[], use_valid=False)
        tree, bb = build_tree(ctx)
        made.append(ctx)
        return ctx, tree

    yield make
    for ctx in made:
        ctx.trainer.cancel()
        ctx.kb.close()


def held(ctx) -> set:
    return set(ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"]))


def run_questions(ctx, tree, n: int) -> None:
    for _ in range(20000):
        tick(ctx, tree)
        if ctx.counters.get("questions", 0) >= n:
            return
    raise AssertionError(f"{n} questions not reached")


def test_a_liar_in_the_household_teaches_no_falsehood(robot):
    ctx, tree = robot([KnownLiar("liar", True), KnownLiar("honest", False)])
    run_questions(ctx, tree, 16)
    rows = {r.triple: r for r in ctx.kb.beliefs()}
    said_yes_falsely = {(q.head, q.relation, q.tail) for q in ctx.human.members[0].asked
                        if q.kind == "yes_no" and (q.head, q.relation, q.tail) not in TRUE}
    assert said_yes_falsely  # the liar did lie
    assert held(ctx) <= TRUE  # ... and nothing false is held
    assert held(ctx)  # while what is true is learnt
    for t in said_yes_falsely:
        assert rows[t].status in ("doubted", "disbelieved") and rows[t].belief < ctx.beliefs.config.accept
    people = {a.person for a in ctx.kb.answers()}
    assert people == {"liar", "honest"}  # who said what is recorded
    liar, honest = (ctx.beliefs.model.reliability(p) for p in ("liar", "honest"))
    assert liar.specificity < honest.specificity
    assert {p for p, *_ in ctx.kb.reliabilities()} == {"liar", "honest"}


def test_the_same_liar_is_believed_when_the_robot_trusts_every_answer(robot):
    ctx, tree = robot([KnownLiar("liar", True), KnownLiar("honest", False)], model="trust")
    run_questions(ctx, tree, 16)
    assert held(ctx) - TRUE  # the control: without belief, the liar's falsehoods are facts


def _mug_seen_on_the_counter(ctx) -> datetime:
    """Records a sighting of mug_1 on the kitchen counter; its time."""
    t = datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    ctx.kb.record_observation(Observation("mug_1", "mug.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r",
                                          "on", t, (1.0, 1.0, 0.9)))
    return t


def test_a_named_place_the_robot_saw_otherwise_is_a_contradiction(robot):
    ctx, tree = robot([KnownLiar("a", False)])
    t = _mug_seen_on_the_counter(ctx)
    from bt_robot.hri import make_open

    q = make_open("mug.o", "ObjInRoom", ctx.ontology)
    g = Guess("mug.o", "ObjInRoom", "livingroom.r", 0.1, "embedding", None, "mug_1")
    stored = phases.store_answer(ctx, q, "in the bathroom", "corrected", ("mug.o", "ObjInRoom", "bathroom.r"), t, g)
    assert stored.doubted and not stored.new and "kitchen" in stored.statement
    assert ("mug.o", "ObjInRoom", "bathroom.r") not in held(ctx)
    assert ctx.counters["contradictions"] == 1
    (qa,) = ctx.kb.answers()
    assert qa.named_group == "contradicted" and qa.claims == (("bathroom.r", True),)
    # the same answer naming the room it saw: believed at once
    q2 = make_open("mug.o", "ObjInRoom", ctx.ontology)
    stored = phases.store_answer(ctx, q2, "in the kitchen", "corrected", ("mug.o", "ObjInRoom", "kitchen.r"), t, g)
    assert stored.new and ("mug.o", "ObjInRoom", "kitchen.r") in held(ctx)


@pytest.mark.parametrize("contradicts", [None, ["ObjInRoom", "ObjOnLoc"]])
def test_a_sighting_on_other_furniture_contradicts_a_named_place_only_where_the_setting_says(robot, contradicts):
    # a class goes on several pieces of furniture: by default a mug seen on the counter is no
    # evidence against "it goes on the shelf" ([belief] contradicts names ObjInRoom alone)
    ctx, tree = robot([KnownLiar("a", False)], belief=None if contradicts is None else {"contradicts": contradicts})
    t = _mug_seen_on_the_counter(ctx)
    from bt_robot.hri import make_open

    g = Guess("mug.o", "ObjOnLoc", "diningtable.l", 0.1, "embedding", None, "mug_1")
    stored = phases.store_answer(ctx, make_open("mug.o", "ObjOnLoc", ctx.ontology), "on the shelf", "corrected",
                                 ("mug.o", "ObjOnLoc", "shelf.l"), t, g)
    (qa,) = ctx.kb.answers()
    if contradicts is None:
        assert ctx.counters.get("contradictions", 0) == 0 and "countertop" not in (stored.statement or "")
        assert qa.named_group in ("open", "unlikely")
    else:
        assert ctx.counters["contradictions"] == 1 and "countertop" in stored.statement and stored.doubted
        assert qa.named_group == "contradicted"
    # the place it saw the mug on is supported either way: held at once
    stored = phases.store_answer(ctx, make_open("mug.o", "ObjOnLoc", ctx.ontology), "on the counter", "corrected",
                                 ("mug.o", "ObjOnLoc", "countertop.l"), t, g)
    assert stored.new and ("mug.o", "ObjOnLoc", "countertop.l") in held(ctx)
    assert ctx.kb.answers()[-1].named_group == "experience"


def test_contradicts_names_relations_the_robot_sees():
    from bt_robot.belief import BeliefConfig
    from bt_robot.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="contradicts"):
        BeliefConfig(contradicts=("ObjUsedTo",)).check()


def test_a_place_it_was_seen_at_and_holds_does_not_contradict_another_one_named(robot):
    ctx, tree = robot([KnownLiar("a", False)])
    t = _mug_seen_on_the_counter(ctx)
    from bt_robot.hri import make_open

    g = Guess("mug.o", "ObjInRoom", "livingroom.r", 0.1, "embedding", None, "mug_1")
    stored = phases.store_answer(ctx, make_open("mug.o", "ObjInRoom", ctx.ontology), "in the kitchen", "corrected",
                                 ("mug.o", "ObjInRoom", "kitchen.r"), t, g)
    assert stored.new  # the room it saw: held
    # "where else?": the kitchen it saw is held, so the bathroom named is another room, not a contradiction
    q = make_open("mug.o", "ObjInRoom", ctx.ontology)
    stored = phases.store_answer(ctx, q, "in the bathroom", "corrected", ("mug.o", "ObjInRoom", "bathroom.r"), t, g)
    assert ctx.counters.get("contradictions", 0) == 0 and "kitchen" not in (stored.statement or "")
    assert ctx.kb.answers()[-1].named_group in ("open", "unlikely")  # not "contradicted"


def test_a_held_fact_is_retracted_when_others_deny_it_and_the_belief_survives_a_restart(robot, tmp_path):
    ctx, tree = robot([KnownLiar(n, False) for n in ("a", "b", "c", "d")])
    from bt_robot.hri import make_yes_no

    t = datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    fact = ("mug.o", "ObjInRoom", "bathroom.r")
    g = Guess(*fact, 0.9, "experience", None, "mug_1")
    ctx.human.choose(prefer=["a"])
    stored = phases.store_answer(ctx, make_yes_no(*fact, ctx.ontology), "yes", "confirmed", fact, t, g)
    assert stored.new and fact in held(ctx)
    retracted_at = []
    for who in ("b", "c", "d"):
        ctx.human.choose(prefer=[who])
        v = Guess(*fact, 0.5, "verify", None, "mug_1")
        stored = phases.store_answer(ctx, make_yes_no(*fact, ctx.ontology), "no", "rejected", None, t, v)
        retracted_at += [who] if fact in stored.retracted else []
    assert len(retracted_at) == 1 and fact not in held(ctx)  # retracted once, by one of the denials
    assert ctx.kb.query("ASK { GRAPH ?g { ?f a bt:RetractedFact ; bt:head ent:mug.o ; bt:tail ent:bathroom.r } }").boolean
    rows = {r.triple: r for r in ctx.kb.beliefs()}
    assert rows[fact].status == "retracted" and rows[fact].people == ("a", "b", "c", "d")
    again = Beliefs(ctx.config.belief_config())
    again.load(ctx.kb)  # a resumed run: the same claims, the same belief
    assert again.belief(fact) == pytest.approx(ctx.beliefs.belief(fact), abs=1e-9)
    assert fact in again.retracted and fact not in again.held


def test_the_live_graph_shows_doubted_answers_with_their_belief_and_who_said_them(robot):
    from bt_robot.live import LiveState

    live = LiveState()
    ctx, tree = robot([KnownLiar("liar", True), KnownLiar("honest", False)], live=live)
    drawn_doubted: dict = {}  # triple -> who said it, for each fact the page drew as doubted after some answer
    for n in range(1, 25):  # the page after every answer: a doubted answer may be settled by the next one
        run_questions(ctx, tree, n)
        rows = {r.triple: r for r in ctx.kb.beliefs()}
        for f in live.facts:
            if f.status == "doubted":  # drawn as doubted only while the robot doubts it, with its belief
                t = (f.head, f.relation, f.tail)
                assert rows[t].status == "doubted" and f.belief == pytest.approx(rows[t].belief, abs=0.01)
                assert f.belief < ctx.beliefs.config.accept and f.person in ("liar", "honest")
                drawn_doubted[t] = f.person
    assert any(person == "liar" and t not in TRUE for t, person in drawn_doubted.items()), drawn_doubted  # a lie
    facts = {(f.head, f.relation, f.tail): f for f in live.facts}
    rows = {r.triple: r for r in ctx.kb.beliefs()}
    held = [f for f in facts.values() if f.status == "held" and f.source != "prior"]
    assert held and all(f.belief is not None and f.belief >= ctx.beliefs.config.accept and f.person for f in held)
    gone = [t for t, r in rows.items() if r.status in ("disbelieved", "retracted") and t in facts]
    assert all(facts[t].status == "retracted" for t in gone)  # no longer drawn


def test_a_resumed_household_remembers_what_the_live_dialogue_did_doubted_answers_asked_again_included(robot):
    from bt_robot.tree.dialogue import DialogueMemory

    ctx, tree = robot([KnownLiar("liar", True), KnownLiar("honest", False)])
    run_questions(ctx, tree, 40)
    answers = ctx.kb.answers()
    assert any(qa.group == "verify" for qa in answers)  # doubted answers were asked again ...
    assert any(qa.outcome == "unknown" for qa in answers) and ctx.memory.rejected  # ... among the rest
    # a resume replays the answers through the rules the live dialogue followed: the same memory
    # (a re-asked doubted answer is not a new asking of its class and relation, live or replayed)
    assert memory_state(DialogueMemory.from_kb(ctx.kb, members=2)) == memory_state(ctx.memory)


def test_each_tail_of_a_list_answer_is_a_claim_the_belief_model_judges_and_a_resume_reads_back(robot):
    from bt_robot.hri import make_open

    ctx, tree = robot([KnownLiar("a", False), KnownLiar("b", False)])
    t = datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    g = Guess("mug.o", "ObjUsedTo", "stow.a", 0.1, "embedding", None, "mug_1")
    q = make_open("mug.o", "ObjUsedTo", ctx.ontology)
    listed = ("pour.a", "fill.a")
    for who in ("a", "b"):  # two people say the same list: each tail gets two claims
        ctx.human.choose(prefer=[who])
        stored = phases.store_answer(ctx, make_open("mug.o", "ObjUsedTo", ctx.ontology), "to pour and to fill",
                                     "corrected", ("mug.o", "ObjUsedTo", "pour.a"), t, g, more=("fill.a",))
    rows = {r.triple: r for r in ctx.kb.beliefs()}
    for tail in listed:
        row = rows[("mug.o", "ObjUsedTo", tail)]
        assert row.support == 2 and row.people == ("a", "b")
    assert stored.fact is not None or stored.doubted
    again = Beliefs(ctx.config.belief_config())
    again.load(ctx.kb)  # a resumed run: the same claims, the same beliefs for both tails
    for tail in listed:
        tr = ("mug.o", "ObjUsedTo", tail)
        assert again.belief(tr) == pytest.approx(ctx.beliefs.belief(tr), abs=1e-9)
        assert (tr in again.held) == (tr in ctx.beliefs.held)
    assert q.text == "What is a mug used for, then?"


@pytest.mark.parametrize("rehold", [True, False])
def test_a_retracted_fact_whose_belief_comes_back_is_held_again_only_with_rehold(robot, rehold):
    """Found in session 11: an error-free person's facts were retracted when a re-estimate of her
    specificity fell, and she then named them again and again, each answer a question lost, since
    a retraction was for the rest of the run. With ``rehold`` a new answer that brings the belief
    back to ``accept`` holds the fact again, as a new record; the old one stays retracted."""
    ctx, tree = robot([KnownLiar(n, False) for n in ("a", "b", "c", "d")])
    ctx.beliefs.model.config.rehold = rehold
    from bt_robot.hri import make_yes_no

    t = datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    fact = ("mug.o", "ObjInRoom", "bathroom.r")
    q = make_yes_no(*fact, ctx.ontology)
    ctx.human.choose(prefer=["a"])
    phases.store_answer(ctx, q, "yes", "confirmed", fact, t, Guess(*fact, 0.9, "experience", None, "mug_1"))
    for who in ("b", "c", "d"):
        ctx.human.choose(prefer=[who])
        phases.store_answer(ctx, make_yes_no(*fact, ctx.ontology), "no", "rejected", None, t,
                            Guess(*fact, 0.5, "verify", None, "mug_1"))
    assert fact in ctx.beliefs.retracted and fact not in held(ctx)
    news = []
    for who in ("a", "b", "c", "d", "a", "b", "c", "d"):  # they change their minds: eight yeses
        ctx.human.choose(prefer=[who])
        stored = phases.store_answer(ctx, make_yes_no(*fact, ctx.ontology), "yes", "confirmed", fact, t,
                                     Guess(*fact, 0.5, "verify", None, "mug_1"))
        news.append(stored.new)
    assert ctx.beliefs.belief(fact) >= ctx.beliefs.config.accept
    rows = {r.triple: r for r in ctx.kb.beliefs()}
    if not rehold:
        assert fact not in held(ctx) and rows[fact].status == "retracted"
        return
    assert fact in held(ctx) and fact in ctx.beliefs.held and fact not in ctx.beliefs.retracted
    assert rows[fact].status == "held"
    assert news.count(True) == 1 and news[-1] is False  # held again once, a fact the robot did not hold; then known
    # the same record, typed a fact again, its first question kept, the one that brought it back named
    assert not ctx.kb.query("ASK { GRAPH ?g { ?f a bt:RetractedFact } }").boolean
    assert ctx.kb.query("ASK { GRAPH ?g { ?f a bt:Fact ; bt:head ent:mug.o ; bt:tail ent:bathroom.r ; "
                        "bt:retractedBy ?r ; bt:reinstatedBy ?b } }").boolean
    again = Beliefs(ctx.config.belief_config())
    again.load(ctx.kb)  # a resumed run holds it too
    assert fact in again.held and fact not in again.retracted
    from bt_robot.integrity import check_kb

    res = check_kb(ctx.kb)  # the old record and the new one: nothing doubled, each with its question
    assert res.count("doubled") == 0 and res.count("provenance") == 0, res
