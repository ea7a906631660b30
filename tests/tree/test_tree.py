"""Headless tick tests in py_trees' style: a fake world, scripted humans, real KB and embedding."""

from bt_robot.tree import context as K
from bt_robot.tree import estimates

from .conftest import memory_state, statuses, tick, tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def human_facts(ctx):
    return ctx.kb.general_facts(sources=["human-confirmed", "human-corrected"])


def test_explores_then_asks_about_what_it_sees(make_robot):
    world = FakeWorld([mug_on_counter()])
    ctx, tree, bb = make_robot(world, ScriptedHuman([]))
    tick(ctx, tree)
    assert statuses(tree)["GoToNextPlace"] == "RUNNING"
    tick_until(ctx, tree, lambda: statuses(tree)["AskHuman"] == "RUNNING")
    assert world.looks == 1
    q = ctx.human.asked[0]
    assert q.kind == "yes_no" and q.head == "mug.o" and q.text.endswith("?")
    # the sighting was recorded as experience
    assert ctx.kb.last_seen("mug_1")[0].location == "countertop_1"


def test_yes_stores_exactly_one_confirmed_fact(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["yes"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "confirmed")
    facts = human_facts(ctx)
    assert len(facts) == 1
    g = bb.get(K.GUESS)
    assert facts[0] == (g.head, g.relation, g.tail)
    (qa,) = ctx.kb.answers()
    assert qa.outcome == "confirmed" and qa.answer == "yes"
    assert ctx.kb.count_facts(source="human-confirmed") == 1


def test_corrected_no_stores_exactly_one_corrected_fact(make_robot):
    # force the relation: ObjInRoom via experience would be right; ask about rooms with a wrong guess
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "in the bedroom"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) in ("corrected", "confirmed", "unknown", "unparsed"))
    assert bb.get(K.OUTCOME) == "corrected"
    facts = human_facts(ctx)
    assert len(facts) == 1
    g = bb.get(K.GUESS)
    assert facts[0][:2] == (g.head, g.relation) and facts[0][2] != g.tail
    kinds = [(a.kind, a.outcome) for a in ctx.kb.answers()]
    assert ("yes_no", "rejected") in kinds


def test_dont_know_stores_nothing(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["I don't know", "no idea"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "unknown")
    assert human_facts(ctx) == []
    assert [(a.kind, a.outcome) for a in ctx.kb.answers()] == [("yes_no", "unknown"), ("open", "unknown")]


def test_dont_know_to_a_guess_is_not_no_the_robot_asks_for_the_answer(make_robot):
    # "I don't know" to "Is the mug in the kitchen?" says nothing of the guess: it is not
    # rejected, only not asked again, and the person may still name the answer
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["I don't know", "the bedroom"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "corrected")
    yes_no, open_, more = ctx.human.asked  # the bedroom was new: "Anything else?" follows
    assert (yes_no.kind, open_.kind) == ("yes_no", "open") and open_.relation == yes_no.relation
    assert more.text == "Anything else?" and more.relation == yes_no.relation and "bedroom.r" in more.known
    assert (yes_no.head, yes_no.relation, yes_no.tail) in ctx.undecided
    assert (yes_no.head, yes_no.relation, yes_no.tail) not in ctx.rejected
    assert human_facts(ctx)[0][2] == "bedroom.r"


def test_silent_human_times_out_and_robot_moves_on(make_robot):
    world = FakeWorld([mug_on_counter()])
    ctx, tree, bb = make_robot(world, ScriptedHuman([None]), answer_timeout=5.0)
    tick_until(ctx, tree, lambda: statuses(tree)["AskHuman"] == "RUNNING")
    n = tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "timeout")
    assert 9 <= n <= 12  # 5 s at 0.5 s a tick
    visits = len(world.visits)
    tick_until(ctx, tree, lambda: len(world.visits) > visits)
    assert human_facts(ctx) == []
    assert [a.outcome for a in ctx.kb.answers()] == ["timeout"]


