"""The learning-curve analysis on curves made by hand: crossings, the flat tail, ratios and intervals."""

import json
import math

import numpy as np

from bt_robot.experiments.curve import SeedCurve, grid_for, measure, questions_to_reach, reach_table
from bt_robot.stats import bootstrap, mean_ci


def _curve(qs, mrrs):
    v = np.array(mrrs, dtype=float)
    return SeedCurve(np.array(qs, dtype=float), {"home exam MRR": v, "home exam Hits@10": v, "THOR_U test MRR": v})


def test_a_seed_curve_is_interpolated_between_sessions_and_held_after_its_last():
    c = _curve([0, 10, 20], [0.2, 0.4, 0.5])
    assert np.allclose(c.at("home exam MRR", np.array([5.0, 15.0, 40.0])), [0.3, 0.45, 0.5])


def test_questions_to_reach_is_the_mean_curves_first_crossing():
    cs = [_curve([0, 10, 20], [0.2, 0.4, 0.6]), _curve([0, 10, 20], [0.2, 0.6, 0.6])]
    grid = grid_for(cs, step=1.0)
    assert grid[-1] == 20
    assert questions_to_reach(cs, "home exam MRR", 0.5, grid) == 10  # mean 0.2 -> 0.5 at 10
    assert math.isinf(questions_to_reach(cs, "home exam MRR", 0.7, grid))


def test_a_setting_that_learns_twice_as_fast_needs_half_the_questions():
    slow = [_curve([0, 50, 100], [0.2, 0.3 + 0.01 * k, 0.5 + 0.01 * k]) for k in range(5)]
    fast = [_curve([0, 25, 50], [0.2, 0.4 + 0.01 * k, 0.6 + 0.01 * k]) for k in range(5)]
    md, found = reach_table({"slow": slow, "fast": fast}, "slow")
    assert abs(found["target"] - 0.52) < 1e-9
    assert found["fast"]["ratio"].mean < 0.5 and found["fast"]["ratio"].excludes(1.0)
    assert found["slow"]["ratio"].mean == 1.0
    assert "| fast | 5 |" in md
    rows = measure({"slow": slow})[0].per_session
    assert [r["questions"].mean for r in rows] == [0, 50, 100]


def test_a_mean_interval_narrows_with_more_seeds_and_a_bootstrap_counts_misses_as_infinite():
    rng = np.random.default_rng(0)
    few, many = mean_ci(list(rng.normal(0.5, 0.1, 5))), mean_ci(list(rng.normal(0.5, 0.1, 50)))
    assert few.half > many.half > 0 and few.low < few.mean < few.high
    iv = bootstrap([[1.0, 2.0, math.inf]], lambda g: float(np.mean(g)))
    assert math.isinf(iv.high) and iv.low >= 1.0


def test_a_run_directorys_records_make_its_curve(tmp_path):
    recs = [{"session": 0, "prior": True, "home_exam": {"mrr": 0.3, "hits10": 0.5}, "thor_u_test": {"mrr": 0.4}},
            {"session": 1, "questions": 40, "home_exam": {"mrr": 0.35, "hits10": 0.55}, "thor_u_test": {"mrr": 0.41}},
            {"session": 2, "questions": 30, "home_exam": {"mrr": 0.4, "hits10": 0.6}, "thor_u_test": {"mrr": 0.42}}]
    (tmp_path / "sessions.jsonl").write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    c = SeedCurve.from_run(tmp_path)
    assert list(c.questions) == [0, 40, 70] and list(c.values["home exam Hits@10"]) == [0.5, 0.55, 0.6]
