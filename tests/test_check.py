"""Question ids that never collide across resumes, and `bt-robot check`, the integrity check."""

from __future__ import annotations

import json
import subprocess
import sys
from datetime import datetime, timedelta, timezone

import pytest

from bt_robot.cli import main
from bt_robot.integrity import check_kb
from bt_robot.kb import QA, Fact, KnowledgeBase

T0 = datetime(2026, 3, 1, 9, 0, tzinfo=timezone.utc)


def _qa(qid, text, answer, minutes, outcome="confirmed", tail="kitchen.r"):
    return QA(qid, text, "yes_no", T0 + timedelta(minutes=minutes), answer, T0 + timedelta(minutes=minutes + 1),
              "Anna", outcome, head="apple.o", relation="ObjInRoom", tail=tail)


def _fact(qid, tail="kitchen.r"):
    return Fact("apple.o", "ObjInRoom", tail, "human-confirmed", time=T0, person="Anna", question_id=qid)


def test_two_processes_give_different_question_ids():
    code = "from bt_robot.hri.questions import new_id; print(new_id(1), new_id(1))"
    ids = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
           for _ in range(2)]
    flat = ids[0] + ids[1]
    assert len(set(flat)) == 4, flat
    assert all(i.startswith("q1-") for i in flat)


@pytest.fixture(params=["memory", "oxigraph"])
def kb(request, tmp_path):
    with KnowledgeBase.open(":memory:" if request.param == "memory" else tmp_path / "kb") as k:
        k.begin_session(1)
        yield k


def test_a_whole_kb_passes(kb):
    kb.record_answer(_qa("q1-a-1", "Is the apple in the kitchen?", "yes", 0), _fact("q1-a-1"))
    kb.record_answer(_qa("q1-a-2", "Is the apple in the bathroom?", "no", 2, "rejected", "bathroom.r"))
    res = check_kb(kb)
    assert res.ok, res.lines()
    assert (res.questions, res.human_facts) == (2, 1)


def test_two_answers_under_one_id_are_found_merged(kb):
    kb.record_answer(_qa("q1-1", "Is the apple in the kitchen?", "yes", 0), _fact("q1-1"))
    kb.record_answer(_qa("q1-1", "Is the apple in the bathroom?", "on the countertop I think", 5, "rejected",
                         "bathroom.r"))
    res = check_kb(kb)
    assert res.count("merged") == 1
    assert "2 text" in res.problems["merged"][0] and "2 answerText" in res.problems["merged"][0]


def test_a_fact_naming_a_question_that_did_not_give_it(kb):
    kb.add_fact(_fact("q1-9"))  # no answer stored under q1-9
    kb.record_answer(_qa("q1-2", "Is the apple in the bathroom?", "no", 2, "rejected", "bathroom.r"))
    kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, question_id="q1-2"))
    res = check_kb(kb)
    assert res.count("provenance") == 2, res.lines()
    assert any("'q1-9', which is not stored" in m for m in res.problems["provenance"])
    assert any("'q1-2', which did not produce it" in m for m in res.problems["provenance"])


def test_a_fact_stored_twice_with_two_sessions_is_found_doubled(kb):
    kb.add_fact(_fact("q1-1"))
    kb.begin_session(2)
    kb._write([], kb._fact_quads(Fact("apple.o", "ObjInRoom", "kitchen.r", "human-confirmed", session=2,
                                      question_id="q2-5"))[1])
    res = check_kb(kb)
    assert res.count("doubled") >= 1, res.lines()


def test_check_of_what_is_not_a_run(tmp_path, capsys):
    assert main(["check", str(tmp_path)]) == 2
    assert "not a run directory" in capsys.readouterr().err


def _cli(*args):
    return [sys.executable, "-m", "bt_robot.cli", *args]


