"""Every registered training condition builds its Learn branch and starts a training session."""

import datetime as dt

import pytest

from bt_robot.tree import context as K
from bt_robot.tree.conditions import TRAINING_CONDITIONS, training_condition

from .conftest import statuses, tick_until
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter

NIGHT = dt.datetime(2026, 1, 5, 22, 30, tzinfo=dt.timezone.utc)
BUILT_IN = {"facts": ["TrainingCondition?", "TrainSession"],
            "battery": ["TrainingCondition?", "GoToDock", "TrainSession", "ChargeUntil"],
            "night": ["TrainingCondition?", "GoToDock", "TrainSession", "SleepUntilMorning"]}


@pytest.mark.parametrize("name", sorted(TRAINING_CONDITIONS))
def test_each_registered_condition_builds_its_learn_branch_and_starts_training(make_robot, name):
    from bt_robot.world import ClockConfig

    # a world where every condition can hold: night, a low battery, a fact wanted per session
    world = FakeWorld([mug_on_counter()], battery=0.3, clock=ClockConfig(start=NIGHT))
    ctx, tree, bb = make_robot(world, ScriptedHuman(["yes"] * 10), condition=name, facts_per_session=1,
                               battery_threshold=0.5, critical_battery=0.1, resume_battery=0.4)
    cond = TRAINING_CONDITIONS[name]
    learn = next(n for n in tree.root.iterate() if n.name == "Learn")
    names = [c.name for c in learn.children]
    assert names[0] == "TrainingCondition?" and "TrainSession" in names
    assert len(names) == 2 + len(cond.before(ctx)) + len(cond.after(ctx))
    if name in BUILT_IN:  # the shipped conditions' branches, as docs/robot.md draws them
        assert names == BUILT_IN[name]
    assert cond.help  # the docstring's first line: --help and the docs show it
    tick_until(ctx, tree, lambda: statuses(tree)["TrainSession"] == "RUNNING", limit=4000)
    assert bb.get(K.NEW_FACTS) >= 1
    tick_until(ctx, tree, lambda: bb.get(K.SESSIONS_DONE) == 1, limit=100000)


def test_a_condition_registered_once_is_offered_by_the_config_and_the_cli(monkeypatch):
    import argparse

    import bt_robot.tree.conditions as conditions
    from bt_robot.commands import run
    from bt_robot.config import RunConfig
    from bt_robot.errors import UserError
    from bt_robot.tree.context import check_settings

    monkeypatch.setattr(conditions, "TRAINING_CONDITIONS", TRAINING_CONDITIONS.copy())

    @training_condition("always")
    def always(ctx, new_facts, trained_this_night):
        """Whenever there is something new."""
        return new_facts > 0

    assert "always" in conditions.TRAINING_CONDITIONS
    check_settings(RunConfig(condition="always").validate())
    p = argparse.ArgumentParser()
    run.add_arguments(p)
    assert p.parse_args(["--condition", "always"]).condition == "always"
    with pytest.raises(ValueError, match="registered twice"):
        training_condition("always")(always)
    monkeypatch.setattr(conditions, "TRAINING_CONDITIONS", TRAINING_CONDITIONS.copy())  # "always" unregistered
    with pytest.raises(UserError, match="is not one of") as err:  # unregistered: no longer a choice
        check_settings(RunConfig(condition="always").validate())
    assert "always" not in str(err.value).split("is not one of")[1]
