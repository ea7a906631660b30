"""The belief model: Dawid-Skene EM with the robot's evidence as each triple's prior."""

import random

import pytest

from bt_robot.belief import BeliefConfig, BeliefModel, Claim
from bt_robot.errors import UserError


def simulate(people: dict[str, float], n: int = 300, rate: float = 0.25, asks: int = 1, seed: int = 0):
    """n guessed triples, a share ``rate`` true; each person answers each one ``asks`` times,
    wrong with their error rate."""
    rng = random.Random(seed)
    model, truth = BeliefModel(), {}
    for i in range(n):
        t = (f"h{i}.o", "ObjUsedTo", "pour.a")
        truth[t] = rng.random() < rate
        for person, err in people.items():
            for _ in range(asks):
                model.add(Claim(t, person, truth[t] != (rng.random() < err), "embedding"), fit=False)
    model.fit()
    return model, truth


def test_reliabilities_are_estimated_and_ordered():
    model, _ = simulate({"ana": 0.02, "bo": 0.15, "cy": 0.35})
    acc = {r.person: r.accuracy for r in model.reliabilities()}
    assert acc["ana"] > acc["bo"] > acc["cy"]
    assert abs(acc["ana"] - 0.98) < 0.06 and abs(acc["cy"] - 0.65) < 0.08


def test_three_people_outvote_one_liar():
    for seed in range(3):  # a share of true guesses as the embedding group's prior says (0.2)
        model, truth = simulate({"ana": 0.05, "bo": 0.05, "cy": 0.4}, rate=0.2, seed=seed)  # cy: wrong 2 times in 5

        def said(t, person):
            return next(c.holds for c in model.claims_on(t) if c.person == person)

        lies = [t for t, v in truth.items() if said(t, "cy") != v]
        outvoted = [t for t in lies if said(t, "ana") == said(t, "bo") == truth[t]]  # the two others told the truth
        assert len(outvoted) > 60
        assert all((model.belief(t) > 0.5) == truth[t] for t in outvoted)  # believed against the liar, every time
        majority = sum((sum(c.holds for c in model.claims_on(t)) >= 2) != v for t, v in truth.items())
        wrong = sum((model.belief(t) > 0.5) != v for t, v in truth.items())
        assert wrong <= majority < len(lies) / 4  # as good as a vote of three, far better than the liar alone
        acc = {r.person: r.accuracy for r in model.reliabilities()}
        assert acc["cy"] < min(acc["ana"], acc["bo"]) - 0.2  # and the liar is known as one


def test_a_person_who_says_yes_to_everything_is_not_believed():
    model = BeliefModel()
    for i in range(20):  # the reliability prior (16:1) takes about 20 answers to find him out
        model.add(Claim((f"x{i}.o", "ObjUsedTo", "pour.a"), "polite", True, "embedding"), fit=False)
    model.fit()
    assert model.reliability("polite").specificity < 0.6
    assert all(model.status((f"x{i}.o", "ObjUsedTo", "pour.a"), held=False) != "held" for i in range(20))


def test_one_yes_from_a_reliable_person_holds_a_sighting_but_not_a_weak_guess():
    model = BeliefModel()
    model.add(Claim(("mug.o", "ObjInRoom", "kitchen.r"), "ana", True, "experience"))
    model.add(Claim(("mug.o", "ObjUsedTo", "pour.a"), "ana", True, "embedding"))
    assert model.status(("mug.o", "ObjInRoom", "kitchen.r"), held=False) == "held"
    assert model.status(("mug.o", "ObjUsedTo", "pour.a"), held=False) == "doubted"
    assert model.open_question(("mug.o", "ObjUsedTo", "pour.a"))
    model.add(Claim(("mug.o", "ObjUsedTo", "pour.a"), "bo", True, "verify"))
    model.add(Claim(("mug.o", "ObjUsedTo", "pour.a"), "ana", True, "verify"))
    assert model.status(("mug.o", "ObjUsedTo", "pour.a"), held=False) == "held"