def test_training_preempts_exploring_when_condition_fires(make_robot):
    world = FakeWorld([mug_on_counter()])
    ctx, tree, bb = make_robot(world, ScriptedHuman(["yes"] * 10), facts_per_session=2)
    tick_until(ctx, tree, lambda: statuses(tree)["TrainSession"] == "RUNNING", limit=4000)
    assert bb.get(K.NEW_FACTS) >= 2
    assert statuses(tree)["Explore"] == "INVALID"
    nav_before = world.target
    tick_until(ctx, tree, lambda: bb.get(K.SESSIONS_DONE) == 1, limit=100000, dt=0.5)
    assert world.target == nav_before  # no navigation started while training
    assert ctx.kb.current_session == 2 and bb.get(K.NEW_FACTS) == 0
    rec = ctx.sessions.records()[-1]
    assert rec["session"] == 1 and rec["train_facts"] >= 2


def test_low_battery_goes_to_dock_then_trains(make_robot):
    world = FakeWorld([mug_on_counter()], battery=0.2)
    ctx, tree, bb = make_robot(world, ScriptedHuman(["yes"] * 10), condition="battery", battery_threshold=0.3,
                               resume_battery=0.25)
    # one fact first (the battery condition needs something to learn)
    tick_until(ctx, tree, lambda: bb.get(K.NEW_FACTS) == 1)
    tick(ctx, tree)
    assert statuses(tree)["GoToDock"] == "RUNNING" and world.target == "dock"
    tick_until(ctx, tree, lambda: statuses(tree)["TrainSession"] == "RUNNING")
    assert world.at_dock()
    tick_until(ctx, tree, lambda: bb.get(K.SESSIONS_DONE) == 1, limit=100000)


def test_user_question_is_answered_first(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([]), ScriptedHuman([]))
    ctx.reasoner = lambda text: f"answer to {text}"
    got = []
    ctx.user_questions.put(("where is the mug?", got.append))
    tick(ctx, tree)
    assert got == ["answer to where is the mug?"]
    assert statuses(tree)["AnswerUser"] == "SUCCESS"


def test_critical_battery_recharges_at_the_dock_under_any_condition(make_robot):
    world = FakeWorld([mug_on_counter()], battery=0.1)
    world.battery.config.charge_per_hour = 36.0  # 1 % a second
    ctx, tree, bb = make_robot(world, ScriptedHuman([]), condition="facts", critical_battery=0.15, resume_battery=0.5)
    tick(ctx, tree)
    assert statuses(tree)["Recharge"] == "RUNNING" and world.target == "dock"
    tick_until(ctx, tree, lambda: statuses(tree)["ChargeUntil (recharge)"] == "RUNNING")
    tick_until(ctx, tree, lambda: statuses(tree)["GoToNextPlace"] == "RUNNING", limit=500)
    assert world.battery.level >= 0.5


def test_a_class_and_relation_the_person_did_not_know_is_not_asked_again(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["I don't know"] * 3))
    tick_until(ctx, tree, lambda: len(ctx.human.asked) == 3)
    first, follow_up, second = ctx.human.asked  # the guess, "what is it then?", the next question
    assert follow_up.kind == "open" and (first.head, first.relation) == (follow_up.head, follow_up.relation)
    assert (first.head, first.relation) != (second.head, second.relation)


def test_a_new_entity_confirmed_on_a_check_back_is_added_and_stored(make_robot):
    # a bare unknown name to the yes/no question is an unsure correction: the robot checks back
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["zorblax", "yes"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) in ("corrected", "unknown", "unparsed", "confirmed"))
    assert [q.kind for q in ctx.human.asked] == ["yes_no", "check_back", "open"]  # then "Anything else?"
    assert bb.get(K.OUTCOME) == "corrected"
    (stored,) = human_facts(ctx)
    assert stored[2].startswith("zorblax.")
    assert stored[2] in ctx.ontology.entities and stored[2] in ctx.learner.entities


