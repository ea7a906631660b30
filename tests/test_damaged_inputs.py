"""Damaged run directories and small input defects: a one-line error naming the file and what
to do, never a traceback."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from bt_robot.cli import main
from bt_robot.errors import DataFileError, UserError

sys.path.insert(0, str(Path(__file__).parent / "kge"))


def _checkpoint(tmp_path: Path) -> Path:
    from kge_testdata import grid_graph, tiny_config

    from bt_robot.kge import ContinualLearner

    learner = ContinualLearner(tiny_config(epochs=1))
    learner.learn_session(grid_graph("a"))
    model = tmp_path / "run" / "model"
    for n in (1, 2):
        learner.save(model / f"session_{n}")
    (model / "LATEST").write_text("session_2")
    return model / "session_2"


def test_a_truncated_checkpoint_names_the_file_and_the_way_back(tmp_path):
    from bt_robot.integrity import load_checkpoint

    d = _checkpoint(tmp_path)
    state = d / "state.pt"
    state.write_bytes(state.read_bytes()[: state.stat().st_size // 2])
    with pytest.raises(UserError) as exc:
        load_checkpoint(d)
    msg = str(exc.value)
    assert f"{state}: the model checkpoint is damaged" in msg and "write session_1 into" in msg
    assert "\n" not in msg
    assert load_checkpoint(d.parent / "session_1").session == 1  # the older one still loads


def test_ask_on_a_run_with_a_damaged_checkpoint(tmp_path, capsys):
    from bt_robot.kb import KnowledgeBase

    d = _checkpoint(tmp_path)
    (d / "state.pt").write_bytes(b"\x00garbage")
    with KnowledgeBase.open(tmp_path / "run" / "kb") as kb:
        kb.begin_session(1)
    assert main(["ask", "--run", str(tmp_path / "run"), "what is a mug used for?"]) == 2
    err = capsys.readouterr().err
    assert "state.pt: the model checkpoint is damaged" in err and "Traceback" not in err


@pytest.mark.parametrize("content", [b"{\"clock_elapsed\": 12", b"\xff\xfe\x00", b"[1, 2]", b'{"battery": "x"}'])
def test_a_damaged_state_json_on_resume(tmp_path, content):
    from bt_robot.robot import RobotRun

    (tmp_path / "state.json").write_bytes(content)
    run = RobotRun.__new__(RobotRun)
    run.run_dir, run.resume = tmp_path, True
    run.world = SimpleNamespace(clock=SimpleNamespace(elapsed=0.0), battery=SimpleNamespace(level=1.0))
    with pytest.raises(UserError, match=r"state.json: damaged .*delete it to resume"):
        run._restore_state()


@pytest.mark.parametrize("name", ["scene.json", "robot.jsonl", "tree.jsonl", "facts.jsonl"])
def test_view_of_a_run_with_a_binary_file(tmp_path, name, capsys):
    from bt_robot.viz import load_recording

    run = tmp_path / "run"
    run.mkdir()
    (run / "scene.json").write_text("[]")
    (run / name).write_bytes(b"[\n\x89PNG\r\n\x1a\n\xff\xd8")
    with pytest.raises(DataFileError, match=rf"{name}:2: not UTF-8 text \(byte 0x89\): the file is damaged"):
        load_recording(run)
    assert main(["view", str(run), "--port", "0"]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err


def test_train_model_dir_that_is_a_file_is_refused_before_training(tmp_path, capsys):
    tsv = tmp_path / "t.tsv"
    tsv.write_text("a.o\tR\tb.o\n")
    target = tmp_path / "model"
    target.write_text("not a directory")
    assert main(["train", "--train", str(tsv), "--model-dir", str(target)]) == 2
    assert "--model-dir" in (err := capsys.readouterr().err) and "a file is there" in err
    assert target.read_text() == "not a directory"
    assert main(["train", "--train", str(tsv), "--model-dir", str(target / "sub")]) == 2
    assert "is a file, so no directory can be made under it" in capsys.readouterr().err


def test_a_line_separator_inside_a_tsv_field_keeps_the_line_numbers(tmp_path):
    from bt_robot.tsv import read_tsv

    p = tmp_path / "x.tsv"
    p.write_text("a.o\tR\tb\u2028c.o\nd.o\tR\n", encoding="utf-8")
    with pytest.raises(DataFileError, match=r"x.tsv:2: expected 3 tab-separated columns"):
        read_tsv(p)
    p.write_text("a.o\tR\tb\u2028c.o\n\x0cd.o\tR\te.o\n", encoding="utf-8")
    assert read_tsv(p) == [(1, ("a.o", "R", "b\u2028c.o")), (2, ("d.o", "R", "e.o"))]


def test_snapshot_output_under_a_file(tmp_path, capsys):
    blocker = tmp_path / "passwd"
    blocker.write_text("x")
    assert main(["scene", "snapshot", "small", "--no-render", "-o", str(blocker / "x.png")]) == 2
    assert "is a file, so x.png cannot be written under it" in capsys.readouterr().err
