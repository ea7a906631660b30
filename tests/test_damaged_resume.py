"""A damaged run directory is refused or repaired at ``--resume``, never half-resumed: a store log
cut short, a corrupt store file, a lost checkpoint or LATEST, a config.toml edited to another scene."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow


def _cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "bt_robot.cli", *args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A short run on the small scene: the prior trained (session 0), some answers, then stopped."""
    run_dir = tmp_path_factory.mktemp("damaged") / "R"
    out = _cli("run", "--no-render", "--scene", "small", "--sessions", "1", "--seed", "3", "--max-ticks", "250",
               "--run-dir", str(run_dir))
    assert out.returncode in (0, 3), out.stderr[-2000:]
    return run_dir


@pytest.fixture
def run_dir(made, tmp_path):
    copy = tmp_path / "R"
    shutil.copytree(made, copy)
    return copy


def _sessions(run_dir):
    return [json.loads(line)["session"] for line in (run_dir / "sessions.jsonl").read_text().splitlines()]


def _one_line_refusal(out, *needles):
    assert out.returncode == 2, out.stdout[-1000:] + out.stderr[-1000:]
    err = out.stderr.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err


def test_a_store_log_cut_short_is_found_and_named_and_the_resume_refused(run_dir):
    logs = sorted((run_dir / "kb" / "oxigraph").glob("*.log"), key=lambda p: p.stat().st_size)
    biggest = logs[-1]
    os.truncate(biggest, biggest.stat().st_size // 2)
    check = _cli("check", str(run_dir))
    assert check.returncode == 1 and f"store: {biggest}: cut short inside a record" in check.stdout, check.stdout
    before = sorted(p.name for p in biggest.parent.iterdir())
    _one_line_refusal(_cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50"),
                      "was not resumed", str(biggest), "cut short")
    assert sorted(p.name for p in biggest.parent.iterdir()) == before  # the store was not opened to write


def test_random_bytes_in_a_store_file_give_one_line_naming_it(run_dir):
    manifest = next((run_dir / "kb" / "oxigraph").glob("MANIFEST-*"))
    with open(manifest, "r+b") as fh:
        fh.seek(20)
        fh.write(os.urandom(200))
    for out in (_cli("check", str(run_dir)), _cli("sparql", str(run_dir), "ASK {}"),
                _cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50")):
        assert out.returncode in (1, 2) and "Traceback" not in out.stderr, out.stderr
        assert manifest.name in out.stdout + out.stderr


def test_a_lost_latest_is_repaired_and_the_run_resumes(run_dir):
    (run_dir / "model" / "LATEST").unlink()
    out = _cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50")
    assert out.returncode in (0, 3), out.stderr[-2000:]
    assert "repaired" in out.stdout and "session_0" in (run_dir / "model" / "LATEST").read_text()
    assert _sessions(run_dir).count(0) == 1
    assert _cli("check", str(run_dir)).returncode == 0


def test_a_lost_prior_checkpoint_is_trained_again_once_and_recorded_once(run_dir):
    assert _sessions(run_dir) == [0]
    shutil.rmtree(run_dir / "model")
    out = _cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50")
    assert out.returncode in (0, 3), out.stderr[-2000:]
    assert _sessions(run_dir) == [0] and (run_dir / "model" / "session_0" / "state.pt").is_file()
    check = _cli("check", str(run_dir))
    assert check.returncode == 0, check.stdout


def test_a_lost_robot_session_checkpoint_refuses_the_resume(run_dir):
    # a record for session 1 whose checkpoint is gone: the model would lack what session 1 learnt
    rec = json.loads((run_dir / "sessions.jsonl").read_text().splitlines()[0])
    with open(run_dir / "sessions.jsonl", "a") as fh:
        fh.write(json.dumps({**rec, "session": 1}) + "\n")
    _one_line_refusal(_cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50"),
                      "was not resumed", "session_1 is missing")


def test_a_config_edited_to_another_scene_refuses_the_resume(run_dir):
    cfg = run_dir / "config.toml"
    cfg.write_text(cfg.read_text().replace('scene = "small"', 'scene = "default"'))
    _one_line_refusal(_cli("run", "--resume", str(run_dir), "--no-render", "--max-ticks", "50"),
                      "names scene 'default'", "a run keeps its scene")
