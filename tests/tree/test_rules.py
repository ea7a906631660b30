"""Every registered relation rule runs in a real tree, and each chooses as its docstring says."""

import pytest

from bt_robot.tree.rules import RELATION_RULES, Option, describe

from .conftest import tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


@pytest.mark.parametrize("name", sorted(RELATION_RULES))
def test_every_registered_rule_asks_a_relation_the_class_can_have(make_robot, name):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "I don't know"] * 3),
                               relation_rule=name)
    tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 3, limit=4000)
    fitting = {r.name for r in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o"))}
    assert all(q.head == "mug.o" and q.relation in fitting for q in ctx.human.asked)
    assert describe(name)  # its one line for --help and the docs


def _options(ctx, names):
    return [Option(ctx.ontology.relation(n), set(), ["x.o"]) for n in names]


def test_least_asked_prefers_the_relation_asked_least_over_every_class(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    ctx.asked.update({("cup.o", "HasMat"): 3, ("plate.o", "HasMat"): 1, ("cup.o", "ObjUsedTo"): 2})
    pick = RELATION_RULES["least_asked"](ctx, "mug.o", None, _options(ctx, ["HasMat", "ObjUsedTo", "ObjCanBe"]))
    assert pick.relation.name == "ObjCanBe"
    ctx.asked[("cup.o", "ObjCanBe")] = 5
    pick = RELATION_RULES["least_asked"](ctx, "mug.o", None, _options(ctx, ["HasMat", "ObjUsedTo", "ObjCanBe"]))
    assert pick.relation.name == "ObjUsedTo"  # 2 < 4 (HasMat) < 5


def test_least_known_counts_known_tails_and_questions_asked_about_the_class(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    opts = [Option(ctx.ontology.relation("HasMat"), {"glass.m"}, ["metal.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), set(), ["pour.a"])]
    assert RELATION_RULES["least_known"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"
    ctx.asked[("mug.o", "ObjUsedTo")] = 2
    assert RELATION_RULES["least_known"](ctx, "mug.o", None, opts).relation.name == "HasMat"


def test_open_entropy_counts_the_belief_left_to_the_open_tails_and_its_spread():
    import math

    from bt_robot.tree.rules import open_entropy

    spread = {"a": 0.25, "b": 0.25, "c": 0.25, "d": 0.25}
    assert math.isclose(open_entropy(spread, ["b", "c", "d"]), 0.75 * math.log(4))
    assert open_entropy(spread, ["b", "c", "d"]) > open_entropy(spread, ["b"])  # more open tails to learn
    peaked = {"a": 0.97, "b": 0.01, "c": 0.01, "d": 0.01}  # the known tail takes the belief
    assert open_entropy(peaked, ["b", "c", "d"]) < open_entropy(spread, ["b", "c", "d"]) / 3
    assert open_entropy({"a": 1.0}, ["a"]) == 0.0  # a sure answer teaches nothing


def test_uncertain_asks_where_the_embedding_leaves_most_belief_spread_over_open_tails(make_robot, monkeypatch):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    opts = [Option(ctx.ontology.relation("HasMat"), {"glass.m"}, ["metal.m", "wood.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), {"pour.a"}, ["drink.a", "stow.a"])]
    dists = {"HasMat": {"glass.m": 0.2, "metal.m": 0.4, "wood.m": 0.4},  # open tails: 0.8 of the belief, spread
             "ObjUsedTo": {"pour.a": 0.9, "drink.a": 0.05, "stow.a": 0.05}}  # the known tail is all but certain
    monkeypatch.setattr(ctx.learner, "tail_probabilities", lambda h, r, candidates=None: dists[r])
    assert RELATION_RULES["uncertain"](ctx, "mug.o", None, opts).relation.name == "HasMat"
    dists["HasMat"] = {"glass.m": 0.9, "metal.m": 0.05, "wood.m": 0.05}
    dists["ObjUsedTo"] = {"pour.a": 0.2, "drink.a": 0.4, "stow.a": 0.4}
    assert RELATION_RULES["uncertain"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"


def test_the_oracle_bound_asks_only_where_the_simulated_person_knows_a_new_tail(make_robot):
    from bt_robot.hri.truth import HouseholdTruth

    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    opts = [Option(ctx.ontology.relation("HasMat"), {"glass.m"}, ["metal.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), set(), ["pour.a"])]
    ctx.human.truth = HouseholdTruth.from_triples([("mug.o", "HasMat", "glass.m"), ("mug.o", "ObjUsedTo", "drink.a")])
    pick = RELATION_RULES["oracle"](ctx, "mug.o", None, opts)
    assert pick.relation.name == "ObjUsedTo" and pick.ask is not None and pick.ask.value == 1.0
    ctx.human.truth = HouseholdTruth.from_triples([("mug.o", "HasMat", "glass.m")])  # nothing new anywhere
    assert all(RELATION_RULES["oracle"](ctx, "mug.o", None, [o]).ask.value == 0.0 for o in opts)


def test_informative_weighs_the_gain_rules_worth_by_what_the_answer_should_teach(make_robot, monkeypatch):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]), relation_rule="informative")
    opts = [Option(ctx.ontology.relation("HasMat"), {"glass.m"}, ["metal.m", "wood.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), {"pour.a"}, ["drink.a", "stow.a"])]
    worth = ctx.memory.worth
    worth.opened[("HasMat", True)] = [10, 5]  # the same new facts a question: the entropy decides
    worth.opened[("ObjUsedTo", True)] = [10, 5]
    dists = {"HasMat": {"glass.m": 0.2, "metal.m": 0.4, "wood.m": 0.4},  # entropy share 0.67
             "ObjUsedTo": {"pour.a": 0.6, "drink.a": 0.2, "stow.a": 0.2}}  # 0.59
    monkeypatch.setattr(ctx.learner, "tail_probabilities", lambda h, r, candidates=None: dists[r])
    pick = RELATION_RULES["informative"](ctx, "mug.o", None, opts)
    assert pick.relation.name == "HasMat" and pick.ask is not None
    assert pick.ask.value == pytest.approx(RELATION_RULES["gain"](ctx, "mug.o", None, opts[:1]).ask.value)  # asked as gain would
    worth.opened[("ObjUsedTo", True)] = [10, 10]  # far more new facts there: it outweighs the entropy
    assert RELATION_RULES["informative"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"
    ctx.config.teach_weight = 0.0  # the entropy weighs nothing: the gain rule's choice
    worth.opened[("ObjUsedTo", True)] = [10, 6]
    assert RELATION_RULES["informative"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"
