"""A run never waits for nothing: a round of exploration that asks nothing trains on what the robot
has (the facts condition), or ends the run's sessions early with a clear line."""

from bt_robot.tree import context as K
from bt_robot.tree.conditions import TRAINING_CONDITIONS, nothing_left, round_found_nothing

from .conftest import tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def test_a_home_with_nothing_to_ask_ends_after_a_round(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([]), ScriptedHuman([]), sessions=3)
    assert nothing_left(ctx, 0) is None  # nothing seen yet
    tick_until(ctx, tree, lambda: ctx.counters.get("looks", 0) >= 3, limit=4000)  # kitchen, living room, counter
    line = nothing_left(ctx, 0)
    assert line is not None and "found nothing to ask" in line and "ends after 0 of 3 sessions" in line
    assert nothing_left(ctx, 1) is None  # with a fact to train on, it trains instead
    assert not TRAINING_CONDITIONS["facts"].holds(ctx, 0, False)


def test_the_facts_condition_trains_on_fewer_facts_once_a_round_asks_nothing(make_robot):
    # one fact, then "I don't know" to all: the mug's relations run out long before 50 facts
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["yes"] + ["I don't know"] * 200),
                               facts_per_session=50)
    tick_until(ctx, tree, lambda: bb.get(K.SESSIONS_DONE) == 1, limit=60000)
    assert round_found_nothing(ctx) is False  # training started a new round
    assert 0 < ctx.sessions.records()[-1]["train_facts"] < 50
    assert ctx.counters.get("questions", 0) >= 2


def test_a_question_starts_a_new_round(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["I don't know"] * 200))
    tick_until(ctx, tree, lambda: ctx.counters.get("questions", 0) >= 1, limit=4000)
    assert not round_found_nothing(ctx)
    before = ctx.counters["looks"]
    tick_until(ctx, tree, lambda: nothing_left(ctx, 0) is not None, limit=60000)
    assert ctx.counters["looks"] - before >= 3
