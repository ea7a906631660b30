"""bt-robot run's bad input: a clear message, exit status 2, and no run directory left behind."""

import pytest

from bt_robot.cli import main


@pytest.mark.parametrize("toml, expected", [
    ('[run]\nsesions = 3\n', "did you mean 'sessions'"),
    ('[run]\ncondition = "nigth"\n', "did you mean 'night'"),
    ('[run\n', "malformed TOML"),
    ('[world]\nrobto = "tiago"\n', "did you mean 'robot'"),
    ('[kge]\ndimm = 3\n', "unknown setting(s) ['dimm']"),
    ('[run]\nscene = "kitchn"\n', "not a scene in"),
    ('[robot]\nx = 1\n', "unknown table"),
    ('[run]\nhuman_closed_world = "yes"\n', "run.human_closed_world = 'yes' is a string; expected true or false"),
    ('[run]\nprior_share = 0\n', "run.prior_share must be above 0 and at most 1"),
])
def test_bad_config_is_refused_before_anything_is_written(tmp_path, capsys, toml, expected):
    cfg = tmp_path / "run.toml"
    cfg.write_text(toml)
    run_dir = tmp_path / "run"
    assert main(["run", "--config", str(cfg), "--run-dir", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err
    assert not run_dir.exists()


def test_resume_of_something_that_is_not_a_run(tmp_path, capsys):
    assert main(["run", "--resume", str(tmp_path)]) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_the_run_config_makes_the_simulated_person_closed_world():
    from types import SimpleNamespace

    from bt_robot.config import RunConfig
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.ontology import default_ontology
    from bt_robot.robot import RobotRun

    for closed in (False, True):
        host = SimpleNamespace(config=RunConfig(human_closed_world=closed).validate(), ontology=default_ontology(), live=None)
        household = RobotRun._make_human(host, HouseholdTruth())
        assert household.names == ["simulated"] and household.speaker.closed_world is closed


def test_the_household_has_its_members_each_with_its_own_rates():
    from types import SimpleNamespace

    from bt_robot.config import RunConfig
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.ontology import default_ontology
    from bt_robot.robot import RobotRun

    cfg = RunConfig(members=[{"name": "ana", "error_rate": 0.2}, {"name": "bo", "dont_know_rate": 0.5}],
                    human_error_rate=0.05).validate()
    household = RobotRun._make_human(SimpleNamespace(config=cfg, ontology=default_ontology(), live=None), HouseholdTruth())
    ana, bo = household.members
    assert household.names == ["ana", "bo"] and (ana.error_rate, bo.error_rate) == (0.2, 0.05)
    assert bo.dont_know_rate == 0.5 and ana.rng.random() != bo.rng.random()  # each their own seed
    three = RunConfig(household=3).validate()
    household = RobotRun._make_human(SimpleNamespace(config=three, ontology=default_ontology(), live=None),
                                     HouseholdTruth())
    assert household.names == ["person_1", "person_2", "person_3"]
    assert household.choose() == "person_1" and household.choose() == "person_2"
    assert household.choose(avoid={"person_3", "person_1"}) == "person_2"  # who has not said yet


def test_a_resumed_run_has_the_household_of_its_session(tmp_path):
    from bt_robot.config import load_config
    from bt_robot.robot import RobotRun, run_robot

    def run(name, **over):
        cfg = load_config(None, {"scene": "small", "sessions": 1, "facts_per_session": 3, "seed": 1, "prior": "none",
                                 **over})
        cfg.world = {**cfg.world, "render": False}
        run_robot(cfg, tmp_path / name, log=lambda s: None)
        again = RobotRun.resume_from(tmp_path / name, log=lambda s: None).open()
        try:
            return again.kb.current_session, "vase_1" in again.world.present
        finally:
            again.close()

    assert run("stopped", max_ticks=50) == (1, False)  # still in session 1: the vase is not home yet
    assert run("done") == (2, True)  # session 1 learnt: session 2's household, vase included


def test_a_share_of_the_prior_is_a_stable_subset():
    from bt_robot.paths import THOR_U_DIR
    from bt_robot.robot import prior_subset
    from bt_robot.tsv import read_tsv

    train = [t for _, t in read_tsv(THOR_U_DIR / "train.tsv")]
    half = prior_subset(train, 0.5)
    assert prior_subset(train, 1.0) == train
    assert set(half) < set(train) and 0.4 < len(half) / len(train) < 0.6
    assert prior_subset(list(reversed(train)), 0.5) == list(reversed(half))  # each triple decided alone
    assert set(prior_subset(train, 0.25)) < set(half)  # a smaller share keeps a subset of a larger one
