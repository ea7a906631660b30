"""The dialogue's vocabulary is typed: corrections are a kind the KB records (old runs read too),
the belief policy is an object chosen once from a registry, the reasoner's forms route by a table."""

from __future__ import annotations

from datetime import datetime, timedelta, timezone

import pytest

from bt_robot.errors import UserError
from bt_robot.kb import QA, Fact, KnowledgeBase
from bt_robot.kb.records import OUTCOMES, QUESTION_KINDS, Outcome, QuestionKind
from bt_robot.ontology import default_ontology
from bt_robot.tree import context as K
from bt_robot.tree.dialogue import DialogueMemory

from .conftest import memory_state, tick, tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter

T0 = datetime(2026, 1, 5, 8, 0, tzinfo=timezone.utc)
T1 = T0 + timedelta(minutes=1)
WRONG = ("mug.o", "ObjInRoom", "kitchen.r")


def test_the_stored_vocabulary_is_what_it_was():
    # the enums' values are the strings runs have always stored (byte-identical runs), plus the new ones
    assert OUTCOMES == ("confirmed", "corrected", "rejected", "unknown", "timeout", "unparsed", "unsure")
    assert QUESTION_KINDS == ("yes_no", "open", "correction")
    assert QuestionKind.CHECK_BACK.recorded is QuestionKind.OPEN


def _kb_with_a_correction(tmp_path, kind: str, qid: str) -> KnowledgeBase:
    """A run directory's KB: a confirmed fact, then a person's "no, I meant ..." recorded as
    ``kind`` with id ``qid`` (the old form: "open" and an id starting "c")."""
    kb = KnowledgeBase.open(tmp_path / "kb", default_ontology())
    kb.begin_session(1)
    kb.record_answer(QA("q1-p1-1", "Is the mug in the kitchen?", "yes_no", T0, "yes", T0, "Anna", "confirmed",
                        session=1, head="mug.o", relation="ObjInRoom", tail="kitchen.r",
                        claims=(("kitchen.r", True),)),
                     Fact(*WRONG, "human-confirmed", time=T0, person="Anna", question_id="q1-p1-1"))
    qa = QA(qid, "OK: the mug is in the kitchen.", kind, T1, "no, I meant the bathroom", T1, "Anna", "corrected",
            session=1, head="mug.o", relation="ObjInRoom", tail="bathroom.r")
    kb.correct_fact(qa, WRONG, Fact("mug.o", "ObjInRoom", "bathroom.r", "human-corrected", time=T1, person="Anna",
                                    question_id=qid))
    kb.close()
    return KnowledgeBase.open(tmp_path / "kb", default_ontology())  # as a resume opens it


@pytest.mark.parametrize("kind,qid", [("correction", "c1-p1-2"), ("open", "c1-p1-2")], ids=["new form", "old form"])
def test_a_resume_reads_a_correction_in_either_form(tmp_path, kind, qid):
    kb = _kb_with_a_correction(tmp_path, kind, qid)
    try:
        correction = kb.answers()[-1]
        assert correction.kind is QuestionKind.CORRECTION
        memory = DialogueMemory.from_kb(kb)
        assert WRONG in memory.rejected  # the fact taken back is not asked again
        assert memory.asked == {("mug.o", "ObjInRoom"): 1}  # a correction is no question asked
    finally:
        kb.close()


def test_an_open_answer_is_not_taken_for_a_correction(tmp_path):
    kb = _kb_with_a_correction(tmp_path, "open", "q1-p1-2")  # an ordinary open answer's id
    try:
        assert kb.answers()[-1].kind is QuestionKind.OPEN
    finally:
        kb.close()


def test_a_live_correction_is_recorded_as_a_correction(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["yes"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "confirmed")
    h, r, t = ctx.last_stored
    other = next(e.key for e in ctx.ontology.entities_of_kind(ctx.ontology.relation(r).range) if e.key != t)
    ctx.user_questions.put((f"no, I meant the {ctx.ontology.label(other)}", None))
    tick(ctx, tree)
    rows = ctx.kb.query("SELECT ?k WHERE { GRAPH ?g { ?q bt:questionKind ?k } }").rows
    assert sorted(str(k) for (k,) in rows) == ["correction", "yes_no"]  # as the KB stores it
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)


def test_a_correction_naming_an_unknown_word_makes_no_entity(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["yes"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "confirmed")
    wrong = ctx.last_stored
    replies: list[str] = []
    ctx.user_questions.put(("no, I meant the qwzxvbnm", replies.append))
    tick(ctx, tree)
    assert replies and "I do not know" in replies[0]
    assert wrong not in ctx.kb.general_facts()  # taken back ...
    assert not any(k.startswith("qwzxvbnm.") for k in ctx.ontology.entities)  # ... and nothing made of the word
    assert [a.outcome for a in ctx.kb.answers()][-1] == Outcome.REJECTED


# ---- the belief policy ------------------------------------------------------------------------------
def test_the_belief_policies_are_the_ones_the_settings_offer():
    from bt_robot.config import BELIEFS
    from bt_robot.tree.believing import BELIEF_POLICIES, Beliefs, DawidSkene, Trust

    assert set(BELIEF_POLICIES) == set(BELIEFS)
    assert isinstance(Beliefs(model="trust").policy, Trust) and Beliefs(model="trust").trust
    assert isinstance(Beliefs().policy, DawidSkene) and not Beliefs().trust
    with pytest.raises(UserError, match="not one of dawid_skene, trust|not one of trust, dawid_skene"):
        Beliefs(model="majority")


def test_a_new_belief_policy_is_one_class_and_its_registration():
    from bt_robot.belief import Claim
    from bt_robot.tree.believing import BELIEF_POLICIES, BeliefPolicy, Beliefs, belief_policy

    @belief_policy("doubt_everything")
    class DoubtEverything(BeliefPolicy):
        """Holds nothing a person says."""

        def decide(self, beliefs, j, claims, positive):
            j.doubted = positive
            return j

    try:
        beliefs = Beliefs(model="doubt_everything")
        t = ("mug.o", "ObjInRoom", "bathroom.r")
        j = beliefs.judge([Claim(t, "Anna", True, "open", 1.0, "q1")], t)
        assert j.hold is None and j.doubted == t
        with pytest.raises(ValueError, match="registered twice"):
            belief_policy("doubt_everything")(DoubtEverything)
    finally:
        BELIEF_POLICIES.pop("doubt_everything")


# ---- the reasoner's forms ---------------------------------------------------------------------------
def test_every_form_has_a_route_or_is_general_knowledge():
    from bt_robot.language.questions import RELATION_OF, Form
    from bt_robot.reasoner import FORM_ROUTES

    general = {form for form, _ in RELATION_OF}
    for form in Form:
        assert form in FORM_ROUTES or form in general, form
    assert set(FORM_ROUTES) <= set(Form)


def test_a_form_is_answered_by_its_registered_route(monkeypatch):
    from bt_robot import reasoner as R
    from bt_robot.language.questions import Form

    got = []
    monkeypatch.setitem(R.FORM_ROUTES, Form.MADE_OF, lambda self, q: got.append(q) or R.ReasonerAnswer("mine", "help"))

    class NoKB:
        def general_facts(self):
            return []

        def instances(self):
            return []

    answer = R.Reasoner(NoKB(), None, default_ontology(), now=lambda: T0).answer("what is a mug made of?")
    assert answer.text == "mine" and got[0].form is Form.MADE_OF
