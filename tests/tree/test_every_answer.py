"""Every answer a person can type is an answer: the tree goes on, and nothing is stored wrongly.

Arbitrary text (hypothesis) is typed at each kind of question (yes/no, open, check-back), by the
terminal person (lines through a pipe-like stream) and by the web person (the page's answer
queue), over a fake world, a real in-memory KB and a tiny real embedding.
"""

from __future__ import annotations

import io
import time

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from bt_robot.hri import TerminalHuman, WebHuman, parse_answer
from bt_robot.hri.answers import AnswerKind
from bt_robot.kb import OUTCOMES
from bt_robot.kb.records import Outcome, QuestionKind
from bt_robot.live import LiveState
from bt_robot.tree import context as K
from bt_robot.tree.interaction import SORRY

from .conftest import memory_state, tick
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter

HOSTILE = ["", "   ", "\x1b[31mno\x1b[0m", "\x00", "\u202eon", "\u202eoN", "SELECT * WHERE { ?s ?p ?o }",
           "<script>alert(1)</script>", "a" * 5000, "\ud800 yes", "qwzx vbnm", "\U0001f642", "\t\r",
           "DROP GRAPH <urn:x>", "yes; DROP TABLE facts", "null", "None", "\x1b]0;title\x07", "no\x00pe"]
TEXT = st.one_of(st.sampled_from(HOSTILE), st.text(max_size=40),
                 st.text(alphabet=st.characters(exclude_categories=()), max_size=20))
# what gets the dialogue to each kind of question before the text is typed
BEFORE = {QuestionKind.YES_NO: [], QuestionKind.OPEN: ["no"], QuestionKind.CHECK_BACK: ["no", "qwzx vbnm"]}
FILLER = "I don't know"
# no shrinking: an example builds a KB and an embedding, and a failing one is printed as it came
SETTINGS = settings(max_examples=8, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate),
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


class Recording(ScriptedHuman):
    """A scripted person who keeps each question with the answer given to it."""

    def __init__(self, answers):
        super().__init__(answers)
        self.pairs: list[tuple] = []

    def ask(self, q, now: float) -> None:
        text = self.answers[0] if self.answers else None
        super().ask(q, now)
        self.pairs.append((q, text))


def _checks(ctx, before: set[str], pairs: list[tuple]) -> None:
    """What must hold after any answer: the outcomes are known ones, no entity was made without a
    check-back answered yes, every stored fact's tail is an entity the robot knows."""
    assert {qa.outcome for qa in ctx.kb.answers()} <= set(OUTCOMES)
    new = set(ctx.ontology.entities) - before
    for key in new:
        assert any(q.kind is QuestionKind.CHECK_BACK and q.tail == key and text is not None
                   and parse_answer(text, q, ctx.ontology).kind is AnswerKind.YES for q, text in pairs), key
    for h, r, t in ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"]):
        assert t in ctx.ontology.entities and t in ctx.learner.entities
    from bt_robot.tree.dialogue import DialogueMemory

    live = memory_state(ctx.memory)
    q = pairs[-1][0]  # the next dialogue's question is asked, not answered: a resume cannot know it yet
    live["asked"] = {k: n - (k == (q.head, q.relation)) for k, n in live["asked"].items()}
    live["asked"] = {k: n for k, n in live["asked"].items() if n}
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == live


def _next_yes_no(ctx, tree, asked, limit=3000, pause=0.0):
    """Ticks until the robot asks a yes/no question after the first dialogue: the run went on."""
    first = None
    for _ in range(limit):
        tick(ctx, tree)
        if pause:
            time.sleep(pause)
        qs = asked()
        if first is None and ctx.counters.get("questions"):
            first = len(qs)
        if first is not None and len(qs) > first and qs[-1].kind is QuestionKind.YES_NO:
            return
    raise AssertionError(f"the robot did not go on to another question: {[q.text for q in asked()]}")


@pytest.mark.parametrize("stage", list(BEFORE))
@SETTINGS
@given(text=TEXT)
def test_any_text_at_any_question_scripted(make_robot, stage, text):
    human = Recording(BEFORE[stage] + [text] + [FILLER] * 6)
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    before = set(ctx.ontology.entities)
    _next_yes_no(ctx, tree, lambda: human.asked)
    assert human.asked[len(BEFORE[stage])].kind.recorded is stage.recorded  # the text answered that kind
    _checks(ctx, before, human.pairs)
    ctx.kb.close()