def test_a_hedged_yes_weighs_less():
    a, b = BeliefModel(), BeliefModel()
    a.add(Claim(("mug.o", "ObjUsedTo", "pour.a"), "ana", True, "embedding"))
    b.add(Claim(("mug.o", "ObjUsedTo", "pour.a"), "ana", True, "embedding", weight=0.5))
    assert b.belief(("mug.o", "ObjUsedTo", "pour.a")) < a.belief(("mug.o", "ObjUsedTo", "pour.a"))


def test_gold_triples_measure_the_person_and_stay_true():
    model = BeliefModel()
    gold = [(f"g{i}.o", "HasMat", "glass.m") for i in range(30)]
    model.set_gold(gold)
    for t in gold:  # a person who denies what the robot firmly knows
        model.add(Claim(t, "contrarian", False, "open"), fit=False)
    model.add(Claim(("mug.o", "HasMat", "metal.m"), "contrarian", False, "open"))
    model.add(Claim(("cup.o", "HasMat", "metal.m"), "fair", False, "open"))
    assert model.belief(gold[0]) == 1.0
    assert model.reliability("contrarian").sensitivity < 0.4
    # a "no" from one who says no to what is true carries less than a fair person's "no"
    assert model.belief(("mug.o", "HasMat", "metal.m")) > model.belief(("cup.o", "HasMat", "metal.m")) + 0.1


def test_a_held_triple_is_retracted_when_the_evidence_turns():
    model = BeliefModel()
    t = ("mug.o", "ObjInRoom", "bathroom.r")
    model.add(Claim(t, "ana", True, "experience"))
    assert model.status(t, held=False) == "held"
    for person in ("bo", "cy", "di"):
        model.add(Claim(t, person, False, "verify"))
    assert model.status(t, held=True) == "retracted"


def test_bad_settings_say_what_is_wrong():
    with pytest.raises(UserError, match="reject"):
        BeliefConfig(accept=0.4, retract=0.5).check()
    with pytest.raises(UserError, match="belief group"):
        BeliefModel().add(Claim(("a.o", "HasMat", "b.m"), "p", True, "nonsense"))


def test_agrees_with_crowd_kits_dawid_skene_on_the_same_answers():
    """With one group and its rate estimated (Dawid-Skene's class prior), the labels are mostly
    crowd-kit's (a reference implementation; they differ at near-ties, where the Beta priors
    decide) and at least as often right."""
    pd = pytest.importorskip("pandas")
    aggregation = pytest.importorskip("crowdkit.aggregation")
    cfg = BeliefConfig(estimate_rates=True, reliability_prior=(1.0, 1.0))
    cfg.group_prior = {**cfg.group_prior, "embedding": (1.0, 1.0)}
    rng = random.Random(1)
    model, truth = BeliefModel(cfg), {}
    rows = []
    for i in range(200):
        t = (f"h{i}.o", "ObjUsedTo", "pour.a")
        truth[t] = rng.random() < 0.4
        for person, err in (("ana", 0.1), ("bo", 0.2), ("cy", 0.3)):
            says = truth[t] != (rng.random() < err)
            model.add(Claim(t, person, says, "embedding"), fit=False)
            rows.append({"task": t[0], "worker": person, "label": int(says)})
    model.fit()
    theirs = aggregation.DawidSkene(n_iter=100).fit_predict(pd.DataFrame(rows))
    ours = {t[0]: int(model.belief(t) > 0.5) for t in truth}
    agree = sum(int(theirs[k]) == v for k, v in ours.items()) / len(ours)
    right = sum(ours[t[0]] == int(v) for t, v in truth.items())
    right_theirs = sum(int(theirs[t[0]]) == int(v) for t, v in truth.items())
    assert agree >= 0.9 and right >= right_theirs - 4


