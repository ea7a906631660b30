"""A run's exams on resume are read back from RUN_DIR/exam, a changed data set is refused, and the
ranking filter is the household's truth, not the KB's contents."""

import types

import pytest

from bt_robot.errors import UserError
from bt_robot.exam import SOURCE, open_exam, read_exam, truth_filter
from bt_robot.sessions import SessionManager
from bt_robot.tsv import write_tsv

TRAIN = [(f"c{i}.o", "ObjUsedTo", f"a{j}.a") for i in range(6) for j in range(4)]
VALID = [("v.o", "HasMat", "wood.m")]
TEST = [("t.o", "HasMat", "glass.m")]
CLASSES = [f"c{i}.o" for i in range(3)]


def _open(folder, resume, train=TRAIN, seed=4):
    return open_exam(folder, resume, CLASSES, [("c0.o", "ObjInRoom", "kitchen.r")], train, VALID, TEST,
                     prior=train[:4], share=0.5, seed=seed)


def test_a_resumed_run_reads_its_exam_back_and_refuses_a_changed_data_set(tmp_path):
    first = _open(tmp_path, resume=False)
    assert first.home and first.digest and (tmp_path / SOURCE).is_file()
    # what the resume uses is what the files hold: the first home fact dropped by hand is gone
    write_tsv(tmp_path / "home.tsv", first.home[1:])
    again = _open(tmp_path, resume=True)
    assert again.home == first.home[1:] and again.general == first.general and again.home_pool == first.home_pool
    with pytest.raises(UserError, match=r"source\.json: this run's exams were drawn from another data set"):
        _open(tmp_path, resume=True, train=TRAIN[:-1])
    with pytest.raises(UserError, match="another data set"):
        _open(tmp_path, resume=True, seed=5)


def test_a_run_from_before_the_digest_is_checked_against_the_exam_drawn_again(tmp_path):
    first = _open(tmp_path, resume=False)
    (tmp_path / SOURCE).unlink()
    assert _open(tmp_path, resume=True).home == first.home  # the same data: accepted, and the digest written
    assert read_exam(tmp_path).digest == first.digest
    (tmp_path / SOURCE).unlink()
    with pytest.raises(UserError, match=r"home\.tsv: differs from the exam the data set gives now"):
        _open(tmp_path, resume=True, train=[t for t in TRAIN if t[0] != "c2.o"])


def test_the_ranking_filter_is_the_households_truth_not_the_kb(tmp_path):
    exam = _open(tmp_path, resume=False)
    false_fact = ("c0.o", "ObjUsedTo", "fly.a")  # a person said it, wrongly; the robot trained on it
    rows = [(*false_fact, "human-confirmed", 1), (*TRAIN[0], "prior", 0)]
    ctx = types.SimpleNamespace(kb=types.SimpleNamespace(fact_rows=lambda: rows))
    sm = SessionManager(ctx, tmp_path, exam, known_true=TRAIN, use_valid=True)
    filt = set(sm.filter_triples(rows))
    assert false_fact not in filt  # it counts against the robot on its exam
    assert filt == truth_filter(TRAIN, exam) and set(TRAIN) <= filt and exam.withheld <= filt
