"""A tail a person names that the embedding ranks far down is its own belief group, ``unlikely``
(bt_robot.tree.estimates.unlikely, ``[belief] plausible_share``): a slip of the tongue mostly
names such a tail, a true answer mostly does not."""

from bt_robot.belief import BeliefConfig
from bt_robot.tree.believing import Beliefs
from bt_robot.tree.estimates import candidates, named_rank, unlikely
from bt_robot.vocabulary import Group

from .conftest import tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def test_the_rank_is_filtered_and_counts_the_range_the_embedding_knows(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    rel = ctx.ontology.relation("ObjOnLoc")
    cands = candidates(ctx, rel)
    probs = ctx.learner.tail_probabilities("mug.o", rel.name, candidates=cands)
    order = sorted(cands, key=lambda c: -probs[c])
    last = order[-1]
    assert named_rank(ctx, "mug.o", rel, last, set()) == (len(cands), len(cands))
    assert named_rank(ctx, "mug.o", rel, order[0], set()) == (1, len(cands))
    # the known tails are left out (filtered), the named one kept even when it is known
    known = set(order[:3])
    assert named_rank(ctx, "mug.o", rel, last, known) == (len(cands) - 3, len(cands) - 3)
    assert named_rank(ctx, "mug.o", rel, order[1], known) == (1, len(cands) - 2)
    assert named_rank(ctx, "mug.o", rel, "not-a-thing.l", set()) is None
    assert unlikely(ctx, "mug.o", rel, last, set(), 0.2)
    assert not unlikely(ctx, "mug.o", rel, order[0], set(), 0.2)
    assert not unlikely(ctx, "mug.o", rel, last, set(), 0.0)  # off
    assert not unlikely(ctx, "mug.o", rel, "not-a-thing.l", set(), 0.2)  # cannot rank it: no say


def _ask_what_the_mug_is_made_of(make_robot, named_rank_of: int, share: float):
    """An open question asked at once about the mug's material, answered with the material the
    embedding ranks ``named_rank_of`` (1: first), with the belief model on."""
    human = ScriptedHuman([])
    ctx, tree, _ = make_robot(FakeWorld([mug_on_counter()]), human, relation_rule="gain", ask_open_first=True,
                              facts_per_session=50)
    ctx.beliefs = Beliefs(BeliefConfig(plausible_share=share))
    for rel in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o")):
        ctx.memory.worth.opened[(rel.name, False)] = [10, 1]
    ctx.memory.worth.opened[("HasMat", False)] = [10, 9]
    for g in (Group.EXPERIENCE, Group.EMBEDDING, Group.UNTRAINED):
        ctx.memory.worth.guessed[g] = [10, 0]
    rel = ctx.ontology.relation("HasMat")
    cands = candidates(ctx, rel)
    probs = ctx.learner.tail_probabilities("mug.o", rel.name, candidates=cands)
    material = sorted(cands, key=lambda c: -probs[c])[named_rank_of - 1]
    human.answers = [ctx.ontology.label(material), "nothing else"]
    tick_until(ctx, tree, lambda: len(human.asked) >= 1 and ctx.kb.answers(), limit=4000)
    assert human.asked[0].relation == "HasMat"
    return ctx, ("mug.o", "HasMat", material)


def test_a_named_tail_ranked_far_down_is_doubted_and_one_ranked_first_is_held(make_robot):
    ctx, low = _ask_what_the_mug_is_made_of(make_robot, named_rank_of=10, share=0.2)
    qa = ctx.kb.answers()[0]
    assert qa.named_group == Group.UNLIKELY
    assert ctx.beliefs.model.claims_on(low)[0].group == Group.UNLIKELY
    assert ctx.beliefs.status_of(low) == "doubted"  # asked again before it is held
    assert low[2] not in ctx.kb.known_tails(*low[:2])

    ctx, top = _ask_what_the_mug_is_made_of(make_robot, named_rank_of=1, share=0.2)
    qa = ctx.kb.answers()[0]
    assert qa.named_group == Group.OPEN_FIRST
    assert ctx.beliefs.status_of(top) == "held" and top[2] in ctx.kb.known_tails(*top[:2])


def test_with_the_check_off_a_named_tail_keeps_its_group(make_robot):
    ctx, low = _ask_what_the_mug_is_made_of(make_robot, named_rank_of=10, share=0.0)
    assert ctx.kb.answers()[0].named_group == Group.OPEN_FIRST
    assert ctx.beliefs.model.claims_on(low)[0].group == Group.OPEN_FIRST