def _names_right_but_unexpected(cfg: BeliefConfig) -> BeliefModel:
    """One error-free person: 40 tails named once, each in a named group whose prior rate (0.2)
    is far below the truth, 10 nos to guesses, and 5 named tails checked (asked again: yes)."""
    model = BeliefModel(cfg)
    for i in range(40):
        model.add(Claim((f"h{i}.o", "ObjUsedTo", "pour.a"), "ana", True, "unlikely"), fit=False)
    for i in range(10):
        model.add(Claim((f"n{i}.o", "ObjUsedTo", "pour.a"), "ana", False, "embedding"), fit=False)
    for i in range(5):
        model.add(Claim((f"h{i}.o", "ObjUsedTo", "pour.a"), "ana", True, "verify"), fit=False)
    model.fit()
    return model


def test_lone_named_tails_do_not_blame_a_person_for_a_prior_rate_that_is_off():
    blamed = _names_right_but_unexpected(BeliefConfig(reliability_from="all")).reliability("ana")
    asked = _names_right_but_unexpected(BeliefConfig()).reliability("ana")  # the default
    # with every answer measuring her, her many named tails of a 0.2-rate group read as false
    # ones she said hold; with the lone named tails left out, her nos and checks measure her
    assert blamed.specificity < 0.6
    assert asked.specificity > 0.85 and asked.sensitivity > 0.85
    assert asked.answers == blamed.answers == 55


def test_a_yes_sayer_is_found_out_when_lone_named_tails_measure_nobody():
    model = BeliefModel(BeliefConfig(reliability_from="asked"))
    for i in range(20):  # yeses to guesses are answers to what the robot asked: they measure him
        model.add(Claim((f"x{i}.o", "ObjUsedTo", "pour.a"), "polite", True, "embedding"), fit=False)
    model.fit()
    assert model.reliability("polite").specificity < 0.6


def test_estimated_rates_leave_the_named_groups_at_their_prior():
    cfg = BeliefConfig(estimate_rates=True)
    model = BeliefModel(cfg)
    for i in range(30):
        model.add(Claim((f"h{i}.o", "ObjUsedTo", "pour.a"), "ana", True, "open"), fit=False)
        model.add(Claim((f"g{i}.o", "ObjUsedTo", "pour.a"), "ana", True, "embedding"), fit=False)
    model.fit()
    a, b = cfg.group_prior["open"]
    assert model.base_rate("open") == pytest.approx(a / (a + b))  # every claim says "holds": no say
    e_a, e_b = cfg.group_prior["embedding"]
    assert model.base_rate("embedding") > e_a / (e_a + e_b)  # 30 yeses of 30 move it


def test_the_new_settings_are_checked():
    with pytest.raises(UserError, match="reliability_from"):
        BeliefConfig(reliability_from="checked").check()
    with pytest.raises(UserError, match="plausible_share"):
        BeliefConfig(plausible_share=1.0).check()


def test_learned_hedges_believe_a_person_whose_hedges_are_as_right_as_her_plain_answers():
    from bt_robot.belief import hedge_weight

    gold = [(f"g{i}.o", "HasMat", "glass.m") for i in range(12)]
    model = BeliefModel()
    model.set_gold(gold)
    for i, t in enumerate(gold):  # right about what the robot knows, hedged or not
        model.add(Claim(t, "ana", True, "open", hedged=i % 2 == 0), fit=False)
    plain, hedged = ("mug.o", "ObjUsedTo", "pour.a"), ("cup.o", "ObjUsedTo", "pour.a")
    model.add(Claim(plain, "ana", True, "open"), fit=False)
    model.add(Claim(hedged, "ana", True, "open", hedged=True))
    assert model.belief(hedged) == pytest.approx(model.belief(plain), abs=0.01)
    assert model.status(hedged, held=False) == "held"
    # the fixed weight instead: the same hedged answer is doubted
    weighed = BeliefModel(BeliefConfig(hedges="weight"))
    weighed.set_gold(gold)
    for c in model.claims:
        weighed.add(Claim(c.triple, c.person, c.holds, c.group, hedge_weight(c.hedged, weighed.config),
                          hedged=c.hedged), fit=False)
    weighed.fit()
    assert weighed.belief(hedged) < model.belief(hedged) - 0.02
    assert hedge_weight(True, BeliefConfig()) == 1.0 and hedge_weight(True, BeliefConfig(hedges="weight")) == 0.5


