"""Answer parsing over real phrasings: (answer, question, expected kind, expected entity[, sure])."""

import pytest

from bt_robot.hri.answers import parse_answer
from bt_robot.hri.questions import make_check_back, make_open, make_yes_no
from bt_robot.ontology import default_ontology

ONT = default_ontology()
# Q: "Is the mug in the kitchen?"  R: "Where is the mug, then? Which room?"
# L: "Does the mug go on the dining table?"  P: "What does the mug go on, then?"
# S: "Can a lamp be on?" (ObjhasState)  M: "What is a mug made of, then?"  C: "Did you mean the kitchen?"
Q = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT)
R = make_open("mug.o", "ObjInRoom", ONT)
L = make_yes_no("mug.o", "ObjOnLoc", "diningtable.l", ONT)
P = make_open("mug.o", "ObjOnLoc", ONT)
S = make_open("desklamp.o" if "desklamp.o" in ONT.entities else "laptop.o", "ObjhasState", ONT)
M = make_open("mug.o", "HasMat", ONT)
U = make_open("knife.o" if "knife.o" in ONT.entities else "butterknife.o", "OperatesOn", ONT)
C = make_check_back("kitchen.r", R, ONT)

TABLE = [
    # plain yes
    ("yes", Q, "yes", "kitchen.r"), ("Yes.", Q, "yes", "kitchen.r"), ("yep", Q, "yes", "kitchen.r"),
    ("yeah", Q, "yes", "kitchen.r"), ("yup!", Q, "yes", "kitchen.r"), ("sure is", Q, "yes", "kitchen.r"),
    ("sure", Q, "yes", "kitchen.r"), ("correct", Q, "yes", "kitchen.r"), ("that's right", Q, "yes", "kitchen.r"),
    ("of course", Q, "yes", "kitchen.r"), ("absolutely", Q, "yes", "kitchen.r"), ("it is", Q, "yes", "kitchen.r"),
    ("Yes, it is.", Q, "yes", "kitchen.r"), ("uh huh", Q, "yes", "kitchen.r"), ("um, yes", Q, "yes", "kitchen.r"),
    ("yes, in the kitchen", Q, "yes", "kitchen.r"), ("kitchen", Q, "yes", "kitchen.r"),
    ("in the kitchen I think", Q, "yes", "kitchen.r"), ("I think so", Q, "yes", "kitchen.r"),
    ("it does", L, "yes", "diningtable.l"), ("yes on the table", L, "yes", "diningtable.l"),
    # plain no
    ("no", Q, "no", None), ("nope", Q, "no", None), ("nah", Q, "no", None), ("No!", Q, "no", None),
    ("not really", Q, "no", None), ("wrong", Q, "no", None), ("it isn't", Q, "no", None),
    ("that's wrong", Q, "no", None), ("I don't think so", Q, "no", None), ("I'd say no", Q, "no", None),
    ("definitely not", Q, "no", None), ("nowhere", Q, "no", None),
    # a no carrying the correction
    ("no it's in the bathroom", Q, "no", "bathroom.r"), ("no, bathroom", Q, "no", "bathroom.r"),
    ("nope, the living room", Q, "no", "living_room.r"), ("no i meant the bedroom", Q, "no", "bedroom.r"),
    ("it's not in the kitchen, it's in the bathroom", Q, "no", "bathroom.r"),
    ("wrong room, it's the bedroom", Q, "no", "bedroom.r"), ("it's not, it's bathroom", Q, "no", "bathroom.r"),
    ("not the kitchen, the bathroom", R, "entity", "bathroom.r"), ("no it's not the kitchen", Q, "no", None), ("it's in the livingroom", Q, "no", "living_room.r"),
    ("living room", Q, "no", "living_room.r"), ("lounge", Q, "no", "living_room.r"),
    ("bathroom I think", Q, "no", "bathroom.r"), ("the fridge", L, "no", "fridge.l"),
    ("on the counter", L, "no", "countertop.l"), ("no, on the counter top", L, "no", "countertop.l"),
    ("no it goes in the cupboard", L, "no", "cabinet.l"),
    # don't know
    ("no idea", Q, "unknown", None), ("dunno", Q, "unknown", None), ("not sure", Q, "unknown", None),
    ("I don't know", Q, "unknown", None), ("idk", Q, "unknown", None), ("no clue", Q, "unknown", None),
    ("beats me", Q, "unknown", None), ("I have no idea", R, "unknown", None), ("dunno", R, "unknown", None),
    ("hmm, can't remember", R, "unknown", None), ("not sure", P, "unknown", None),
    # open questions, a known entity
    ("the kitchen", R, "entity", "kitchen.r"), ("in the bathroom", R, "entity", "bathroom.r"),
    ("bedroom", R, "entity", "bedroom.r"), ("it's in the living room", R, "entity", "living_room.r"),
    ("in the kitchen I think", R, "entity", "kitchen.r"), ("washroom", R, "entity", "bathroom.r"),
    ("the fridge", P, "entity", "fridge.l"), ("on the counter", P, "entity", "countertop.l"),
    ("on the table", P, "entity", "diningtable.l"), ("it goes on the sofa", P, "entity", "sofa.l"),
    ("the couch", P, "entity", "sofa.l"), ("on the shelves", P, "entity", "shelf.l"),
    ("in the sink", P, "entity", "sink.l"), ("the coffee table", P, "entity", "coffeetable.l"),
    ("ceramic", M, "entity", "ceramic.m"), ("it's made of glass", M, "entity", "glass.m"),
    ("on", S, "entity", "on.s"), ("it can be switched off", S, "entity", "off.s"),
    # typos: matched, but not sure
    ("ktchen", R, "entity", "kitchen.r", False), ("bathrom", R, "entity", "bathroom.r", False),
    ("in the bedrom", R, "entity", "bedroom.r", False), ("ktchen", Q, "yes", "kitchen.r", False),
    ("on the cuonter", P, "entity", "countertop.l", False),
    # two names as a list ("in the kitchen or on the dining table": both, issue 20): the first, sure,
    # the other in ``more`` (tests/hri/test_besides.py); two names not joined as a list: not sure
    ("bathroom or bedroom", R, "entity", "bathroom.r", True), ("the bathroom bedroom", R, "entity", "bathroom.r", False),
    # new things of the right kind
    ("the garage", R, "new_entity", "garage.r"), ("in the hallway I think", R, "new_entity", "hallway.r"),
    ("the toothbrush holder in the bathroom", P, "new_entity", "toothbrushholder.l"),
    ("bamboo", M, "new_entity", "bamboo.m"),
    # the wrong kind of thing, or nothing usable
    ("keys", R, "unparsed", None), ("on the counter", R, "unparsed", None), ("the fridge", Q, "unparsed", None),
    ("", Q, "unparsed", None), ("yes", R, "unparsed", None), ("?!", R, "unparsed", None),
    ("it's on the table", Q, "unparsed", None),
    # shrugs, self-corrections, short forms, everyday names
    ("maybe", Q, "unknown", None), ("could be", Q, "unknown", None), ("ask my wife", R, "unknown", None),
    ("maybe the kitchen", Q, "yes", "kitchen.r"), ("probably not", Q, "no", None),
    ("yes.. I mean no", Q, "no", None), ("no, sorry, yes", Q, "yes", "kitchen.r"), ("k", Q, "yes", "kitchen.r"),
    ("absolutely not, it's in the bathroom", Q, "no", "bathroom.r"), ("nah mate, living room", Q, "no", "living_room.r"),
    ("it's in my room", R, "entity", "bedroom.r"), ("upstairs", R, "unparsed", None),
    ("thanks", R, "unparsed", None),
    # actions, states, materials, objects as answers
    ("for pouring", make_open("mug.o", "ObjUsedTo", ONT), "entity", "pour.a"),
    ("you can wash it", make_open("apple.o", "ObjCanBe", ONT), "entity", "wash.a"),
    ("cut it", make_open("apple.o", "ObjCanBe", ONT), "entity", "slice.a"),
    ("switched off", make_open("laptop.o", "ObjhasState", ONT), "entity", "off.s"),
    ("porcelain", M, "entity", "ceramic.m"), ("it's wooden", M, "entity", "wood.m"),
    ("tomatoes", make_open("knife.o", "OperatesOn", ONT), "entity", "tomato.o"),
    ("shut", make_open("opened.s", "InverseStateOf", ONT), "entity", "closed.s"),
    ("no it can't", make_yes_no("laptop.o", "ObjhasState", "broken.s", ONT), "no", None),
    ("of course you can", make_yes_no("apple.o", "ObjCanBe", "slice.a", ONT), "yes", "slice.a"),
    ("no, apples", make_yes_no("knife.o", "OperatesOn", "bread.o", ONT), "no", "apple.o"),
    # check-backs
    ("yes", C, "yes", "kitchen.r"), ("yes, the kitchen", C, "yes", "kitchen.r"), ("no", C, "no", None),
    ("no, I meant the bathroom", C, "no", "bathroom.r"), ("no idea", C, "unknown", None),
    ("the bedroom", C, "no", "bedroom.r"),
]


