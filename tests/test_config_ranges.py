"""Config numbers out of their range, and names no registry holds: refused where they are read,
with the file, the key, the value and what would be right."""

import pytest

from bt_robot.checks import Range, Registry
from bt_robot.config import RunConfig, load_config
from bt_robot.errors import UserError


@pytest.mark.parametrize("toml, expected", [
    ("[world.noise]\nconfidence_std = -1\n", "world.noise.confidence_std must be at least 0, got -1.0"),
    ("[world.clock]\nnight_start_hour = 30\n", "world.clock.night_start_hour must be at least 0 and below 24, got 30.0"),
    ("[run]\ntraining_sim_seconds = -100\n", "run.training_sim_seconds must be between 0 and 86400, got -100.0"),
    ("[run]\ntick_seconds = 1e300\n", "run.tick_seconds must be above 0 and at most 3600, got 1e+300"),
    ("[run]\nhuman_delay = [1.0, -2.0]\n", "run.human_delay must be between 0 and 3600, got (1.0, -2.0)"),
    ("[run]\nsessions = 0\n", "run.sessions must be at least 1, got 0"),
    ("[world]\ncamera_width = 8\n", "world.camera_width must be between 16 and 4096, got 8"),
    ("[world.battery]\ninitial_level = 2\n", "world.battery.initial_level must be between 0 and 1, got 2.0"),
    ("[world.noise]\nmis_rate = 0.1\n", "config [world.noise]: unknown setting 'mis_rate'; did you mean 'miss_rate'?"),
    ("[world.clock]\nstart = \"monday\"\n", "world.clock.start = 'monday' is a string (not an ISO date-time)"),
    ("[run]\nhuman = \"simulatd\"\n", "run.human = 'simulatd' is not one of"),
])
def test_a_config_out_of_range_names_file_key_value_and_range(tmp_path, toml, expected):
    cfg = tmp_path / "run.toml"
    cfg.write_text(toml)
    with pytest.raises(UserError) as err:
        load_config(cfg)
    assert str(err.value).startswith(f"{cfg}: ") and expected in str(err.value), str(err.value)


def test_the_bounds_themselves_are_allowed(tmp_path):
    cfg = tmp_path / "run.toml"
    cfg.write_text("[run]\ntraining_sim_seconds = 0\ntick_seconds = 3600\n[world.clock]\nnight_start_hour = 0\n")
    c = load_config(cfg)
    assert c.training_sim_seconds == 0.0 and c.tick_seconds == 3600.0


def test_a_config_built_in_code_is_checked_by_the_same_ranges():
    with pytest.raises(UserError, match=r"config: run.exam_share must be between 0 and 1, got 1.5"):
        RunConfig(exam_share=1.5).validate()


def test_a_range_says_what_it_holds():
    assert str(Range(0, 1)) == "between 0 and 1" and str(Range(0, lo_open=True)) == "above 0"
    r = Range(0, 24, hi_open=True)
    assert r.holds(0) and r.holds(23.9) and not r.holds(24) and not r.holds(-0.1)


def test_a_registry_refuses_a_second_name_and_offers_the_closest():
    reg: Registry[int] = Registry("thing")
    reg.add("night", 1)
    with pytest.raises(ValueError, match="thing 'night' is registered twice"):
        reg.add("night", 2)
    with pytest.raises(UserError, match=r"run.x: run.thing = 'nigth' is not one of night; did you mean 'night'\?"):
        reg.check("nigth", "run.thing", "run.x")


def test_the_tree_checks_the_names_it_registers():
    from bt_robot.tree.context import check_settings

    check_settings(RunConfig())
    with pytest.raises(UserError, match=r"run.relation_rule = 'least_knwn' .*did you mean 'least_known'"):
        check_settings(RunConfig(relation_rule="least_knwn"))
