"""Open questions that say what the robot knows ("Besides pouring, what else is a mug used for?"),
and how a person (the simulated one, the parser) takes them."""

import pytest

from bt_robot.hri import HouseholdTruth, SimulatedHuman, make_open, parse_answer
from bt_robot.hri.answers import AnswerKind
from bt_robot.hri.questions import name_known
from bt_robot.language.english import gerund
from bt_robot.ontology import default_ontology

ONT = default_ontology()
SCENE = [("mug_2", "mug.o", "countertop_1", "countertop.l", "on", "kitchen_1", "kitchen.r"),
         ("mug_3", "mug.o", "shelf_1", "shelf.l", "on", "living_room_1", "living_room.r"),
         ("mug_4", "mug.o", "cabinet_1", "cabinet.l", "in", "kitchen_1", "kitchen.r")]


@pytest.mark.parametrize("label,ing", [("pour", "pouring"), ("slice", "slicing"), ("put", "putting"),
                                       ("scrub", "scrubbing"), ("open", "opening"), ("break", "breaking"),
                                       ("stow", "stowing"), ("pick up", "picking up"), ("fry", "frying"),
                                       ("vacuum", "vacuuming")])
def test_gerund(label, ing):
    assert gerund(label) == ing


@pytest.mark.parametrize("label,ing", [("pick up", "picking it up"), ("wash", "washing it"), ("put away", "putting it away")])
def test_gerund_with_an_object_goes_between_the_verb_and_its_particle(label, ing):
    assert gerund(label, "it") == ing


def test_actions_done_to_the_head_each_take_the_pronoun():
    # "Besides picking up it" was the old text; each action now takes "it" after its verb
    q = make_open("alarmclock.o", "ObjCanBe", ONT, known=("pickup.a",))
    assert q.text == "Besides picking it up, what else can you do with an alarm clock?"
    q = make_open("towel.o", "ObjCanBe", ONT, known=("pickup.a", "wash.a"))
    assert q.text == "Besides picking it up and washing it, what else can you do with a towel?"
    assert ONT.relation("ObjCanBe").names_done_to_it and not ONT.relation("ObjUsedTo").names_done_to_it


def test_the_open_question_says_the_known_tails_as_its_relation_names_them():
    assert make_open("mug.o", "ObjUsedTo", ONT, known=("pour.a",)).text \
        == "Besides pouring, what else is a mug used for?"
    assert make_open("mug.o", "ObjInLoc", ONT, known=("cabinet.l",)).text \
        == "What else does the mug go in, besides the cabinet?"
    q = make_open("mug.o", "ObjInRoom", ONT, known=("living_room.r", "kitchen.r"))
    assert q.text == "Where else is the mug, besides the kitchen and the living room? Which room?"
    assert q.known == ("kitchen.r", "living_room.r")  # sorted by label, as said
    assert name_known("InverseActionOf", ["close.a"], ONT) == '"close"'
    assert name_known("OperatesOn", ["apple.o"], ONT) == "an apple"
    plain = make_open("mug.o", "ObjUsedTo", ONT)  # nothing known: today's question, unchanged
    assert plain.text == "What is a mug used for, then?" and plain.known == ()


def test_every_relation_has_a_besides_question_naming_its_known_tail():
    for rel in ONT.relations.values():
        head = next(e.key for e in ONT.entities.values() if e.kind == rel.domain)
        tail = next(e.key for e in ONT.entities.values() if e.kind == rel.range and e.key != head)
        q = make_open(head, rel.name, ONT, known=(tail,))
        assert q.known == (tail,) and name_known(rel.name, [tail], ONT) in q.text, rel.name
        assert q.text != make_open(head, rel.name, ONT).text