@pytest.mark.parametrize("row", TABLE, ids=[f"{r[0]!r}-{r[1].kind}-{r[1].relation}" for r in TABLE])
def test_phrasing(row):
    text, question, kind, entity = row[:4]
    got = parse_answer(text, question, ONT)
    assert (got.kind, got.entity) == (kind, entity), got
    if len(row) > 4:
        assert got.sure is row[4], got


def test_table_is_large():
    assert len(TABLE) >= 60


def test_exact_matches_are_sure_and_typos_are_not():
    assert parse_answer("the kitchen", R, ONT).sure
    assert not parse_answer("ktchen", R, ONT).sure


def test_new_entity_is_not_added_to_the_ontology():
    ont = default_ontology()
    n = len(ont.entities)
    got = parse_answer("the garage", make_open("mug.o", "ObjInRoom", ont), ont)
    assert got.kind == "new_entity" and got.new and len(ont.entities) == n


def test_after_add_entity_the_new_name_is_known():
    ont = default_ontology()
    q = make_open("mug.o", "ObjInRoom", ont)
    ont.add_entity("garage", "Room")
    assert parse_answer("the garage", q, ont).kind == "entity"


def test_unparsed_says_what_was_wrong():
    note = parse_answer("keys", R, ONT).note
    assert "object" in note and "room" in note


