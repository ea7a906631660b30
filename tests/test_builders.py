"""The builders of a run's parts (bt_robot.builders), each alone: what RobotRun.open puts together."""

import pytest

from bt_robot import builders
from bt_robot.config import RunConfig
from bt_robot.errors import UserError
from bt_robot.hri.truth import HouseholdTruth
from bt_robot.ontology import default_ontology

ONT = default_ontology()


@pytest.fixture(scope="module")
def small():
    return builders.checked_settings(RunConfig(scene="small", seed=3).validate())


def test_the_settings_are_checked_before_anything_is_built(small):
    assert small.scene_path.name == "small.yaml" and small.spec.objects
    assert small.world.seed == 3 and small.kge.seed == 3 and small.kge.epochs == RunConfig().session_epochs
    with pytest.raises(UserError, match="run.condition = 'nigth' .*did you mean 'night'"):
        builders.checked_settings(RunConfig(condition="nigth"))
    with pytest.raises(UserError, match=r"\[world\]: unknown setting 'rendr'"):
        builders.checked_settings(RunConfig(world={"rendr": False}))


def test_the_exams_and_the_prior_follow_the_prior_knowledge(small, tmp_path):
    thor = builders.household_graph()
    exam, prior = builders.build_exams(small.spec, RunConfig(scene="small", prior_share=0.5), thor, tmp_path / "a")
    assert 0 < len(prior) < len(thor["train"]) and not set(prior) & exam.withheld
    exam_none, none = builders.build_exams(small.spec, RunConfig(scene="small", prior="none"), thor,
                                           tmp_path / "b")
    assert none == [] and exam_none.home_pool >= exam.home_pool  # without a prior the home has more to teach


def test_a_new_learner_knows_the_ontology(small):
    logged = []
    learner = builders.build_learner(small.kge, ONT, None, logged.append)
    assert set(ONT.entities) <= set(learner.entities) and learner.session == 0 and not logged


def test_the_kb_opens_in_the_run_directory(tmp_path):
    kb = builders.open_kb(tmp_path, ONT)
    try:
        assert (tmp_path / "kb").is_dir() and kb.count_facts() == 0
    finally:
        kb.close()


def test_the_world_is_the_scene_without_rendering(small):
    import dataclasses

    world = builders.build_world(small.spec, dataclasses.replace(small.world, render=False))
    try:
        assert world.places() and 0.0 <= world.battery.level <= 1.0
    finally:
        world.close()


def test_the_household_has_one_person_a_member(small):
    cfg = RunConfig(members=[{"name": "ana"}, {"name": "bo", "kind": "dont_know"}]).validate()
    household = builders.build_household(cfg, HouseholdTruth(), ONT)
    assert household.names == ["ana", "bo"] and type(household.members[1]).__name__ == "DontKnowHuman"


def test_the_context_and_the_tree_are_built_on_the_parts(tmp_path, small):
    import dataclasses

    cfg = RunConfig(scene="small", belief={"model": "trust"}).validate()
    kb = builders.open_kb(tmp_path, ONT)
    world = builders.build_world(small.spec, dataclasses.replace(small.world, render=False))
    try:
        learner = builders.build_learner(small.kge, ONT, None, print)
        ctx = builders.build_context(cfg, ONT, world, kb, learner, builders.build_household(cfg, HouseholdTruth(), ONT))
        assert ctx.beliefs is not None and ctx.kb is kb and ctx.wall_clock_human is False
        assert ctx.worth_prior is not None and ctx.worth_prior.source.endswith("homes.json")  # the default table
        assert ctx.worth_prior.weight == cfg.worth_prior_weight == 25
        off = dataclasses.replace(cfg, worth_prior="none")
        assert builders.build_context(off, ONT, world, kb, learner, ctx.human).worth_prior is None
        with pytest.raises(UserError, match="worth_prior"):
            builders.build_context(dataclasses.replace(cfg, worth_prior=str(tmp_path / "no.json")), ONT, world, kb,
                                   learner, ctx.human)
        kb.begin_session(1)
        tree, bb = builders.build_robot_tree(ctx, kb, ("human-confirmed", "human-corrected"))
        assert tree.root.name and bb.get("session") == 1 and bb.get("new_facts") == 0
    finally:
        world.close()
        kb.close()


def test_a_robot_session_replays_its_whole_buffer_unless_the_kge_table_says_otherwise():
    from bt_robot.kge import KGEConfig

    assert KGEConfig().replay_per_epoch == 600  # the library's continual default: a sample
    cfg = builders.robot_kge_config(RunConfig(session_epochs=12, seed=4))
    assert (cfg.replay_per_epoch, cfg.epochs, cfg.seed) == (0, 12, 4)  # 0: the whole buffer, each epoch
    assert builders.robot_kge_config(RunConfig(kge={"replay_per_epoch": 300})).replay_per_epoch == 300


def test_a_robot_embedding_is_an_ensemble_of_three_unless_the_kge_table_says_otherwise():
    from bt_robot.kge import KGEConfig

    assert KGEConfig().ensemble == 1  # the library's default: one model
    assert builders.robot_kge_config(RunConfig()).ensemble == builders.ROBOT_ENSEMBLE == 3
    assert builders.robot_kge_config(RunConfig(kge={"ensemble": 1})).ensemble == 1
