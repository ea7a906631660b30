"""What questions bought in other homes (bt_robot.tree.worth_prior): the table the gain rule's
tallies start from, how it is read, and what a bad one says."""

import json

import pytest

from bt_robot.errors import UserError
from bt_robot.tree import worth_prior
from bt_robot.tree.dialogue import Worth
from bt_robot.tree.rules import RELATION_RULES, Option
from bt_robot.tree.worth import confirms, follow_up_pays, open_pays
from bt_robot.vocabulary import Group

from .fakes import FakeWorld, ScriptedHuman


def _table(**over):
    data = {"about": "test", "opened": {"HasMat": {"none": [10, 9], "known": [10, 0]}, "ObjUsedTo": {"none": [10, 1]}},
            "followed": {"HasMat": [4, 1]}, "guessed": {"embedding": [10, 2]}}
    data.update(over)
    return data


def test_a_tables_shares_are_read_as_weight_questions_before_the_runs_own():
    prior = worth_prior.parse(_table(), "t.json", weight=5)
    assert prior.opened == {("HasMat", False): 0.9, ("HasMat", True): 0.0, ("ObjUsedTo", False): 0.1}
    got = prior.tallies("opened", {("HasMat", False): [2, 0], ("ObjCanBe", True): [3, 3]})
    assert got[("HasMat", False)] == pytest.approx([7, 4.5])  # 2 asked, 0 paid, plus 5 asked at 0.9
    assert got[("HasMat", True)] == pytest.approx([5, 0]) and got[("ObjCanBe", True)] == [3, 3]  # only the run's
    assert prior.tallies("guessed", {})[("embedding")] == pytest.approx([5, 1])


def test_the_gain_rule_reads_the_prior_first_and_its_own_answers_outweigh_it(make_robot):
    ctx, _, _ = make_robot(FakeWorld([]), ScriptedHuman([]), relation_rule="gain")
    opts = [Option(ctx.ontology.relation("HasMat"), set(), ["metal.m"]),
            Option(ctx.ontology.relation("ObjUsedTo"), set(), ["pour.a"])]
    assert ctx.worth_prior is None  # a context made by hand: the run's tallies alone
    before = open_pays(ctx, "HasMat", False)
    ctx.worth_prior = worth_prior.parse(_table(), "t.json", weight=10)
    assert open_pays(ctx, "HasMat", False) > before > open_pays(ctx, "ObjUsedTo", False)
    assert follow_up_pays(ctx, "HasMat") < 0.5 and confirms(ctx, Group.EMBEDDING) == pytest.approx(3 / 12)
    assert RELATION_RULES["gain"](ctx, "mug.o", None, opts).relation.name == "HasMat"  # before any answer
    worth = ctx.memory.worth
    worth.opened[("HasMat", False)] = [60, 0]  # this home's people say nothing of materials
    worth.opened[("ObjUsedTo", False)] = [60, 50]  # and much of uses
    assert RELATION_RULES["gain"](ctx, "mug.o", None, opts).relation.name == "ObjUsedTo"


def test_none_or_a_weight_of_nothing_reads_no_table_and_the_shipped_one_reads():
    assert worth_prior.load("none", 25) is None and worth_prior.load("homes", 0) is None
    homes = worth_prior.load("homes", 25)
    assert homes is not None and homes.weight == 25 and homes.source.endswith("homes.json")
    relations = {r for r, _ in homes.opened}
    assert {"HasMat", "ObjInRoom", "ObjOnLoc", "ObjCanBe"} <= relations
    assert all(0.0 <= q <= 1.0 for q in homes.opened.values())
    data = json.loads(worth_prior.HOMES.read_text())
    assert "seeds 201-216" in data["about"]  # seeds no report uses


@pytest.mark.parametrize(("data", "says"), [
    ({"opened": {}}, "with the objects opened, followed, guessed"),
    (_table(opened={"HasMat": {"none": [3, 5]}}), "opened.HasMat.none: expected [asked, paid]"),
    (_table(opened={"HasMat": {"sometimes": [3, 1]}}), "opened.HasMat: expected an object"),
    (_table(followed={"HasMat": "many"}), "followed.HasMat: expected [asked, paid]"),
    (_table(guessed={"embedding": [1.5, 1]}), "guessed.embedding: expected [asked, paid]"),
])
def test_a_bad_table_is_refused_naming_the_file_and_the_entry(tmp_path, data, says):
    path = tmp_path / "prior.json"
    path.write_text(json.dumps(data))
    with pytest.raises(UserError, match=str(path)) as e:
        worth_prior.load(str(path), 25)
    assert says in str(e.value)


def test_a_missing_or_unreadable_table_names_the_setting(tmp_path):
    with pytest.raises(UserError, match=r"\[run\] worth_prior = .*no such file"):
        worth_prior.load(str(tmp_path / "nope.json"), 25)
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(UserError, match="is not a JSON table"):
        worth_prior.load(str(tmp_path / "bad.json"), 25)


def test_a_table_sums_the_runs_tallies_key_by_key_and_reads_back():
    a, b = Worth(), Worth()
    a.opened[("HasMat", True)] = [3, 1]
    b.opened[("HasMat", True)] = [2, 2]
    b.opened[("HasMat", False)] = [4, 0]
    a.followed["ObjCanBe"] = [1, 1]
    b.guessed[Group.EXPERIENCE] = [5, 3]
    data = worth_prior.table([a, b], about="two homes")
    assert data["opened"] == {"HasMat": {"known": [5, 3], "none": [4, 0]}}
    assert data["followed"] == {"ObjCanBe": [1, 1]} and data["guessed"] == {"experience": [5, 3]}
    back = worth_prior.parse(json.loads(json.dumps(data)), "x", 1.0)
    assert back.opened == {("HasMat", True): 0.6, ("HasMat", False): 0.0} and back.guessed == {"experience": 0.6}


def test_the_config_refuses_a_table_that_is_not_there_before_a_run_is_made(tmp_path):
    from bt_robot.config import RunConfig

    with pytest.raises(UserError, match=r"run.worth_prior = 'home' is neither .*did you mean 'homes'"):
        RunConfig(worth_prior="home").validate()
    (tmp_path / "t.json").write_text(json.dumps(_table()))
    assert RunConfig(worth_prior=str(tmp_path / "t.json")).validate().worth_prior.endswith("t.json")
    assert RunConfig().validate().worth_prior == "homes" and RunConfig(worth_prior="none").validate()
