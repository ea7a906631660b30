"""The reasoner: question parsing, routing (experience / general / help), answers' wording."""

import random
from datetime import datetime, timedelta, timezone

import pytest

from bt_robot.kb import Fact, KnowledgeBase, Observation, Sighting
from bt_robot.kge.learner import Prediction
from bt_robot.ontology import default_ontology
from bt_robot.reasoner import Reasoner, parse_question

NOW = datetime(2026, 12, 13, 12, 31, tzinfo=timezone.utc)

PHRASINGS = [  # text, form, relation, subject, specific
    ("where is the mug?", "where", "ObjInRoom", "mug.o", True),
    ("Where's the mug", "where", "ObjInRoom", "mug.o", True),
    ("where is mug_2?", "where", "ObjInRoom", "mug.o", True),
    ("have you seen my keys?", "where", "ObjInRoom", "keychain.o", True),
    ("did you see the laptop", "where", "ObjInRoom", "laptop.o", True),
    ("where are mugs usually?", "where", "ObjInRoom", "mug.o", False),
    ("where is a mug usually kept?", "where", "ObjInRoom", "mug.o", False),
    ("where do apples go", "where", "ObjInRoom", "apple.o", False),
    ("where is the sofa", "where", "ObjInRoom", "sofa.o", True),
    ("what is a mug made of?", "made_of", "HasMat", "mug.o", False),
    ("what are plates made of", "made_of", "HasMat", "plate.o", False),
    ("what can a knife be used for?", "used_for", "ObjUsedTo", "knife.o", False),
    ("what is soap used for", "used_for", "MatUsedTo", "soap.m", False),
    ("what can be done with an apple?", "can_do", "ObjCanBe", "apple.o", False),
    ("what can you do with glass?", "can_do", "MatCanBe", "glass.m", False),
    ("what state is the laptop in?", "state", "ObjhasState", "laptop.o", False),
    ("what states can a laptop be in", "state", "ObjhasState", "laptop.o", False),
    ("what can a knife be used on?", "used_on", "OperatesOn", "knife.o", False),
    ("what happens if you slice something?", "effect", "HasEffect", "slice.a", False),
    ("what is the opposite of open?", "opposite", "InverseStateOf", "opened.s", False),
    ("what is on the counter?", "what_on", "ObjOnLoc", "countertop.l", True),
    ("what's in the fridge", "what_on", "ObjInLoc", "fridge.l", True),
    ("what is usually on the countertop", "what_on", "ObjOnLoc", "countertop.l", False),
    ("what is in the kitchen?", "what_on", "ObjInRoom", "kitchen.r", True),
    ("which mugs did you see in the kitchen?", "seen_in", "ObjInRoom", "kitchen.r", True),
    ("what did you see in the bedroom yesterday", "seen_in", "ObjInRoom", "bedroom.r", True),
    ("whre is the mugg", "where", "ObjInRoom", "mug.o", True),
    ("Where did you last see my phone?", "where", "ObjInRoom", "cellphone.o", True),
    ("do you know where the keys are?", "where", "ObjInRoom", "keychain.o", True),
    ("where should the mug go?", "where", "ObjInRoom", "mug.o", False),
    ("is the mug in the kitchen?", "where", "ObjInRoom", "mug.o", True),
    ("what's a knife for?", "used_for", "ObjUsedTo", "knife.o", False),
    ("what material is the bowl", "made_of", "HasMat", "bowl.o", False),
    ("what can you do to an egg", "can_do", "ObjCanBe", "egg.o", False),
    ("what is the effect of slicing?", "effect", "HasEffect", "slice.a", False),
    ("what undoes open", "opposite", "InverseActionOf", "open.a", False),
    ("what goes in the sink", "what_on", "ObjInLoc", "sink.l", False),
    ("anything on the sofa?", "what_on", "ObjOnLoc", "sofa.l", True),
    ("did you see any apples in the kitchen?", "seen_in", "ObjInRoom", "kitchen.r", True),
]


