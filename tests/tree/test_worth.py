"""The gain rule (bt_robot.tree.worth): what each kind of question has bought, how it would ask,
and when a question is not worth asking."""

import pytest

from bt_robot.tree.rules import RELATION_RULES, Option
from bt_robot.tree.worth import after_no, best_ask, worth_asking
from bt_robot.vocabulary import Group, QuestionKind

from .conftest import memory_state, tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def test_after_a_no_the_open_question_pays_what_the_false_guess_leaves():
    assert after_no(0.6, 0.2) == pytest.approx(0.5)  # (0.6 - 0.2) / 0.8
    assert after_no(0.2, 0.5) == 0.0  # a guess likelier than any new tail: nothing left after a no
    assert after_no(0.9, 1.0) == 0.0


def test_best_ask_takes_the_form_with_more_new_facts_per_question():
    sure = best_ask(pays=0.6, confirm=0.9)  # the guess is all but certain: ask it
    assert sure.form is QuestionKind.YES_NO and sure.value == pytest.approx((0.9 + 0.1 * 0.0) / 1.1)
    weak = best_ask(pays=0.6, confirm=0.1)  # a weak guess costs a question for little
    assert weak.form is QuestionKind.OPEN and weak.value == pytest.approx(0.6)
    assert best_ask(pays=0.6, confirm=0.1, open_first=False).form is QuestionKind.YES_NO
    assert best_ask(pays=0.6, confirm=0.1, open_first=False).value < weak.value


def test_the_gain_rule_asks_the_relation_whose_questions_have_bought_the_most(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]), relation_rule="gain")
    opts = [Option(ctx.ontology.relation("HasMat"), set(), ["metal.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), set(), ["pour.a"])]
    worth = ctx.memory.worth
    for g in (Group.EXPERIENCE, Group.EMBEDDING, Group.UNTRAINED):
        worth.guessed[g] = [10, 1]  # guesses rarely confirmed: what the open question after a no brings decides
    worth.opened[("HasMat", False)] = [10, 8]
    worth.opened[("ObjUsedTo", False)] = [10, 1]
    pick = RELATION_RULES["gain"](ctx, "mug.o", None, opts)
    assert pick.relation.name == "HasMat" and pick.ask is not None
    worth.opened[("HasMat", False)] = [10, 0]
    worth.opened[("ObjUsedTo", False)] = [10, 9]
    assert RELATION_RULES["gain"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"
    # a known tail is another tally: a class's one material known, little is left to teach
    known = [Option(ctx.ontology.relation("HasMat"), {"glass.m"}, ["metal.m"]),
             Option(ctx.ontology.relation("ObjUsedTo"), set(), ["pour.a"])]
    worth.opened[("HasMat", True)] = [10, 0]
    worth.opened[("HasMat", False)] = [10, 9]
    worth.opened[("ObjUsedTo", False)] = [10, 5]
    assert RELATION_RULES["gain"](ctx, "mug.o", None, known).relation.name == "ObjUsedTo"


def test_a_question_not_worth_asking_is_passed_over_until_a_round_finds_nothing_better(make_robot):
    world = FakeWorld([])
    ctx, _, _ = make_robot(world, ScriptedHuman([]), relation_rule="gain", ask_worth=0.5)
    places = sum(1 for p in world.places() if p != "dock")
    assert places >= 2

    def at(look: int, asked_meanwhile: bool = True) -> None:
        ctx.counters["looks"] = look
        if asked_meanwhile:  # questions were asked elsewhere: the round's falling threshold starts again
            ctx.counters["questions"] = ctx.counters.get("questions", 0) + 1

    at(10)
    assert worth_asking(ctx, 0.6)
    assert not worth_asking(ctx, 0.2)  # below ask_worth: passed over
    at(9 + places)
    assert not worth_asking(ctx, 0.3)  # passed over for less than a round: still waits
    at(10 + places)
    assert not worth_asking(ctx, 0.25)  # a round of passing over: 0.3 was on offer, 0.25 is less
    assert worth_asking(ctx, 0.3)  # ... but the best of the round is asked
    assert worth_asking(ctx, 0.7) and ctx.passed_over.since is None  # a good one: back to ask_worth
    at(20 + 3 * places)
    assert not worth_asking(ctx, 0.1)
    at(20 + 5 * places, asked_meanwhile=False)
    assert worth_asking(ctx, 0.01)  # two rounds without a question worth it: what is left is asked


@pytest.mark.parametrize(("open_first", "pooled"), [(False, False), (True, False), (False, True), (True, True)])
def test_the_tallies_a_run_keeps_are_the_ones_a_resume_rebuilds(make_robot, open_first, pooled):
    from bt_robot.tree.dialogue import DialogueMemory

    ctx, tree, _ = make_robot(FakeWorld([mug_on_counter()] * 8),
                              ScriptedHuman(["yes", "no", "the bedroom", "no", "I don't know", "no", "glass"] * 3),
                              relation_rule="gain", facts_per_session=50, ask_open_first=open_first,
                              worth_pooled=pooled)
    def settled() -> bool:  # a dozen questions, the last one answered (a resume cannot know one under way)
        answers = ctx.kb.answers()
        return len(ctx.human.asked) >= 12 and bool(answers) and answers[-1].question_id == ctx.human.asked[-1].id

    tick_until(ctx, tree, settled, limit=8000)
    worth = ctx.memory.worth
    if pooled:  # the tallies read through the pool: both kinds asked, whichever form brought more
        assert sum(t[0] for t in worth.opened.values()) >= 2 and sum(t[0] for t in worth.guessed.values()) >= 1
    elif open_first:  # the tallies start even: the open question at once brings more than a guess
        assert sum(t[0] for t in worth.opened.values()) >= 6 and not worth.guessed
    else:
        assert sum(t[0] for t in worth.guessed.values()) >= 4  # yes/no answers counted by group
        assert sum(t[0] for t in worth.opened.values()) >= 2  # open questions counted by relation
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)


def test_the_open_question_asked_at_once_has_no_then_and_stores_what_it_names(make_robot):
    ctx, tree, _ = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["the bedroom", "nothing else"]),
                              relation_rule="gain", ask_open_first=True, facts_per_session=50)
    for rel in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o")):
        ctx.memory.worth.opened[(rel.name, False)] = [10, 1]
    ctx.memory.worth.opened[("ObjInRoom", False)] = [10, 9]  # where the mug is: open questions pay there
    for g in (Group.EXPERIENCE, Group.EMBEDDING, Group.UNTRAINED):
        ctx.memory.worth.guessed[g] = [10, 0]  # and guesses do not
    tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 1 and ctx.kb.answers(), limit=4000)
    q = ctx.human.asked[0]
    assert q.kind == "open" and q.relation == "ObjInRoom" and ", then" not in q.text
    qa = ctx.kb.answers()[0]
    assert qa.kind == "open" and qa.outcome == "corrected"  # no guess was asked, so none is confirmed
    assert "bedroom.r" in ctx.kb.known_tails("mug.o", "ObjInRoom")


