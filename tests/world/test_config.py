import datetime as dt

import pytest

from bt_robot.errors import UserError
from bt_robot.world.config import world_config


def test_the_world_table_becomes_a_world_config_with_nested_tables():
    wc = world_config({"render": False, "noise": {"miss_rate": 0.2}, "clock": {"start": "2026-01-05T07:00:00+00:00"}},
                      seed=3)
    assert wc.render is False and wc.seed == 3 and wc.noise.miss_rate == 0.2
    assert wc.clock.start == dt.datetime(2026, 1, 5, 7, tzinfo=dt.timezone.utc)
    assert world_config({"seed": 9}, seed=3).seed == 9  # the table's own seed wins


def test_a_wrong_key_in_the_world_table_is_a_user_error_naming_it():
    with pytest.raises(UserError, match=r"\[world\]: unknown setting 'rendr'; did you mean 'render'"):
        world_config({"rendr": False}, seed=0)
    with pytest.raises(UserError, match=r"\[world.noise\]"):
        world_config({"noise": {"mis_rate": 0.1}}, seed=0)


def test_robot_still_exports_world_config():
    from bt_robot import robot

    assert robot.world_config is world_config