@pytest.mark.parametrize("text,form,relation,subject,specific", PHRASINGS)
def test_parse_question(text, form, relation, subject, specific):
    q = parse_question(text, default_ontology())
    assert q is not None
    assert (q.form, q.relation, q.subject, q.specific) == (form, relation, subject, specific)


def test_parse_question_details():
    ont = default_ontology()
    q = parse_question("which mugs did you see in the living room in the last 2 hours?", ont)
    assert (q.filter_cls, q.when) == ("mug.o", "last 2 hours")
    assert parse_question("where's mug_2", ont).instance == "mug_2"
    assert parse_question("where is the toothbrush?", ont).unknown_subject
    for text in ("hello robot", "", "what is the meaning of life", "42", "???"):
        assert parse_question(text, ont) is None


# ---- fakes of exactly the KB and learner methods the reasoner calls ------------------------------------------
def _sighting(inst, cls, loc, lcls, room, rcls, rel, ago):
    return Sighting(inst, cls, loc, lcls, room, rcls, rel, NOW - ago, 1.0, 1)


class FakeKB:
    def __init__(self, sightings=(), facts=()):
        self.sightings = sorted(sightings, key=lambda s: s.time, reverse=True)
        self.facts = set(facts)

    def last_seen(self, key):
        out, seen = [], set()
        for s in self.sightings:
            if (s.instance == key or s.cls == key) and s.instance not in seen:
                seen.add(s.instance)
                out.append(s)
        return out

    def seen_in_room(self, room, start=None, end=None):
        return [s for s in self.sightings if room in (s.room, s.room_cls)
                and (start is None or s.time >= start) and (end is None or s.time < end)]

    def seen_on(self, loc, start=None, end=None):
        return [s for s in self.sightings if loc in (s.location, s.location_cls)
                and (start is None or s.time >= start) and (end is None or s.time < end)]

    def on_now(self, loc):
        return [s for s in self.last_seen_all() if loc in (s.location, s.location_cls)]

    def in_room_now(self, room):
        return [s for s in self.last_seen_all() if room in (s.room, s.room_cls)]

    def instances(self):
        return self.last_seen_all()

    def instance_classes(self):  # the KB's label fusion, over the fake's sightings
        votes = {}
        for s in self.sightings:
            v = votes.setdefault(s.instance, {})
            v[s.cls] = v.get(s.cls, 0.0) + s.confidence
        return {i: max(sorted(v), key=v.__getitem__) for i, v in votes.items()}

    def last_seen_all(self):
        out, seen = [], set()
        for s in self.sightings:
            if s.instance not in seen:
                seen.add(s.instance)
                out.append(s)
        return out

    def known_tails(self, head, relation):
        return {t for h, r, t in self.facts if (h, r) == (head, relation)}

    def general_facts(self, sessions=None, sources=None):
        return sorted(self.facts)


class FakeLearner:
    def __init__(self, scores):
        self.scores = scores  # (anchor, relation) -> {entity: score}
        self.entities = sorted({a for a, _ in scores} | {e for d in scores.values() for e in d})
        self.relations = sorted({r for _, r in scores})

    def predict_tails(self, head, relation, k=5, candidates=None, known=None):
        d = self.scores.get((head, relation), {})
        if candidates is not None:
            d = {e: d.get(e, 0.1) for e in candidates}
        best = sorted(d, key=lambda e: -d[e])[:k]
        return [Prediction(e, d[e], (head, relation, e) in (known or set())) for e in best]

    def predict_heads(self, tail, relation, k=5, candidates=None, known=None):
        d = self.scores.get((tail, relation), {})
        best = sorted(d, key=lambda e: -d[e])[:k]
        return [Prediction(e, d[e], (e, relation, tail) in (known or set())) for e in best]

    def tail_probabilities(self, head, relation, candidates=None):  # the fake's scores are its belief
        return dict(self.scores.get((head, relation), {}))

    head_probabilities = tail_probabilities


