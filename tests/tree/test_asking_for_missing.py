"""Issue 20 part 1, "Ask for what is missing": no yes/no guess whose answer the robot holds, open
questions that say what the robot knows, and what the person says to them."""

from bt_robot.kb import Fact
from bt_robot.tree import phases

from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def _guesses(ctx, n: int = 40):
    det = mug_on_counter()
    out = []
    for i in range(n):
        g = phases.guess(ctx, det, f"mug_1@{i}")
        if g is None:
            break
        out.append((g.head, g.relation, g.tail))
        ctx.rejected.add((g.head, g.relation, g.tail))  # as if the person said no
    return out


def test_a_guess_whose_triple_is_held_is_never_asked_even_where_the_open_tails_leak_it(make_robot, monkeypatch):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    held = [("mug.o", "ObjUsedTo", "pour.a"), ("mug.o", "HasMat", "glass.m"), ("mug.o", "ObjInRoom", "kitchen.r")]
    ctx.kb.add_facts(Fact(h, r, t, "prior", session=0) for h, r, t in held)
    # a leak in the open tails (they list every candidate, held ones too): the guard still holds
    monkeypatch.setattr(phases, "open_tails", lambda c, h, r, known=None: [
        t for t in phases.candidates(c, r) if (h, r.name, t) not in c.rejected])
    asked = _guesses(ctx)
    assert asked and not set(asked) & set(held)
    assert all(phases.answer_held(ctx, *t) for t in held)


def test_a_guess_whose_head_and_relation_is_closed_is_never_asked(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    ctx.complete.add(("mug.o", "ObjUsedTo"))
    ctx.unanswerable.add(("mug.o", "HasMat"))
    asked = _guesses(ctx)
    assert asked and not {r for _, r, _ in asked} & {"ObjUsedTo", "HasMat"}
    assert phases.answer_held(ctx, "mug.o", "ObjUsedTo", "drink.a")  # closed: any tail
    assert not phases.answer_held(ctx, "mug.o", "ObjCanBe", "wash.a")


def test_the_open_question_after_a_no_says_the_tails_the_robot_knows(make_robot):
    from .conftest import tick_until

    ctx, tree, _ = make_robot(FakeWorld([mug_on_counter()] * 6), ScriptedHuman(["no", "I don't know"] * 6))
    onto = ctx.ontology
    for rel in onto.relations_with_domain(onto.kind_of("mug.o")):  # one known tail of every relation
        tail = next(e.key for e in onto.entities_of_kind(rel.range) if e.key != "mug.o")
        ctx.kb.add_fact(Fact("mug.o", rel.name, tail, "prior", session=0))
    tick_until(ctx, tree, lambda: sum(q.kind == "open" for q in ctx.human.asked) >= 2, limit=4000)
    opens = [q for q in ctx.human.asked if q.kind == "open"]
    for q in opens:
        assert q.known and set(q.known) == ctx.kb.known_tails(q.head, q.relation)
        assert q.text.startswith(("Besides", "Where else", "What else", "Which other"))


def test_anything_else_follows_a_new_tail_again_after_each_new_one_and_is_a_question(make_robot):
    from bt_robot.tree import context as K
    from bt_robot.tree.dialogue import DialogueMemory

    from .conftest import memory_state, tick_until

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]),
                               ScriptedHuman(["no", "the bedroom", "the bathroom", "nothing else"]),
                               facts_per_session=5)  # no training session between the answers
    tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 4 and bb.get(K.OUTCOME) == "unknown", limit=4000)
    yes_no, open_, more1, more2 = ctx.human.asked[:4]
    assert (more1.text, more2.text) == ("Anything else?", "Anything else?")
    assert more1.relation == more2.relation == yes_no.relation
    assert set(more2.known) - set(more1.known)  # the tail named to the first is left out of the second
    rows = [qa for qa in ctx.kb.answers() if qa.question_id.startswith("m")]
    assert len(rows) == 2 and [qa.outcome for qa in rows] == ["corrected", "unknown"]  # each a row of qa.jsonl
    assert ctx.memory.follow_ups == 2 and ctx.memory.follow_ups_new == 1
    assert (yes_no.head, yes_no.relation) in ctx.unanswerable  # "nothing else": closed
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)  # a resume: the same


def test_anything_else_is_not_asked_once_it_stops_paying(make_robot):
    from bt_robot.tree import context as K

    from .conftest import tick_until

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "the bedroom", "the bathroom"]))
    ctx.memory.follow_ups, ctx.memory.follow_ups_new = 8, 1  # (1 + 1) / (8 + 2) = 0.2 < 0.25
    assert not ctx.memory.follow_up_pays()
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "corrected", limit=4000)
    for _ in range(40):
        tree.tick()
    assert all(q.text != "Anything else?" for q in ctx.human.asked)
    ctx.memory.follow_ups_new = 2  # 3 / 10 pays again
    assert ctx.memory.follow_up_pays()