def test_each_question_a_check_back_follows_is_one_record_and_a_resume_rebuilds_its_memory(make_robot):
    from bt_robot.tree.dialogue import DialogueMemory

    # the yes/no guess answered by an unknown name (heard loosely), its check-back, "Anything else?"
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["zorblax", "yes", "nothing else"]))
    tick_until(ctx, tree, lambda: len(ctx.kb.answers()) >= 3)
    asked = ctx.human.asked[:3]
    answers = ctx.kb.answers()[:3]
    assert [q.kind for q in asked] == ["yes_no", "check_back", "open"]
    assert [a.question_id for a in answers] == [q.id for q in asked]  # one record a question, in order
    assert [(a.kind, a.outcome) for a in answers] == [("yes_no", "unsure"), ("open", "corrected"), ("open", "unknown")]
    assert answers[0].claims == () and answers[0].answer == "zorblax" and answers[0].fact is None
    assert answers[1].fact is not None and answers[1].fact.tail.startswith("zorblax.")
    guess = (asked[0].head, asked[0].relation, asked[0].tail)
    assert guess in ctx.memory.rejected and ctx.counters["checked_back"] == 1
    replayed = DialogueMemory.from_kb(ctx.kb)
    assert memory_state(replayed) == memory_state(ctx.memory)  # the guess rejected on resume too
    assert replayed.asked == {(guess[0], guess[1]): 1}  # the check-back is no new asking


def test_a_check_back_after_the_open_question_is_its_own_record(make_robot):
    from bt_robot.tree.dialogue import DialogueMemory

    # no to the guess, an unknown name to "Where is it, then?", yes to "Did you mean ...?"
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "zorblax", "yes", "nothing else"]))
    tick_until(ctx, tree, lambda: len(ctx.kb.answers()) >= 4)
    assert [q.kind for q in ctx.human.asked[:4]] == ["yes_no", "open", "check_back", "open"]
    answers = ctx.kb.answers()[:4]
    assert [a.question_id for a in answers] == [q.id for q in ctx.human.asked[:4]]
    assert [a.outcome for a in answers] == ["rejected", "unsure", "corrected", "unknown"]
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)


def test_a_run_killed_before_its_check_back_was_answered_replays_the_next_dialogue_as_a_new_asking():
    import datetime as dt

    from bt_robot.kb import QA
    from bt_robot.tree.dialogue import DialogueMemory

    t = dt.datetime(2026, 1, 5, tzinfo=dt.timezone.utc)
    rows = [QA("q1-p-1", "Is the mug in the kitchen?", "yes_no", t, "no, the garag", t, "Anna", "unsure", session=1,
               head="mug.o", relation="ObjInRoom", tail="kitchen.r", group="embedding"),
            # killed here; the resumed run asks about another class
            QA("q1-p-2", "Is the apple in the kitchen?", "yes_no", t, "yes", t, "Anna", "confirmed", session=1,
               head="apple.o", relation="ObjInRoom", tail="kitchen.r", claims=(("kitchen.r", True),), group="embedding")]
    memory = DialogueMemory.replay(rows)
    assert memory.asked == {("mug.o", "ObjInRoom"): 1, ("apple.o", "ObjInRoom"): 1}
    assert memory.worth.guessed == {"embedding": [1, 1]}  # the unsure answer is no judged guess


def test_snapshot_lists_nodes_root_first_with_depth_from_the_root(make_robot):
    from bt_robot.tree.snapshot import snapshot

    ctx, tree, bb = make_robot(FakeWorld([]), ScriptedHuman([]))
    tick(ctx, tree)
    snap = snapshot(tree, bb, 1, 10.0, 0.01)
    assert snap.nodes[0].name == "Life" and snap.nodes[0].depth == 0 and snap.nodes[0].parent is None
    by_id = {n.id: n for n in snap.nodes}
    for n in snap.nodes[1:]:
        assert by_id[n.parent].depth == n.depth - 1
    assert snap.tip == "GoToNextPlace" and snap.blackboard["activity"] == "'exploring'"