MUG_2 = _sighting("mug_2", "mug.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r", "on", timedelta(hours=2))
MUG_1 = _sighting("mug_1", "mug.o", "drawer_1", "drawer.l", "bedroom_1", "bedroom.r", "in", timedelta(hours=18, minutes=29))
APPLE = _sighting("apple_1", "apple.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r", "on", timedelta(minutes=5))
LEARNER = FakeLearner({
    ("mug.o", "ObjInRoom"): {"kitchen.r": 0.91, "living_room.r": 0.40, "bathroom.r": 0.02},
    ("laptop.o", "ObjInRoom"): {"living_room.r": 0.8, "bedroom.r": 0.7, "bathroom.r": 0.1},
    ("countertop.l", "ObjOnLoc"): {"bread.o": 0.8, "mug.o": 0.7},
})


def _reasoner(sightings=(MUG_2, MUG_1, APPLE), facts=(("mug.o", "ObjInRoom", "kitchen.r"),), learner=LEARNER):
    return Reasoner(FakeKB(sightings, facts), learner, default_ontology(), now=lambda: NOW)


def test_specific_question_goes_to_experience_with_time_and_ago():
    a = _reasoner().answer("where is mug_2?")
    assert a.route == "experience"
    assert a.text == "I saw mug_2 on the kitchen countertop at 10:31 (2 hours ago)."


def test_class_question_tells_every_instance_newest_first():
    a = _reasoner().answer("where is the mug?")
    assert a.route == "experience" and [s.instance for s in a.facts] == ["mug_2", "mug_1"]
    assert "mug_1 in the bedroom drawer yesterday at 18:02 (18 hours ago)" in a.text


def test_specific_without_experience_falls_back_to_general_knowledge():
    a = _reasoner(sightings=()).answer("where is the mug?")
    assert a.route == "general"
    assert a.text.startswith("I have not seen a mug.")
    assert "kitchen (score 0.91)" in a.text and "living room (0.40)" in a.text


def test_general_question_tells_known_facts_and_predictions_apart():
    a = _reasoner().answer("where are mugs usually?")
    assert a.route == "general"
    assert a.facts == [("mug.o", "ObjInRoom", "kitchen.r")]
    assert [p.entity for p in a.predictions] == ["living_room.r"]  # bathroom is under min_score
    known, guess = a.text.split("I would also guess")
    assert "kitchen" in known and "living room" not in known and "living room (0.40)" in guess


def test_without_a_model_only_known_facts_are_told():
    a = _reasoner(learner=None).answer("where are laptops usually?")
    assert a.route == "general" and a.predictions == [] and "no trained model" in a.text


def test_what_is_on_a_location_now_and_usually():
    r = _reasoner()
    a = r.answer("what is on the counter?")
    assert a.route == "experience" and "apple_1 (12:26, 5 minutes ago)" in a.text and "mug_2" in a.text
    b = r.answer("what is usually on the countertop?")
    assert b.route == "general" and "breads (0.80)" in b.text


def test_seen_in_room_with_class_filter_and_time_window():
    r = _reasoner()
    today = r.answer("which mugs did you see in the kitchen today?")
    assert today.route == "experience" and [s.instance for s in today.facts] == ["mug_2"]
    assert "apple_1" not in today.text
    none = r.answer("which mugs did you see in the bedroom today?")
    assert none.facts == [] and "have not seen any mug in the bedroom today" in none.text
    yesterday = r.answer("what did you see in the bedroom yesterday?")
    assert [s.instance for s in yesterday.facts] == ["mug_1"]


def test_unparsable_question_gets_help_not_an_exception():
    a = _reasoner().answer("hello robot, how are you?")
    assert a.route == "help" and "where is the mug?" in a.text


def test_unknown_thing_is_said_plainly():
    a = _reasoner().answer("where is the toothbrush?")
    assert "toothbrush" in a.text and a.facts == [] and a.predictions == []


