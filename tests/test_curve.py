"""The learning-curve analysis on curves made by hand: each seed's own crossing, never
extrapolated, paired by seed against the reference; what the questions bought; intervals."""

import json
import math

import numpy as np

from bt_robot.experiments.curve import SeedCurve, asking_table, grid_for, measure, reach_table
from bt_robot.stats import bootstrap, mean_ci, paired_bootstrap


def _curve(qs, mrrs):
    v = np.array(mrrs, dtype=float)
    return SeedCurve(np.array(qs, dtype=float), {"home exam MRR": v, "home exam Hits@10": v, "THOR_U test MRR": v})


def test_a_seeds_crossing_is_interpolated_between_session_ends_and_never_extrapolated():
    c = _curve([0, 10, 20], [0.2, 0.4, 0.5])
    assert np.allclose(c.at("home exam MRR", np.array([5.0, 15.0])), [0.3, 0.45])
    assert math.isclose(c.questions_to("home exam MRR", 0.3), 5.0)
    assert math.isclose(c.questions_to("home exam MRR", 0.45), 15.0)
    assert c.questions_to("home exam MRR", 0.1) == 0.0  # the prior already reaches it
    assert math.isinf(c.questions_to("home exam MRR", 0.55))  # beyond its end: not reached, not held flat
    dip = _curve([0, 10, 20, 30], [0.2, 0.5, 0.3, 0.45])
    assert math.isclose(dip.questions_to("home exam MRR", 0.45), 10 * 0.25 / 0.3)  # the first crossing


def test_the_grid_ends_at_the_fewest_questions_a_seed_asked():
    cs = [_curve([0, 10, 20], [0.2, 0.4, 0.6]), _curve([0, 10, 30], [0.2, 0.6, 0.6])]
    assert grid_for(cs, step=1.0)[-1] == 20


def test_a_setting_that_learns_twice_as_fast_needs_half_the_questions_paired_by_seed():
    slow = [_curve([0, 50, 100], [0.2, 0.3 + 0.01 * k, 0.5 + 0.01 * k]) for k in range(5)]
    fast = [_curve([0, 25, 50], [0.2, 0.4 + 0.01 * k, 0.6 + 0.01 * k]) for k in range(5)]
    md, found = reach_table({"slow": slow, "fast": fast}, "slow")
    assert abs(found["target"] - 0.52) < 1e-9 and found["reference_questions"] == [100.0] * 5
    assert np.allclose(found["fast"]["per_seed_questions"], 37.5)  # 25 + 25 * (0.1 / 0.2), each seed its own target
    assert math.isclose(found["fast"]["ratio"].mean, 0.375) and found["fast"]["ratio"].excludes(1.0)
    assert "slow" not in found and "| slow |" not in md  # the reference is not compared with itself
    assert "| fast | 5 |" in md and "5 of 5" in md
    rows = measure({"slow": slow})[0].per_session
    assert [r["questions"].mean for r in rows] == [0, 50, 100]


def test_pairing_by_seed_keeps_a_steady_ratio_narrow_however_much_the_seeds_differ():
    scale = [40, 80, 160, 320, 640, 1280]  # homes that need very different numbers of questions
    ref = [_curve([0, s, 2 * s], [0.2, 0.4, 0.6]) for s in scale]
    half = [_curve([0, s / 2, s], [0.2, 0.4, 0.6]) for s in scale]
    _, found = reach_table({"ref": ref, "half": half}, "ref")
    r = found["half"]["ratio"]
    assert math.isclose(r.mean, 0.5) and r.high - r.low < 1e-9  # unpaired, it would span several-fold


def test_a_seed_that_misses_the_target_is_not_reached_and_the_median_says_so_only_for_half():
    ref = [_curve([0, 10, 20], [0.2, 0.4, 0.6]) for _ in range(4)]
    one_miss = [_curve([0, 10, 20], [0.2, 0.6, 0.6])] * 3 + [_curve([0, 10, 20], [0.2, 0.3, 0.4])]
    md, found = reach_table({"ref": ref, "x": one_miss}, "ref")
    assert math.isinf(found["x"]["per_seed_questions"][3]) and "3 of 4" in md
    assert math.isclose(found["x"]["ratio"].mean, 0.5) and math.isinf(found["x"]["ratio"].high)
    md, found = reach_table({"ref": ref, "x": one_miss[2:] + one_miss[3:] * 2}, "ref")  # 3 of 4 miss
    assert "not reached" in md
    assert math.isinf(found["x"]["ratio"].mean)