def test_night_docks_trains_once_and_sleeps_until_morning(make_robot):
    import datetime as dt

    from bt_robot.world import ClockConfig

    start = dt.datetime(2026, 1, 5, 21, 59, 50, tzinfo=dt.timezone.utc)  # night from 22:00
    world = FakeWorld([mug_on_counter()], clock=ClockConfig(start=start))
    ctx, tree, bb = make_robot(world, ScriptedHuman(["yes"] * 10), condition="night", training_sim_seconds=60.0)
    tick_until(ctx, tree, lambda: bb.get(K.NEW_FACTS) >= 1 and world.clock.is_night())
    tick_until(ctx, tree, lambda: statuses(tree)["TrainSession"] == "RUNNING")
    assert world.at_dock()
    tick_until(ctx, tree, lambda: statuses(tree)["SleepUntilMorning"] == "RUNNING", limit=100000)
    assert bb.get(K.SESSIONS_DONE) == 1
    tick_until(ctx, tree, lambda: statuses(tree)["GoToNextPlace"] == "RUNNING", limit=200000, dt=60.0)
    assert not world.clock.is_night() and world.clock.now.hour == 7
    assert bb.get(K.SESSIONS_DONE) == 1  # one session a night


def _say_no_i_meant(make_robot, reply=None):
    """A robot that stored the one fact a person confirmed, then heard "no, I meant the <other
    tail>" through the chat (answered to ``reply``): (ctx, tree, the wrong triple, the other tail)."""
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["yes"]))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "confirmed")
    (wrong,) = human_facts(ctx)
    rel = ctx.ontology.relation(wrong[1])
    other = next(e.key for e in ctx.ontology.entities_of_kind(rel.range) if e.key != wrong[2])
    ctx.user_questions.put((f"no, I meant the {ctx.ontology.label(other)}", reply))
    tick(ctx, tree)
    return ctx, tree, wrong, other


def test_no_i_meant_after_the_say_back_replaces_the_stored_fact(make_robot):
    got: list = []
    ctx, tree, wrong, other = _say_no_i_meant(make_robot, got.append)
    assert got and got[0].startswith("Sorry, I removed that")
    assert human_facts(ctx) == [(wrong[0], wrong[1], other)]
    assert wrong not in ctx.kb.general_facts()
    assert [a.outcome for a in ctx.kb.answers()] == ["confirmed", "corrected"]
    # an ordinary question afterwards still goes to the reasoner
    ctx.reasoner = lambda text: "reasoned"
    ctx.user_questions.put(("where is the mug?", got.append))
    tick(ctx, tree)
    assert got[-1] == "reasoned"


def test_confident_rule_asks_the_relation_with_the_best_scored_open_guess(make_robot):
    from bt_robot.tree import phases

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]), relation_rule="confident")
    rel = phases.choose_relation(ctx, "mug.o").relation
    scores = {}
    for r in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o")):
        tails = phases.open_tails(ctx, "mug.o", r)
        if tails:
            scores[r.name] = ctx.learner.predict_tails("mug.o", r.name, k=1, candidates=tails)[0].score
    assert scores[rel.name] == max(scores.values())


def test_a_correction_naming_a_known_tail_closes_that_class_and_relation(make_robot):
    from bt_robot.kb import Fact

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]))
    rel = next(r for r in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o"))
               if r.name not in ("ObjInRoom", "ObjOnLoc", "ObjInLoc"))
    known = sorted(e.key for e in ctx.ontology.entities_of_kind(rel.range))[0]
    ctx.kb.add_fact(Fact("mug.o", rel.name, known, "human-confirmed", session=1))
    ctx.human.answers = ["no", f"{ctx.ontology.label(known)}"] + ["I don't know"] * 20
    ctx.config.relation_rule = "random"
    from bt_robot.tree import phases

    # steer the first question to that relation, then let the robot go on
    orig = phases.choose_relation
    first = {"done": False}

    def choose(c, head, det=None):
        if not first["done"] and head == "mug.o":
            first["done"] = True
            from bt_robot.tree.rules import Option

            return Option(rel, c.kb.known_tails(head, rel.name), phases.open_tails(c, head, rel))
        return orig(c, head, det)

    phases.choose_relation = choose
    try:
        tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 4, limit=4000)
    finally:
        phases.choose_relation = orig
    assert ("mug.o", rel.name) in ctx.complete
    later = [(q.head, q.relation) for q in ctx.human.asked[2:] if q.kind == "yes_no"]
    assert ("mug.o", rel.name) not in later