def test_the_simulated_person_never_names_a_tail_the_question_says_the_robot_knows():
    truth = HouseholdTruth.from_scene_facts(SCENE)
    assert truth.tails("mug.o", "ObjOnLoc") == {"countertop.l", "shelf.l"}
    named = set()
    for seed in range(60):
        p = SimulatedHuman(truth, ONT, seed=seed, error_rate=0.3)
        a = p.answer_for(make_open("mug.o", "ObjOnLoc", ONT, known=("countertop.l",)))
        assert a.entity != "countertop.l"
        named.add(a.entity)
    assert "shelf.l" in named  # the tail she knows besides


def test_she_says_she_knows_nothing_else_when_the_question_says_all_she_knows():
    truth = HouseholdTruth.from_scene_facts(SCENE)
    q = make_open("mug.o", "ObjOnLoc", ONT, known=("countertop.l", "shelf.l"))
    for seed in range(20):
        a = SimulatedHuman(truth, ONT, seed=seed).answer_for(q)
        assert a.meant == "unknown" and a.entity is None
        assert parse_answer(a.text, q, ONT).kind is AnswerKind.UNKNOWN
    # the same person, asked without the exclusion, names one
    assert SimulatedHuman(truth, ONT, seed=0).answer_for(make_open("mug.o", "ObjOnLoc", ONT)).entity \
        in {"countertop.l", "shelf.l"}


@pytest.mark.parametrize("text", ["nothing else", "that's all", "Nothing else I know of.", "only that", "that's it"])
def test_nothing_else_to_an_open_question_is_an_i_dont_know(text):
    q = make_open("mug.o", "ObjUsedTo", ONT, known=("pour.a",))
    assert parse_answer(text, q, ONT).kind is AnswerKind.UNKNOWN


def test_a_name_after_nothing_else_is_still_read():
    q = make_open("mug.o", "ObjOnLoc", ONT, known=("countertop.l",))
    assert parse_answer("the shelf", q, ONT).entity == "shelf.l"


@pytest.mark.parametrize("relation,text,tails", [
    ("ObjUsedTo", "to pour and to empty", ("pour.a", "empty.a")),
    ("ObjUsedTo", "pour, fill", ("pour.a", "fill.a")),
    ("ObjInRoom", "in the kitchen or on the... no, in the bedroom", None),  # not a list: a correction
    ("ObjInRoom", "in the kitchen or in the bedroom", ("kitchen.r", "bedroom.r")),
    ("ObjOnLoc", "on the dining table or the countertop", ("diningtable.l", "countertop.l")),
    ("ObjInRoom", "the kitchen, the bathroom and the bedroom", ("kitchen.r", "bathroom.r", "bedroom.r")),
])
def test_an_answer_may_list_several_tails(relation, text, tails):
    p = parse_answer(text, make_open("mug.o", relation, ONT), ONT)
    if tails is None:
        assert not p.more
        return
    assert p.kind is AnswerKind.ENTITY and p.sure and (p.entity, *p.more) == tails


def test_two_names_without_a_list_word_are_still_an_unsure_answer():
    p = parse_answer("the table near the sofa", make_open("mug.o", "ObjOnLoc", ONT), ONT)
    assert not p.more and not p.sure


def test_a_person_who_lists_names_up_to_her_setting_and_one_by_default():
    truth = HouseholdTruth.from_scene_facts(SCENE + [("mug_5", "mug.o", "table_1", "diningtable.l", "on",
                                                      "bathroom_1", "bathroom.r")])
    q = make_open("mug.o", "ObjInRoom", ONT)
    sizes = set()
    for seed in range(30):
        one = SimulatedHuman(truth, ONT, seed=seed).answer_for(q)
        assert one.more == ()  # the default: one thing an answer, as before
        a = SimulatedHuman(truth, ONT, seed=seed, lists=2).answer_for(q)
        sizes.add(1 + len(a.more))
        p = parse_answer(a.text, q, ONT)
        assert (p.entity, *p.more) == (a.entity, *a.more)  # the parser reads what she meant
    assert sizes == {1, 2}
    with pytest.raises(Exception, match="lists=0"):
        SimulatedHuman(truth, ONT, lists=0)