def test_the_reasoner_never_raises():
    class Broken(FakeKB):
        def last_seen(self, *args):
            raise RuntimeError("store is gone")

        instances = instance_classes = last_seen

    r = Reasoner(Broken(), LEARNER, default_ontology(), now=lambda: NOW)
    assert r.answer("where is the mug?").route == "help"
    rng = random.Random(0)
    vocab = "where what which is are the a mug mugs made of used for on in kitchen counter usually did you see " \
            "yesterday today _2 opposite happens ? ! , 7".split()
    rr = _reasoner()
    for _ in range(300):
        text = " ".join(rng.choice(vocab) for _ in range(rng.randint(0, 8)))
        assert rr.answer(text).route in ("experience", "general", "help")


# ---- the real in-memory KB ------------------------------------------------------------------------------------
@pytest.fixture
def kb():
    ont = default_ontology()
    k = KnowledgeBase.open(":memory:", ont)
    k.begin_session(1)
    for s in (MUG_2, MUG_1, APPLE):
        k.record_observation(Observation(s.instance, s.cls, s.location, s.location_cls, s.room, s.room_cls,
                                         s.relation, s.time, (0.0, 0.0, 0.9)))
    k.add_prior([("mug.o", "ObjInRoom", "kitchen.r"), ("apple.o", "ObjOnLoc", "countertop.l"),
                 ("mug.o", "HasMat", "ceramic.m")])
    k.add_fact(Fact("mug.o", "ObjInRoom", "living_room.r", "human-confirmed"))
    yield k
    k.close()


def test_real_kb_experience(kb):
    r = Reasoner(kb, None, kb.ontology, now=lambda: NOW)
    a = r.answer("where is mug_2?")
    assert a.route == "experience" and a.text == "I saw mug_2 on the kitchen countertop at 10:31 (2 hours ago)."
    b = r.answer("where is the mug?")
    assert [s.instance for s in b.facts] == ["mug_2", "mug_1"]
    c = r.answer("which mugs did you see in the kitchen today?")
    assert [s.instance for s in c.facts] == ["mug_2"]
    d = r.answer("what is on the counter?")
    assert {s.instance for s in d.facts} == {"mug_2", "apple_1"}
    e = r.answer("what did you see yesterday?")
    assert [s.instance for s in e.facts] == ["mug_1"]
    f = r.answer("how many mugs did you see?")
    assert f.text.startswith("I have seen 2 mugs:")


def test_real_kb_general_and_unseen(kb):
    r = Reasoner(kb, LEARNER, kb.ontology, now=lambda: NOW)
    a = r.answer("where is the laptop?")
    assert a.route == "general" and a.text.startswith("I have not seen a laptop.")
    b = r.answer("where are mugs usually?")
    assert set(t for _, _, t in b.facts) == {"kitchen.r", "living_room.r"}
    assert all(p.entity not in ("kitchen.r", "living_room.r") for p in b.predictions)
    c = r.answer("what is a mug made of?")
    assert c.facts == [("mug.o", "HasMat", "ceramic.m")] and "ceramic" in c.text
    d = r.answer("what is usually on the countertop?")
    assert ("apple.o", "ObjOnLoc", "countertop.l") in d.facts
    e = r.answer("where is mug_9?")
    assert e.route == "general" and "I have not seen mug_9" in e.text


def test_names_people_added_in_a_run_become_askable(kb):
    kb.ontology.add_entity("toothbrush", "Object")
    kb.add_fact(Fact("toothbrush.o", "ObjInRoom", "bathroom.r", "human-corrected"))
    fresh = default_ontology()  # e.g. bt-robot ask, which starts from the project's ontology
    assert "toothbrush.o" not in fresh.entities
    r = Reasoner(kb, None, fresh, now=lambda: NOW)
    a = r.answer("where are toothbrushes usually?")
    assert a.route == "general" and "bathroom" in a.text