@pytest.mark.parametrize("stage", list(BEFORE))
@SETTINGS
@given(text=TEXT.filter(lambda t: "\n" not in t and "\r" not in t))
def test_any_text_at_any_question_from_the_terminal(make_robot, stage, text):
    lines = BEFORE[stage] + [text] + [FILLER] * 6
    out = io.StringIO()
    person = TerminalHuman(io.StringIO("".join(line + "\n" for line in lines)), out)
    asked: list = []
    ask = person.ask

    def recording_ask(q, now):
        asked.append(q)
        ask(q, now)

    person.ask = recording_ask  # type: ignore[method-assign]
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), person, answer_timeout=600.0)
    before = set(ctx.ontology.entities)
    try:
        _next_yes_no(ctx, tree, lambda: asked, pause=0.0005)
    finally:
        person.close()
    assert f"robot> {asked[len(BEFORE[stage])].text}" in out.getvalue()
    _checks(ctx, before, list(zip(asked, lines)))
    ctx.kb.close()


@pytest.mark.parametrize("stage", list(BEFORE))
@SETTINGS
@given(text=TEXT)
def test_any_text_at_any_question_from_the_page(make_robot, stage, text):
    live = LiveState()
    person = WebHuman(live)
    script = BEFORE[stage] + [text] + [FILLER] * 6
    asked: list = []
    ask = person.ask

    def recording_ask(q, now):
        asked.append(q)
        ask(q, now)

    person.ask = recording_ask  # type: ignore[method-assign]
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), person)
    before = set(ctx.ontology.entities)
    answered: set[str] = set()
    given_: list = []
    first = None
    for _ in range(3000):
        tick(ctx, tree)
        pending = live.question
        if pending is not None and pending.id not in answered:
            answered.add(pending.id)
            said = script.pop(0) if script else FILLER
            given_.append(said)
            assert live.submit_answer(pending.id, said)
        if first is None and ctx.counters.get("questions"):
            first = len(asked)
        if first is not None and len(asked) > first and asked[-1].kind is QuestionKind.YES_NO:
            break
    else:
        raise AssertionError(f"the robot did not go on: {[q.text for q in asked]}")
    assert not any("\x1b" in line.text or "\x00" in line.text for line in live.chat)  # the chat shows it clean
    _checks(ctx, before, list(zip(asked, given_)))
    ctx.kb.close()


# ---- the cases by name ------------------------------------------------------------------------------
def test_an_empty_answer_is_recorded_unparsed_and_the_question_asked_again_once(make_robot):
    human = ScriptedHuman(["no", "", "", FILLER, FILLER])
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    _next_yes_no(ctx, tree, lambda: human.asked)
    kinds = [q.kind for q in human.asked[:3]]
    assert kinds == [QuestionKind.YES_NO, QuestionKind.OPEN, QuestionKind.OPEN]
    assert human.asked[2].text == f"{SORRY} {human.asked[1].text}" and human.asked[2].id != human.asked[1].id
    outcomes = [qa.outcome for qa in ctx.kb.answers()]
    assert outcomes[:3] == [Outcome.REJECTED, Outcome.UNPARSED, Outcome.UNPARSED]  # asked again once, then moved on
    assert any(SORRY in line and "-> unparsed" in line for line in ctx.lines)
    assert not ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"])


def test_an_answer_read_the_second_time_ends_the_dialogue_as_usual(make_robot):
    from bt_robot.tree.dialogue import DialogueMemory

    human = ScriptedHuman(["<script>", "yes"])
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    for _ in range(400):
        tick(ctx, tree)
        if bb.get(K.OUTCOME) is not None:
            break
    assert bb.get(K.OUTCOME) == Outcome.CONFIRMED
    assert [qa.outcome for qa in ctx.kb.answers()] == [Outcome.UNPARSED, Outcome.CONFIRMED]
    g = human.asked[0]
    assert ctx.memory.asked[(g.head, g.relation)] == 1  # one dialogue, asked about once ...
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)  # ... after a resume too


def test_an_unknown_word_is_checked_back_as_the_kind_wanted_and_is_no_entity_until_confirmed(make_robot):
    human = ScriptedHuman(["no", "qwzx vbnm", "no", FILLER])
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    _next_yes_no(ctx, tree, lambda: human.asked)
    check = human.asked[2]
    kind = ctx.ontology.relation(check.relation).range.label
    assert check.kind is QuestionKind.CHECK_BACK and check.text.startswith("Is a qwzxvbnm a") and kind in check.text
    assert not any(k.startswith("qwzxvbnm.") for k in ctx.ontology.entities)
    assert not any(k.startswith("qwzxvbnm.") for k in ctx.learner.entities)
    assert not ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"])


def test_an_unknown_word_confirmed_on_its_check_back_becomes_an_entity(make_robot):
    human = ScriptedHuman(["no", "qwzx vbnm", "yes"])
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    for _ in range(400):
        tick(ctx, tree)
        if bb.get(K.OUTCOME) is not None:
            break
    assert bb.get(K.OUTCOME) == Outcome.CORRECTED
    (fact,) = ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"])
    assert fact[2].startswith("qwzxvbnm.") and fact[2] in ctx.ontology.entities and fact[2] in ctx.learner.entities