def test_a_pooled_tally_reads_a_relation_seldom_asked_as_the_others_have_paid(make_robot):
    from bt_robot.tree.worth import follow_up_pays, open_pays, pooled_share

    assert pooled_share({}, "x") == 0.5  # before any question: a half, as the plain share
    table = {"a": [10, 1], "b": [10, 1], "c": [0, 0]}
    assert pooled_share(table, "c") == pytest.approx(2 * (2 + 1) / (20 + 2) / 2)  # the pool's 3/22, nothing of its own
    assert pooled_share(table, "a") == pytest.approx((1 + 2 * 3 / 22) / 12)
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]), relation_rule="gain")
    worth = ctx.memory.worth
    worth.opened[("HasMat", True)] = [12, 1]
    worth.opened[("ObjCanBe", True)] = [12, 1]
    worth.opened[("ObjUsedTo", False)] = [12, 11]  # with no tail known: another pool
    worth.followed["HasMat"] = [8, 0]
    assert ctx.config.worth_pooled  # the default
    assert open_pays(ctx, "ObjInLoc", True) == pytest.approx(3 / 26)
    assert open_pays(ctx, "ObjInLoc", False) == pytest.approx(12 / 14)
    assert follow_up_pays(ctx, "ObjInLoc") == pytest.approx(1 / 10)
    ctx.config.worth_pooled = False
    assert open_pays(ctx, "ObjInLoc", True) == 0.5 and follow_up_pays(ctx, "ObjInLoc") == 0.5  # off: a half