def test_hedges_are_flagged():
    assert parse_answer("in the kitchen I think", R, ONT).hedged
    assert not parse_answer("in the kitchen", R, ONT).hedged


def test_head_is_not_its_own_answer_when_domain_equals_range():
    q = make_open("knife.o", "OperatesOn", ONT) if "knife.o" in ONT.entities else U
    got = parse_answer(f"a {ONT.label(q.head)} is used on bread", q, ONT)
    assert got.entity != q.head


@pytest.mark.parametrize("text,entity", [
    ("no, I meant the bathroom", "bathroom.r"), ("sorry, bedroom", "bedroom.r"), ("no wait, that's wrong", None),
    ("actually it's in the living room", "living_room.r"),
])
def test_say_back_corrections(text, entity):
    from bt_robot.hri import parse_correction

    got = parse_correction(text, "mug.o", "ObjInRoom", "kitchen.r", ONT)
    assert got is not None and got.kind == "no" and got.entity == entity


@pytest.mark.parametrize("text", ["ok", "thanks", "yes", "great, kitchen", "where is the bathroom?",
                                  "what is in the bathroom", "is the towel in the bathroom?",
                                  "which things did you see in the bedroom?"])
def test_say_back_non_corrections(text):
    from bt_robot.hri import parse_correction

    # parse_correction returns a "no" or None: anything else here is a correction taken
    assert parse_correction(text, "mug.o", "ObjInRoom", "kitchen.r", ONT) is None


@pytest.mark.parametrize("text", ["where is the bathroom?", "is the towel in the bathroom?", "what is in the bathroom",
                                  "did you see my keys in the bathroom"])
def test_a_question_of_the_persons_own_is_no_answer(text):
    got = parse_answer(text, Q, ONT)
    assert not (got.kind == "no" and got.entity == "bathroom.r" and got.sure), got
    assert got.kind == "unparsed" and "question" in got.note


@pytest.mark.parametrize("text, kind", [("no, where did I say? the bathroom", "no"), ("is in the bathroom", "no"),
                                        ("yes, it is", "yes")])
def test_answers_that_only_look_like_questions_stay_answers(text, kind):
    assert parse_answer(text, Q, ONT).kind == kind
