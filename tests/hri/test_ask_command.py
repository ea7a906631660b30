"""bt-robot ask: against a run directory's on-disk KB and saved model."""

from datetime import datetime, timedelta, timezone

import pytest

from bt_robot.cli import main

NOW = datetime(2026, 12, 13, 12, 31, tzinfo=timezone.utc)


@pytest.fixture
def run_dir(tmp_path):
    from bt_robot.kb import KnowledgeBase, Observation

    d = tmp_path / "run-1"
    with KnowledgeBase.open(d / "kb") as kb:
        kb.begin_session(1)
        kb.record_observation(Observation("mug_2", "mug.o", "countertop_1", "countertop.l", "kitchen_1",
                                          "kitchen.r", "on", NOW - timedelta(hours=2), (0.0, 0.0, 0.9)))
        kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r")])
    return d


def test_ask_answers_from_the_run(run_dir, capsys):
    assert main(["ask", "--run", str(run_dir), "--now", NOW.isoformat(), "where is the mug?"]) == 0
    assert capsys.readouterr().out.strip() == "I saw mug_2 on the kitchen countertop at 10:31 (2 hours ago)."


def test_ask_defaults_now_to_the_runs_last_sighting(run_dir, capsys):
    assert main(["ask", "--run", str(run_dir), "where", "is", "mug_2"]) == 0
    assert "(just now)" in capsys.readouterr().out


def test_ask_general_without_a_model(run_dir, capsys):
    assert main(["ask", "--run", str(run_dir), "--json", "where are mugs usually?"]) == 0
    out = capsys.readouterr().out
    assert '"route": "general"' in out and "kitchen" in out


def test_ask_with_a_saved_model(run_dir, capsys):
    from bt_robot.kge import ContinualLearner, KGEConfig

    lr = ContinualLearner(KGEConfig(dim=8, epochs=2, patience=2))
    lr.learn_session([("mug.o", "ObjInRoom", "kitchen.r"), ("laptop.o", "ObjInRoom", "living_room.r"),
                      ("cup.o", "ObjInRoom", "kitchen.r")])
    lr.save(run_dir / "model" / "session_1")
    (run_dir / "model" / "LATEST").write_text("session_1\n")
    assert main(["ask", "--run", str(run_dir), "--json", "where are cups usually?"]) == 0
    out = capsys.readouterr().out
    assert '"predictions": [' in out and '"score"' in out


def test_ask_bad_run_dir_is_a_clear_error(tmp_path, capsys):
    assert main(["ask", "--run", str(tmp_path / "nope"), "where is the mug?"]) == 2
    assert "no such run directory" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["ask", "--run", str(tmp_path / "empty"), "where is the mug?"]) == 2
    assert "has no kb/" in capsys.readouterr().err


def test_ask_without_runs_says_how_to_start_one(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["ask", "where is the mug?"]) == 2
    assert "bt-robot run" in capsys.readouterr().err


def test_ask_bad_now(run_dir, capsys):
    assert main(["ask", "--run", str(run_dir), "--now", "noon", "where is the mug?"]) == 2
    assert "ISO 8601" in capsys.readouterr().err


def test_ask_while_the_kb_is_in_use_points_to_the_live_view(run_dir, capsys):
    from bt_robot.errors import UserError
    from bt_robot.kb import KnowledgeBase

    held = KnowledgeBase.open(run_dir / "kb", create=False)
    try:
        with pytest.raises(UserError, match="in use"):  # a KB directory has one owner, even in one process
            KnowledgeBase.open(run_dir / "kb", create=False)
        assert main(["ask", "--run", str(run_dir), "where is the mug?"]) == 2
        assert "live view" in capsys.readouterr().err
    finally:
        held.close()


def test_a_question_answered_from_experience_does_not_load_the_model(run_dir):
    import subprocess
    import sys

    from bt_robot.kge import ContinualLearner, KGEConfig

    lr = ContinualLearner(KGEConfig(dim=8, epochs=2, patience=2))
    lr.learn_session([("mug.o", "ObjInRoom", "kitchen.r"), ("cup.o", "ObjInRoom", "kitchen.r")])
    lr.save(run_dir / "model" / "session_1")
    (run_dir / "model" / "LATEST").write_text("session_1\n")
    probe = ("import sys; from bt_robot.cli import main; code = main(sys.argv[1:]); "
             "print('TORCH', 'torch' in sys.modules, code)")
    out = {}
    for q in ("where is the mug?", "where are cups usually?"):
        res = subprocess.run([sys.executable, "-c", probe, "ask", "--run", str(run_dir), q], capture_output=True, text=True)
        out[q] = res.stdout.strip().splitlines()
    assert out["where is the mug?"][-1] == "TORCH False 0" and "I saw mug_2" in out["where is the mug?"][0]
    assert out["where are cups usually?"][-1] == "TORCH True 0"  # a general question reads the model