def test_expected_rule_asks_the_relation_with_the_highest_expected_confirmation(make_robot):
    from bt_robot.tree import phases

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]), relation_rule="expected")
    ctx.asked[("plate.o", "HasMat")] = 4  # the person could not answer most material questions
    ctx.unanswerable |= {("plate.o", "HasMat"), ("bowl.o", "HasMat"), ("cup.o", "HasMat")}
    rel = phases.choose_relation(ctx, "mug.o").relation
    values = {}
    for r in ctx.ontology.relations_with_domain(ctx.ontology.kind_of("mug.o")):
        known = ctx.kb.known_tails("mug.o", r.name)
        tails = phases.open_tails(ctx, "mug.o", r, known)
        if tails:
            values[r.name] = estimates.expected_confirmation(ctx, "mug.o", r, len(known), tails)[1]
    assert values[rel.name] == max(values.values())
    assert estimates.answered_rate(ctx, "HasMat") == (4 - 3 + 1) / (4 + 2)
    assert estimates.answered_rate(ctx, "ObjUsedTo") == 0.5  # nothing asked yet: even odds


def test_resume_restores_what_not_to_ask_again(make_robot):
    from datetime import datetime, timezone

    from bt_robot.kb import QA, Fact

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]))
    kb, t = ctx.kb, datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    kb.add_prior([("mug.o", "HasMat", "glass.m")])

    def answer(qid, kind, outcome, rel, tail, fact=None):
        kb.record_answer(QA(qid, "?", kind, t, "a", t, "p", outcome, 1, "mug.o", rel, tail),
                         Fact("mug.o", rel, fact, "human-corrected", session=1, question_id=qid) if fact else None)

    answer("q1", "yes_no", "rejected", "HasMat", "metal.m")
    answer("q1o", "open", "corrected", "HasMat", "glass.m", fact="glass.m")  # the prior already knew it
    answer("q2", "yes_no", "unknown", "ObjUsedTo", "pour.a")
    answer("q2o", "open", "unknown", "ObjUsedTo", None)
    answer("q3", "yes_no", "corrected", "ObjhasState", "broken.s", fact="dirty.s")  # new: not complete
    answer("q4", "yes_no", "unknown", "ObjCanBe", "wash.a")  # killed before the open question's answer
    from bt_robot.tree.dialogue import DialogueMemory

    m = DialogueMemory.from_kb(kb)
    assert m.dont_know == {("mug.o", "ObjUsedTo"): {"p"}}
    assert m.complete == {("mug.o", "HasMat")}
    assert m.unanswerable == {("mug.o", "ObjUsedTo")}
    assert m.undecided == {("mug.o", "ObjUsedTo", "pour.a"), ("mug.o", "ObjCanBe", "wash.a")}
    assert m.rejected == {("mug.o", "HasMat", "metal.m"), ("mug.o", "ObjhasState", "broken.s")}
    assert m.asked == {("mug.o", "HasMat"): 1, ("mug.o", "ObjUsedTo"): 1, ("mug.o", "ObjhasState"): 1,
                       ("mug.o", "ObjCanBe"): 1}