@pytest.mark.slow
def test_a_resumed_run_stores_every_answer_under_its_own_id(tmp_path):
    """The issue's reproduction: a short run, then a resume; before the fix the resumed process
    counted question ids from 1 again and its answers merged into the first process's."""
    run_dir = tmp_path / "R"
    for args in (("--scene", "small", "--sessions", "3", "--run-dir", str(run_dir), "--max-ticks", "300"),
                 ("--resume", str(run_dir), "--max-ticks", "300")):
        out = subprocess.run(_cli("run", "--no-render", *args), capture_output=True, text=True, timeout=600)
        assert out.returncode in (0, 3), out.stderr[-2000:]
    check = subprocess.run(_cli("check", str(run_dir)), capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "merged 0, provenance 0, doubled 0, sessions 0" in check.stdout
    rows = [json.loads(line) for line in (run_dir / "qa.jsonl").read_text().splitlines()]
    ids = [r["question_id"] for r in rows]
    assert len(rows) > 10 and len(ids) == len(set(ids))
    assert (run_dir / "starts").read_text().strip() == "2"  # each process's ids carry its start
    assert {i.split("-")[1] for i in ids} <= {"p1", "p2"} and any("-p1-" in i for i in ids)
    report = subprocess.run(_cli("report", str(run_dir)), capture_output=True, text=True, timeout=300)
    assert report.returncode == 0 and "check: ok" in report.stdout, report.stdout + report.stderr


@pytest.mark.slow
def test_a_session_whose_record_a_kill_cut_off_is_measured_again_at_the_resume(tmp_path):
    """The window the fault benchmark found: a kill after a session's checkpoint (and the KB's
    next session) but before its line in sessions.jsonl. Made here by removing that line."""
    run_dir = tmp_path / "R"
    out = subprocess.run(_cli("run", "--no-render", "--scene", "small", "--sessions", "1", "--facts-per-session", "3",
                              "--seed", "2", "--run-dir", str(run_dir)), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = (run_dir / "sessions.jsonl").read_text().splitlines()
    assert [json.loads(line)["session"] for line in lines] == [0, 1]
    (run_dir / "sessions.jsonl").write_text(lines[0] + "\n")
    broken = subprocess.run(_cli("check", str(run_dir)), capture_output=True, text=True, timeout=300)
    assert broken.returncode == 1 and "checkpoint of session 1, which sessions.jsonl does not record" in broken.stdout
    out = subprocess.run(_cli("run", "--resume", str(run_dir), "--no-render"), capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "session 1: its record was lost to a kill" in out.stdout
    records = [json.loads(line) for line in (run_dir / "sessions.jsonl").read_text().splitlines()]
    assert [r["session"] for r in records] == [0, 1] and records[1]["recovered"]
    assert records[1]["home_exam"] is None or 0.0 <= records[1]["home_exam"]["mrr"] <= 1.0
    assert records[1]["thor_u_test"]["mrr"] > 0.3  # measured on the session's model
    check = subprocess.run(_cli("check", str(run_dir)), capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stdout


@pytest.mark.slow
def test_a_checkpoint_missing_a_member_of_its_ensemble_is_found_and_a_resume_refuses_it(tmp_path):
    """The robot's embedding is an ensemble (builders.ROBOT_ENSEMBLE): each checkpoint holds its
    other members under members/<i>/; one gone is named by `check`, and a resume says which."""
    import shutil

    run_dir = tmp_path / "R"
    out = subprocess.run(_cli("run", "--no-render", "--scene", "small", "--sessions", "1", "--facts-per-session", "3",
                              "--seed", "2", "--run-dir", str(run_dir)), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    ck = run_dir / "model" / "session_1"
    assert (ck / "members" / "1" / "state.pt").is_file() and (ck / "members" / "2" / "state.pt").is_file()
    assert subprocess.run(_cli("check", str(run_dir)), capture_output=True, text=True, timeout=300).returncode == 0
    shutil.rmtree(ck / "members" / "2")
    broken = subprocess.run(_cli("check", str(run_dir)), capture_output=True, text=True, timeout=300)
    assert broken.returncode == 1 and "members/2: member 2 of the checkpoint's ensemble of 3 without state.pt" in broken.stdout
    again = subprocess.run(_cli("run", "--resume", str(run_dir), "--no-render", "--sessions", "2"), capture_output=True,
                           text=True, timeout=600)
    assert again.returncode == 2 and "members/2" in again.stderr, again.stderr[-2000:]