def test_learned_hedges_weigh_less_for_a_person_whose_hedges_are_often_wrong():
    gold = [(f"g{i}.o", "HasMat", "glass.m") for i in range(24)]
    model = BeliefModel()
    model.set_gold(gold)
    for i, t in enumerate(gold):  # plain answers right; hedged ones wrong one time in two
        hedged = i % 2 == 0
        model.add(Claim(t, "bo", not (hedged and i % 4 == 0), "open", hedged=hedged), fit=False)
    plain, hedged = ("mug.o", "ObjUsedTo", "pour.a"), ("cup.o", "ObjUsedTo", "pour.a")
    model.add(Claim(plain, "bo", True, "embedding"), fit=False)
    model.add(Claim(hedged, "bo", True, "embedding", hedged=True))
    assert model.belief(hedged) < model.belief(plain) - 0.05


def test_the_hedges_setting_is_checked():
    from bt_robot.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="hedges"):
        BeliefConfig(hedges="ignored").check()
    with pytest.raises(UserError, match="hedge_prior"):
        BeliefConfig(hedge_prior=0.0).check()


def _right_about_the_implausible(cfg: BeliefConfig) -> BeliefModel:
    """An error-free person: right about what the robot knows (gold), a no to three false guesses,
    and 20 tails the embedding found implausible (group "unlikely"), each named and then
    confirmed when asked again: all true."""
    gold = [(f"g{i}.o", "HasMat", "glass.m") for i in range(6)]
    model = BeliefModel(cfg)
    model.set_gold(gold)
    for t in gold:
        model.add(Claim(t, "ana", True, "open"), fit=False)
    for i in range(3):
        model.add(Claim((f"n{i}.o", "ObjUsedTo", "pour.a"), "ana", False, "embedding"), fit=False)
    for i in range(20):
        t = (f"u{i}.o", "ObjUsedTo", "pour.a")
        model.add(Claim(t, "ana", True, "unlikely"), fit=False)
        model.add(Claim(t, "ana", True, "verify"), fit=False)
    model.fit()
    return model


def test_a_person_right_about_what_the_embedding_found_implausible_is_not_taken_for_a_yes_sayer():
    """Found in session 11: with the unlikely group's rate fixed at its prior (0.2), confirming
    such tails read as a yes-sayer's habit; her specificity fell (0.1-0.3 in the real runs), and
    her held facts were retracted. Estimated from the tails asked again, the rate follows her."""
    fixed = _right_about_the_implausible(BeliefConfig(estimate_named=()))
    est = _right_about_the_implausible(BeliefConfig())  # the default: unlikely, contradicted estimated
    assert fixed.reliability("ana").specificity < 0.6
    assert est.reliability("ana").specificity > 0.8
    assert est.base_rate("unlikely") > 0.5 and fixed.base_rate("unlikely") == pytest.approx(0.2)
    tails = [(f"u{i}.o", "ObjUsedTo", "pour.a") for i in range(20)]
    assert all(est.status(t, held=False) == "held" for t in tails)
    assert not any(fixed.status(t, held=False) == "held" for t in tails)


def test_a_yes_sayer_is_still_found_out_when_the_named_rates_are_estimated():
    model = BeliefModel()  # the default
    for i in range(15):
        model.add(Claim((f"x{i}.o", "ObjUsedTo", "pour.a"), "polite", True, "embedding"), fit=False)
    for i in range(10):  # and he confirms whatever he named
        t = (f"u{i}.o", "ObjUsedTo", "pour.a")
        model.add(Claim(t, "polite", True, "unlikely"), fit=False)
        model.add(Claim(t, "polite", True, "verify"), fit=False)
    model.fit()
    assert model.reliability("polite").specificity < 0.6
    assert not any(model.status((f"x{i}.o", "ObjUsedTo", "pour.a"), held=False) == "held" for i in range(15))


def test_estimate_named_takes_named_groups_only():
    from bt_robot.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="estimate_named"):
        BeliefConfig(estimate_named=("embedding",)).check()
