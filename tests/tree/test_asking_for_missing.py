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