def test_a_mean_interval_narrows_with_more_seeds_and_a_bootstrap_counts_misses_as_infinite():
    rng = np.random.default_rng(0)
    few, many = mean_ci(list(rng.normal(0.5, 0.1, 5))), mean_ci(list(rng.normal(0.5, 0.1, 50)))
    assert few.half > many.half > 0 and few.low < few.mean < few.high
    iv = bootstrap([[1.0, 2.0, math.inf]], lambda g: float(np.mean(g)))
    assert math.isinf(iv.high) and iv.low >= 1.0
    iv = paired_bootstrap([[1.0, 2.0, math.inf, 1.5]], lambda g: float(np.median(g)))
    assert math.isinf(iv.high) and 1.0 <= iv.low <= 1.5


def test_a_run_directorys_records_and_questions_make_its_curve_and_what_they_bought(tmp_path):
    recs = [{"session": 0, "prior": True, "home_exam": {"mrr": 0.3, "hits10": 0.5}, "thor_u_test": {"mrr": 0.4}},
            {"session": 1, "questions": 2, "train_facts": 2, "affirmed": 1,
             "home_exam": {"mrr": 0.35, "hits10": 0.55}, "thor_u_test": {"mrr": 0.41}},
            {"session": 2, "questions": 1, "train_facts": 1, "home_exam": {"mrr": 0.4, "hits10": 0.6},
             "thor_u_test": {"mrr": 0.42}}]
    (tmp_path / "sessions.jsonl").write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    qa = [{"session": 1, "outcome": o} for o in ("confirmed", "unknown", "rejected", "corrected")]
    qa += [{"session": 2, "outcome": o} for o in ("unknown", "confirmed")]
    (tmp_path / "qa.jsonl").write_text("\n".join(json.dumps(r) for r in qa) + "\n")
    c = SeedCurve.from_run(tmp_path)
    assert list(c.questions) == [0, 4, 6]  # rows of qa.jsonl, not the records' yes/no count
    assert list(c.values["home exam Hits@10"]) == [0.5, 0.55, 0.6]
    assert c.counts == {"qa_rows": 6.0, "dont_know": 2.0, "new_facts": 3.0, "affirmed": 1.0}
    md, got = asking_table({"x": [c, c]})
    assert math.isclose(got["x"]["facts_per_question"].mean, 0.5) and math.isclose(got["x"]["dont_know_share"].mean, 1 / 3)
    assert "| x | 2 | 6" in md


def test_the_no_prior_setting_is_the_runs_default_rule():
    from bt_robot.config import RunConfig
    from bt_robot.experiments.curve import settings_for

    (*_, last) = settings_for(["random"], no_prior=True)
    rule = RunConfig().relation_rule
    assert last.label == f"{rule}, no prior" and last.run == {"relation_rule": rule, "prior": "none"}


def test_a_continued_run_is_read_for_the_crossing_only_and_the_reference_never():
    ref = [_curve([0, 50, 100], [0.2, 0.4, 0.6]) for _ in range(3)]
    short = [_curve([0, 20, 40], [0.2, 0.5, 0.55]) for _ in range(3)]  # stops below the target
    cont = [_curve([0, 20, 40, 60], [0.2, 0.5, 0.55, 0.65]) for _ in range(3)]  # its first points are its own
    md, found = reach_table({"ref": ref, "x": short}, "ref")
    assert math.isinf(found["x"]["ratio"].mean) and "0 of 3" in md
    md, found = reach_table({"ref": ref, "x": short}, "ref", longer={"x": cont, "ref": [_curve([0, 1], [0.2, 0.9])] * 3})
    assert np.allclose(found["x"]["per_seed_questions"], 40 + 20 * 0.05 / 0.1)  # crossed in the continued sessions
    assert found["reference_questions"] == [100.0] * 3  # the reference's own curve, never a continued one
    assert "| x | 3 | 0.550 (40) | 3 of 3 |" in md  # the final columns stay the run's own


def test_a_run_continued_past_its_end_keeps_its_first_sessions_question_for_question(tmp_path):
    import subprocess
    import sys

    from bt_robot.experiments.curve import run_longer

    d = tmp_path / "gain" / "seed5"
    d.parent.mkdir()
    subprocess.run([sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--scene", "small", "--seed", "5",
                    "--sessions", "1", "--run-dir", str(d)], check=True, capture_output=True)
    got = run_longer({"random": [d], "gain": [d]}, "random", 1, jobs=1, log=lambda s: None)
    assert list(got) == ["gain"] and got["gain"] == [tmp_path / "gain" / "seed5+1"]
    cont = got["gain"][0]
    own, more = SeedCurve.from_run(d), SeedCurve.from_run(cont)
    assert len(own.questions) == 2 and len(more.questions) == 3  # session 0, 1 and the continued 2
    assert np.array_equal(more.questions[:2], own.questions) and more.questions[2] >= own.questions[1]
    rows = (d / "qa.jsonl").read_text().splitlines()
    assert (cont / "qa.jsonl").read_text().splitlines()[:len(rows)] == rows
    assert run_longer({"gain": [d]}, "random", 1, jobs=1, log=lambda s: None) == got  # done: not run again