def test_questions_with_nothing_left_to_find_are_counted_for_a_simulated_person(make_robot):
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.kb import Fact
    from bt_robot.tree import phases

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]))
    phases._count_supply(ctx, "mug.o", "HasMat", set())  # a person without a truth: nothing counted
    assert "guesses_answerable" not in ctx.counters
    ctx.human.truth = HouseholdTruth.from_triples([("mug.o", "HasMat", "glass.m"), ("mug.o", "ObjUsedTo", "pour.a")])
    ctx.kb.add_fact(Fact("mug.o", "HasMat", "glass.m", "human-confirmed", session=1))
    for rel in ("HasMat", "ObjUsedTo", "ObjhasState"):
        phases._count_supply(ctx, "mug.o", rel, ctx.kb.known_tails("mug.o", rel))
    assert ctx.counters["guesses_answerable"] == 2  # ObjhasState: the person knows nothing of it
    assert ctx.counters["guesses_nothing_left"] == 1  # HasMat: glass, the one tail, is known
    # something to find: only ObjUsedTo (pour, which the robot does not know)
    assert [phases._count_supply(ctx, "mug.o", rel, ctx.kb.known_tails("mug.o", rel))
            for rel in ("HasMat", "ObjUsedTo", "ObjhasState")] == [False, True, False]


def test_confirmations_of_questions_with_something_to_find_are_counted(make_robot):
    from bt_robot.hri.truth import HouseholdTruth

    # the person knows a tail of every relation a mug can have, none known to the robot: whatever
    # it asks has something to find, and the "yes" counts as one confirmation of such a question
    human = ScriptedHuman(["yes"])
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    human.truth = HouseholdTruth.from_triples(
        ("mug.o", r.name, ctx.ontology.entities_of_kind(r.range)[0].key) for r in ctx.ontology.relations_with_domain("o"))
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "confirmed")
    assert bb.get(K.GUESS).findable is True
    assert ctx.counters["findable_questions"] == 1 and ctx.counters["findable_confirmed"] == 1


def test_a_question_with_nothing_to_find_is_not_counted_as_one(make_robot):
    from bt_robot.hri.truth import HouseholdTruth

    human = ScriptedHuman(["no", "I don't know"])
    human.truth = HouseholdTruth()  # the person knows nothing of mugs
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), human)
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) in ("unknown", "rejected"))
    assert bb.get(K.GUESS).findable is False
    assert "findable_questions" not in ctx.counters and "guesses_answerable" not in ctx.counters


def test_an_embedding_guess_is_scored_by_its_share_of_the_models_belief(make_robot):
    from dataclasses import replace

    from bt_robot.tree import phases

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]))
    det = replace(mug_on_counter(), location=None, room=None)  # no sighting evidence: the embedding guesses
    g = phases.guess(ctx, det, "d1")
    assert g.source == "untrained"
    share = ctx.learner.tail_probabilities(g.head, g.relation,
                                           candidates=estimates.candidates(ctx, ctx.ontology.relation(g.relation)))
    assert abs(g.score - share[g.tail]) < 1e-9
    open_ = phases.open_tails(ctx, g.head, ctx.ontology.relation(g.relation))
    assert g.tail in open_ and all(share[g.tail] >= share[t] - 1e-9 for t in open_)  # the best open tail
    assert 0.0 < g.score < 1.0 and abs(sum(share.values()) - 1.0) < 1e-5


def test_expected_rule_takes_what_the_sighting_itself_says_when_it_is_surer_than_any_guess(make_robot):
    from bt_robot.tree import phases

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]), relation_rule="expected")
    for r in estimates.EXPERIENCE_RELATIONS:  # the person could name no place for ten other classes
        for i in range(10):
            ctx.asked[(f"thing{i}.o", r)] = 1
            ctx.unanswerable.add((f"thing{i}.o", r))
    rel = phases.choose_relation(ctx, "mug.o").relation
    assert rel.name not in estimates.EXPERIENCE_RELATIONS  # by its estimate alone, a place is a poor question
    sure = mug_on_counter(confidence=0.999)  # ... but the sighting says where the mug is
    chosen = phases.choose_relation(ctx, "mug.o", sure)
    rel, tails = chosen.relation, chosen.tails
    assert rel.name in estimates.EXPERIENCE_RELATIONS and estimates.experience_tail(ctx, sure, rel.name) in tails