def test_real_learner_predictions_are_scored_and_not_known(kb):
    from bt_robot.kge import ContinualLearner, KGEConfig
    from bt_robot.paths import THOR_U_DIR

    triples = [tuple(line.split("\t")) for line in (THOR_U_DIR / "train.tsv").read_text().splitlines()][:300]
    triples += [("mug.o", "ObjInRoom", "kitchen.r"), ("laptop.o", "ObjInRoom", "living_room.r")]
    lr = ContinualLearner(KGEConfig(dim=16, epochs=3, patience=3))
    lr.learn_session(triples)
    r = Reasoner(kb, lr, kb.ontology, now=lambda: NOW)
    a = r.answer("where are laptops usually?")
    assert a.route == "general" and a.predictions
    assert all(0.0 <= p.score <= 1.0 and not p.known and p.entity.endswith(".r") for p in a.predictions)
    assert sum(p.score for p in a.predictions) <= 1.0 + 1e-6  # shares of one belief, not per-triple sigmoids
    assert [p.score for p in a.predictions] == sorted((p.score for p in a.predictions), reverse=True)


def test_a_class_met_in_the_run_is_found_by_its_sightings(kb):
    fresh = default_ontology()
    r = Reasoner(kb, None, fresh, now=lambda: NOW)  # made before the robot met a toothbrush
    kb.ontology.add_entity("toothbrush", "Object")
    kb.record_observation(Observation("toothbrush_1", "toothbrush.o", "countertop_1", "countertop.l", "kitchen_1",
                                      "kitchen.r", "on", NOW - timedelta(minutes=30), (0.0, 0.0, 0.9)))
    a = r.answer("where is the toothbrush?")
    assert a.route == "experience" and "toothbrush_1 on the kitchen countertop at 12:01 (30 minutes ago)" in a.text


def test_seen_without_a_place_counts_instances():
    r = _reasoner()
    a = r.answer("how many mugs did you see?")
    assert a.route == "experience" and a.text.startswith("I have seen 2 mugs:")
    b = r.answer("what did you see yesterday?")
    assert [s.instance for s in b.facts] == ["mug_1"]
    c = r.answer("which cups did you see today?")
    assert c.facts == [] and c.text == "I did not see any cups today."


def test_seen_on_a_location_says_on():
    a = _reasoner().answer("what did you see on the countertop today?")
    assert a.text.startswith("On the countertop today I saw 2 things:")


def test_yes_no_where_questions_answer_yes_or_no():
    r = _reasoner()
    assert r.answer("is the mug in the kitchen?").text.startswith("Yes: I saw mug_2")
    assert r.answer("is mug_2 in the bathroom?").text.startswith("Not when I last saw it: I saw mug_2")
    q = parse_question("is the mug on the counter?", default_ontology())
    assert (q.asked_tail, q.asked_relation) == ("countertop.l", "ObjOnLoc")
    a = r.answer("is the laptop in the living room?")
    assert a.route == "general" and "probably yes (score 0.80)" in a.text
    b = r.answer("is the laptop in the bathroom?")
    assert "probably not (score 0.10; living room has 0.80)" in b.text
    c2 = r.answer("is the laptop in the bedroom?")  # as believed as the best answer, nearly: yes too
    assert "probably yes (score 0.70; living room has 0.80)" in c2.text
    c = _reasoner(sightings=()).answer("is the mug in the kitchen?")
    assert c.facts == [("mug.o", "ObjInRoom", "kitchen.r")] and "I know that a mug is usually in the kitchen" in c.text


