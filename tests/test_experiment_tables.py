"""The scoring of ``experiment mistakes`` and the paired tables of ``experiment fleet``, on run
directories and figures written by hand (so each expected figure is worked out here)."""

import json
import math

import pytest

from bt_robot.experiments import fleet, mistakes
from bt_robot.experiments.mistakes import REFERENCE, RunScore
from bt_robot.stats import mean_ci


def _jsonl(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


def test_a_run_is_scored_against_the_household_truth(tmp_path):
    truth = {("mug.o", "ObjInRoom", "kitchen.r"), ("mug.o", "HasMat", "ceramic.m")}
    fact = lambda h, r, t, new: {"head": h, "relation": r, "tail": t, "source": "x", "session": 1, "new": new}  # noqa: E731
    _jsonl(tmp_path / "facts.jsonl", [fact("mug.o", "ObjInRoom", "kitchen.r", True),
                                      fact("mug.o", "HasMat", "ceramic.m", True),
                                      fact("mug.o", "HasMat", "plastic.m", True),  # false: the truth lacks it
                                      fact("cup.o", "HasMat", "glass.m", False)])  # the prior's: not counted
    _jsonl(tmp_path / "qa.jsonl", [{"kind": "yes_no"}, {"kind": "open"}, {"kind": "yes_no"}])
    _jsonl(tmp_path / "beliefs.jsonl", [{"status": "doubted"}, {"status": "retracted"}, {"status": "held"},
                                        {"status": "retracted"}, {"person": "ana", "sensitivity": 0.9}])
    _jsonl(tmp_path / "sessions.jsonl", [{"session": 0, "home_exam": {"mrr": 0.1}},
                                         {"session": 1, "home_exam": {"mrr": 0.4}}])
    s = mistakes.score_run(tmp_path, truth)
    # every row of qa.jsonl is a question: an open one, a follow-up or a check-back counts as one
    assert s == RunScore(new=3, false=1, questions=3, home_mrr=0.4, doubted=1, retracted=2)
    assert s.true == 2 and s.false_share == pytest.approx(1 / 3)
    assert math.isnan(RunScore(0, 0, 0, None, 0, 0).false_share)


def test_the_mistakes_table_takes_each_seeds_ratio_to_the_error_free_run_of_that_seed():
    ref = [RunScore(new=10, false=0, questions=20, home_mrr=0.5, doubted=0, retracted=0),
           RunScore(new=8, false=0, questions=10, home_mrr=0.3, doubted=0, retracted=0)]
    belief = [RunScore(new=6, false=1, questions=30, home_mrr=0.4, doubted=2, retracted=1),
              RunScore(new=4, false=0, questions=20, home_mrr=None, doubted=0, retracted=1)]
    md, figures = mistakes.table({REFERENCE: ref, "belief, error 0.2, 1 person": belief})
    f = figures["belief, error 0.2, 1 person"]
    assert f["question_ratio"].mean == pytest.approx((30 / 20 + 20 / 10) / 2)  # 1.75; a ratio of means would be 1.67
    assert f["true_ratio"].mean == pytest.approx((5 / 10 + 4 / 8) / 2)
    assert f["false_share"].mean == pytest.approx((1 / 6 + 0) / 2)
    assert f["home_mrr"].mean == pytest.approx(0.4) and f["home_mrr"].n == 1  # a run without an exam left out
    assert figures[REFERENCE]["question_ratio"].mean == 1.0
    row = next(line for line in md.splitlines() if line.startswith("| belief"))
    assert "| 1.750 ± " in row and "| 5.0 ± " in row and row.count("|") == 11


def test_the_mistakes_floor_and_ceiling_are_each_seeds_and_the_share_of_the_way_is_per_seed(tmp_path, monkeypatch):
    import types

    from bt_robot import exam
    from bt_robot.experiments import bounds

    dirs = {REFERENCE: [tmp_path / "ref0", tmp_path / "ref1"], "belief": [tmp_path / "b0", tmp_path / "b1"]}
    seed_of = {d: i for ds in dirs.values() for i, d in enumerate(ds)}
    per_seed = [{"floor": 0.5, "ceiling": 0.7}, {"floor": 0.4, "ceiling": 0.8}]
    monkeypatch.setattr(bounds, "bounds", lambda d: per_seed[seed_of[d]])
    monkeypatch.setattr(exam, "read_exam", lambda folder: types.SimpleNamespace(digest=seed_of[folder.parent]))
    run = lambda mrr: RunScore(new=1, false=0, questions=1, home_mrr=mrr, doubted=0, retracted=0)  # noqa: E731
    scores = {REFERENCE: [run(0.6), run(0.6)], "belief": [run(0.55), run(0.7)]}
    md, figures = mistakes.bounds_table(dirs, scores)
    assert figures["floor"]["mean"] == pytest.approx(0.45) and figures["ceiling"]["mean"] == pytest.approx(0.75)
    assert figures["belief"]["share_of_way"][0] == pytest.approx((0.25 + 0.75) / 2)  # per seed, not of the means
    assert figures[REFERENCE]["share_of_way"][0] == pytest.approx((0.5 + 0.5) / 2)
    assert "| belief | 0.450 ± " in md and "| 0.50 ± " in md
    monkeypatch.setattr(exam, "read_exam", lambda folder: types.SimpleNamespace(digest=folder.parent.name))
    with pytest.raises(ValueError, match="another exam"):
        mistakes.bounds_table(dirs, scores)


def _records(path, mrrs, questions, pooled=None):
    _jsonl(path / "sessions.jsonl", [{"session": s, "home_exam": {"mrr": m}, "questions": q,
                                      **({"fleet_facts": pooled[s]} if pooled else {})}
                                     for s, (m, q) in enumerate(zip(mrrs, questions))])


def test_the_fleet_table_pairs_each_home_with_itself_alone(tmp_path):
    pairs = {k: {"alone": tmp_path / f"seed{k}" / "alone", "fleet": tmp_path / f"seed{k}" / "fleet"} for k in (1, 2)}
    # home_0 (a founder) and home_1 (a new home), each alone and in the fleet, after sessions 0 and 1
    _records(pairs[1]["alone"] / "home_0", [0.2, 0.3], [0, 10])
    _records(pairs[1]["fleet"] / "home_0", [0.2, 0.5], [0, 8], pooled=[0, 4])
    _records(pairs[2]["alone"] / "home_0", [0.1, 0.6], [0, 12])
    _records(pairs[2]["fleet"] / "home_0", [0.1, 0.7], [0, 12], pooled=[0, 6])
    _records(pairs[1]["alone"] / "home_1", [0.1, 0.2], [0, 9])
    _records(pairs[1]["fleet"] / "home_1", [0.3], [0])  # cut short: its session 1 has no pair
    _records(pairs[2]["alone"] / "home_1", [0.1, 0.2], [0, 9])
    _records(pairs[2]["fleet"] / "home_1", [0.4, 0.5], [0, 7])
    md = fleet.paired_table(pairs, [1, 2], {"founders": ["home_0"], "new homes": ["home_1"]}, fleet.Design(sessions=1))
    rows = {tuple(c.strip() for c in line.split("|")[1:3]): [c.strip() for c in line.split("|")[3:-1]]
            for line in md.splitlines()[2:]}
    # founders after session 1: alone 0.3 and 0.6, in the fleet 0.5 and 0.7, each home minus itself 0.2 and 0.1
    alone, fleet_, diff, q_alone, q_fleet, taken = rows[("founders", "1")]
    assert alone.startswith("0.450 ± ") and fleet_.startswith("0.600 ± ")
    assert diff == mean_ci([0.5 - 0.3, 0.7 - 0.6]).fmt(3)  # paired: the interval of the two differences
    assert q_alone.startswith("11 ± ") and q_fleet.startswith("10 ± ") and taken.startswith("5.0 ± ")
    assert rows[("founders", "0")][2] == "0.000 ± 0.000"  # nothing pooled before the first session
    # the new home's session 1: only seed 2 has both sides
    assert rows[("new homes", "1")][:3] == ["0.200 (1 seed)", "0.500 (1 seed)", "0.300 (1 seed)"]


def test_the_parts_table_pairs_the_general_and_the_place_facts_apart():
    def parts(general, places):
        return [{"session": float(s), "general": g, "places": p} for s, (g, p) in enumerate(zip(general, places))]

    homes = [(parts([0.2, 0.3], [0.5, 0.5]), parts([0.2, 0.6], [0.5, 0.4])),
             (parts([0.1, 0.2], [0.4, None]), parts([0.1, 0.4], [0.4, 0.6])),
             (parts([0.3, 0.3], [0.6, 0.6]), parts([0.3, 0.3], [0.6, 0.6]))]
    md, data = fleet.parts_table({"founders": homes})
    general_1 = data["founders"]["general"][1]
    assert general_1[0] == pytest.approx(((0.6 - 0.3) + (0.4 - 0.2) + 0.0) / 3)
    assert general_1[1] < general_1[0] < general_1[2]
    places_1 = data["founders"]["places"][1]  # the home without a place figure alone is left out of the pair
    assert places_1[0] == pytest.approx(((0.4 - 0.5) + 0.0) / 2)
    assert "| founders | 1 | general | 0.267 ± " in md and "| founders | 0 | places | 0.500 ± " in md


def test_the_fleet_experiments_sizes_are_reported_only_where_they_are_not_the_defaults():
    assert fleet.Design().as_json() == {"homes": 3, "join": 2, "sessions": 3, "objects": 30}  # fleet_exam.json as before
    assert fleet.sizes(fleet.Design()) == ""  # the report's words as before
    assert fleet.Design(objects=12).as_json()["objects"] == 12
    assert fleet.Design(facts_per_session=6).as_json()["facts_per_session"] == 6
    assert fleet.sizes(fleet.Design(objects=12, facts_per_session=6)) == " but 12 objects a home and 6 new facts a session"
    assert fleet.sizes(fleet.Design(facts_per_session=15)) == " but 15 new facts a session"  # given: named