def test_a_person_who_knows_nothing_leaves_nothing_stored_and_closes_each_pair(make_robot):
    from bt_robot.hri.kinds import DontKnowHuman

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), DontKnowHuman())
    tick_until(ctx, tree, lambda: len(ctx.human.asked) >= 6, limit=4000)
    assert human_facts(ctx) == []
    pairs = [(q.head, q.relation) for q in ctx.human.asked if q.kind == "open"]
    assert len(pairs) == len(set(pairs)) >= 2  # each open "I don't know" closes its pair


def test_a_resume_rebuilds_the_memory_the_live_dialogue_built_from_the_same_answers(make_robot):
    from bt_robot.tree.dialogue import DialogueMemory

    # yes, and "nothing else" to "Anything else?"; "I don't know" twice; no then "I don't know";
    # silence (a tail named: the household test)
    script = ["yes", "nothing else", "I don't know", "no idea", "no", "I don't know", None]
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(script), answer_timeout=5.0)
    tick_until(ctx, tree, lambda: ctx.counters.get("questions", 0) >= 5, limit=6000)
    outcomes = {qa.outcome for qa in ctx.kb.answers()}
    assert {"confirmed", "rejected", "unknown", "timeout"} <= outcomes
    assert ctx.memory.rejected and ctx.memory.undecided and ctx.memory.unanswerable
    assert ctx.memory.follow_ups == 1 and ctx.memory.follow_ups_new == 0
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)


def test_a_correction_after_the_say_back_is_remembered_live_and_on_resume(make_robot):
    from bt_robot.tree.dialogue import DialogueMemory

    ctx, _, wrong, _ = _say_no_i_meant(make_robot)
    assert wrong in ctx.memory.rejected  # not asked again
    assert memory_state(DialogueMemory.from_kb(ctx.kb)) == memory_state(ctx.memory)


def test_the_dialogue_is_a_subtree_whose_steps_show_where_the_conversation_stands(make_robot):
    from bt_robot.tree.snapshot import snapshot

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "the bedroom"]))
    tick_until(ctx, tree, lambda: statuses(tree)["AskOpen"] == "RUNNING")
    s = statuses(tree)
    assert s["AskHuman"] == "SUCCESS" and s["RecordNo"] == "SUCCESS" and s["UpdateKB"] == "RUNNING"
    assert s["Confirmed"] == "FAILURE" and s["TailNamed?"] == "FAILURE"
    conv = bb.get(K.CONVERSATION)
    assert conv.stage == "open" and conv.question.kind == "open"
    snap = snapshot(tree, bb, 1, 10.0, 0.01)
    assert snap.tip == "AskOpen" and snap.blackboard["conversation"].startswith("open (mug.o")
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "corrected")
    s = statuses(tree)
    assert s["StoreTail"] == "SUCCESS" and s["Sure?"] == "SUCCESS" and s["CheckBack"] == "INVALID"
    # the bedroom was new: the same conversation goes on with "Anything else?" (under way again)
    conv = bb.get(K.CONVERSATION)
    assert s["MorePays?"] == "SUCCESS" and s["AnythingElse"] == "RUNNING"
    assert conv.follow_up and conv.outcome is None and conv.question.text == "Anything else?"
    tick_until(ctx, tree, lambda: bb.get(K.OUTCOME) == "timeout")  # the script has no more answers
    assert statuses(tree)["StoreNoMore"] == "SUCCESS" and bb.get(K.CONVERSATION).outcome == "timeout"


def test_a_session_record_a_kill_cut_short_is_cut_off_before_the_next_one_is_appended(make_robot):
    from bt_robot.report import read_records

    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman([]))
    path = ctx.sessions.records_path
    path.write_text('{"session": 0, "prior": true}\n{"session": 1, "questi')  # killed while writing session 1's
    ctx.sessions.append({"session": 1, "questions": 3})
    assert path.read_text() == '{"session": 0, "prior": true}\n{"session": 1, "questions": 3}\n'
    assert [r["session"] for r in read_records(path.parent)] == [0, 1]