def test_an_instance_is_taken_for_the_class_most_of_its_sightings_say():
    from dataclasses import replace as with_

    bread = _sighting("bread_1", "bread.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r", "on",
                      timedelta(hours=1))
    # the detector took the bread for a laptop once, last (confidence 0.7 against two sure sightings)
    wrong = with_(bread, cls="laptop.o", confidence=0.7, time=NOW - timedelta(minutes=1))
    laptop = _sighting("laptop_1", "laptop.o", "desk_1", "desk.l", "bedroom_1", "bedroom.r", "on", timedelta(hours=2))
    r = _reasoner(sightings=(bread, with_(bread, time=NOW - timedelta(hours=3)), wrong, laptop))
    a = r.answer("where is the laptop?")
    assert [s.instance for s in a.facts] == ["laptop_1"] and "bread_1" not in a.text
    assert "bread_1" in r.answer("where is the bread?").text
    assert "bread_1" not in r.answer("which laptops did you see in the kitchen?").text
    assert "bread_1" not in r.answer("how many laptops did you see?").text
    assert "bread_1" in r.answer("what is on the countertop?").text  # where it is, whatever it was taken for


def test_did_you_mean_offers_only_names_people_say_of_a_kind_the_question_takes():
    """"where does the guitar go?" once said "Did you mean puta?": the action put.a's key written
    without its dot, for a question about an object. A suggestion is a label (or alias) of an
    entity of a kind the question can take."""
    from bt_robot.language.questions import SUBJECT_KINDS
    from bt_robot.language.wording import suggestions

    ont = default_ontology()
    guitar = _reasoner().answer("where does the guitar go?")
    assert "guitar" in guitar.text and "puta" not in guitar.text and "Did you mean" not in guitar.text
    assert _reasoner().answer("where does the teapot go?").text.endswith("Did you mean pot?")
    said = {n for e in ont.entities.values() for n in (e.label, *e.aliases)}
    for word, form in (("guitar", "where"), ("teapot", "where"), ("puta", "where"), ("glas", "made_of"),
                       ("cleen", "state"), ("slise", "effect"), ("kitchn", "what_on")):
        kinds = SUBJECT_KINDS[form]
        for s in suggestions(word, ont, kinds):
            assert s != word and any(e.kind.suffix in kinds for e in ont.entities.values()
                                     if s in (e.label, *e.aliases) or s in _extra(e.key)), (word, s)
            assert s in said or any(s in _extra(k) for k in ont.entities), (word, s)
    assert "put" in suggestions("puta", ont, "a")  # of the right kind, the action is offered by its label


def _extra(key):
    from bt_robot.language.matching import EXTRA_ALIASES

    return EXTRA_ALIASES.get(key, ())


def test_ask_says_when_it_was_told_otherwise_or_is_unsure(tmp_path):
    """With a real KB: an answer the robot doubts, and one its own eyes contradict, are said as such."""
    from bt_robot.kb import QA, BeliefRow, KnowledgeBase, Observation

    kb = KnowledgeBase.open(tmp_path / "kb", default_ontology())
    try:
        kb.begin_session(1)
        kb.record_observation(Observation("keychain_1", "keychain.o", "shelf_1", "shelf.l", "living_room_1",
                                          "living_room.r", "on", NOW - timedelta(hours=1), (1.0, 2.0, 1.0)))
        qa = QA("q1", "Where is the keychain?", "open", NOW, "in the bowl", NOW, "ana", "corrected", 1,
                "keychain.o", "ObjInLoc", None, claims=(("bowl.l", True),))
        kb.record_answer(qa, beliefs=[BeliefRow("keychain.o", "ObjInLoc", "bowl.l", 0.62, "doubted", 1, 0, ("ana",)),
                                      BeliefRow("mug.o", "ObjUsedTo", "pour.a", 0.55, "doubted", 1, 1, ("ana", "bo"))])
        r = Reasoner(kb, LEARNER, default_ontology(), now=lambda: NOW)
        where = r.answer("where is the keychain?").text
        assert where.startswith("I was told that") and "bowl" in where and "(by ana)" in where
        assert "but i saw" in where.lower() and "shelf" in where
        used = r.answer("what is a mug used for?").text
        assert "I was told that" in used and "not sure yet (belief 0.55)" in used and "ana and bo" in used
        yes_no = r.answer("is a mug used to pour?").text
        assert "not sure yet" in yes_no
    finally:
        kb.close()