def test_an_answer_listing_several_tails_stores_each_with_its_provenance_and_a_resume_rebuilds_the_memory(make_robot):
    from bt_robot.tree import context as K
    from bt_robot.tree.dialogue import DialogueMemory

    from .conftest import memory_state, tick_until

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]),
                               ScriptedHuman(["no", "the bedroom and the bathroom", "nothing else"]),
                               facts_per_session=5)
    said = []
    ctx.say = said.append
    tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 3 and bb.get(K.OUTCOME) == "unknown", limit=4000)
    yes_no, open_, more = ctx.human.asked[:3]
    got = {(f.tail, f.question_id, f.source) for f in ctx.kb.confirmed_in_session(1)}
    assert {t for t, _, _ in got} == {"bedroom.r", "bathroom.r"}
    assert {q for _, q, _ in got} == {open_.id} and {s for _, _, s in got} == {"human-corrected"}
    assert bb.get(K.NEW_FACTS) == 2
    assert any("bedroom" in s and "bathroom" in s and s.count("OK:") == 2 for s in said)  # both said back
    (qa,) = [a for a in ctx.kb.answers() if a.question_id == open_.id]  # one answer, one row
    assert {t for t, holds in qa.claims if holds} == {"bedroom.r", "bathroom.r"}
    assert {"bedroom.r", "bathroom.r"} <= set(more.known)  # "Anything else?" leaves both out
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)
    from bt_robot.integrity import check_kb

    res = check_kb(ctx.kb)  # one answer that produced two facts is whole (bt-robot check, a resume)
    assert res.ok, res.problems


def test_an_open_question_names_at_most_besides_at_most_tails_this_homes_first(make_robot):
    ctx, tree, _ = make_robot(FakeWorld([mug_on_counter()] * 6), ScriptedHuman(["no", "I don't know"] * 6),
                              besides_at_most=3)
    onto = ctx.ontology
    places = sorted(e.key for e in onto.entities_of_kind(onto.relation("ObjOnLoc").range))[:6]
    ctx.kb.add_facts(Fact("mug.o", "ObjOnLoc", t, "prior", session=0) for t in places[:5])
    ctx.kb.add_fact(Fact("mug.o", "ObjOnLoc", places[5], "human-corrected", session=1, person="ana"))
    said, more = phases.said_known(ctx, "mug.o", "ObjOnLoc")
    assert len(said) == 3 and more == 3
    assert said[0] == places[5]  # what this home's people said comes first
    probs = ctx.learner.tail_probabilities("mug.o", "ObjOnLoc", candidates=places[:5])
    best = sorted(places[:5], key=lambda t: (-probs[t], t))[:2]
    assert set(said[1:]) == set(best)  # then the embedding's likeliest
    from bt_robot.hri import make_open

    q = make_open("mug.o", "ObjOnLoc", onto, known=said, more=more)
    assert set(q.known) == set(said)  # the person is told only these
    assert q.text.endswith("and 3 more?"), q.text
    # few tails: every one, as with no cap
    ctx.config.besides_at_most = 10
    assert phases.said_known(ctx, "mug.o", "ObjOnLoc") == (tuple(ctx.kb.known_tails("mug.o", "ObjOnLoc")), 0)



def test_the_simulated_person_may_name_a_tail_the_robot_knows_but_did_not_say():
    from bt_robot.hri import HouseholdTruth, SimulatedHuman, make_open
    from bt_robot.ontology import default_ontology

    onto = default_ontology()
    scene = [("mug_2", "mug.o", "countertop_1", "countertop.l", "on", "kitchen_1", "kitchen.r"),
             ("mug_3", "mug.o", "shelf_1", "shelf.l", "on", "living_room_1", "living_room.r")]
    truth = HouseholdTruth.from_scene_facts(scene)
    named = set()
    for seed in range(40):
        p = SimulatedHuman(truth, onto, seed=seed)
        # the robot knows both places and says only the countertop (and 1 more)
        a = p.answer_for(make_open("mug.o", "ObjOnLoc", onto, known=("countertop.l",), more=1))
        named.add(a.entity)
    assert "shelf.l" in named and "countertop.l" not in named


def test_a_run_with_besides_at_most_names_no_more_than_that_in_any_question(tmp_path):
    # the real run (simulated person, seed 0, one session): every question's list of known
    # tails is at most 3 long, and where the robot knew more it says how many more
    import json
    import re

    from bt_robot.cli import main

    cfg = tmp_path / "cap.toml"
    cfg.write_text("[run]\nbesides_at_most = 3\n")
    assert main(["run", "--no-render", "--seed", "0", "--sessions", "1", "--config", str(cfg),
                 "--run-dir", str(tmp_path / "run")]) == 0
    texts = [json.loads(line)["question"] for line in (tmp_path / "run" / "qa.jsonl").read_text().splitlines()]
    capped = [t for t in texts if re.search(r" and \d+ more\b", t)]
    assert capped  # seed 0's first question knew 23 things a towel is used on
    for t in texts:
        listed = re.search(r"[Bb]esides (.*?)(?:,? what| it,|\?)", t)
        if listed:
            names = re.sub(r" and \d+ more$", "", listed.group(1))
            assert len(re.split(r", | and ", names)) <= 3, t
