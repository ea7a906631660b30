"""A real run never waits for nothing (issue 20): the small apartment cannot give 40 new facts a
session; the facts condition trains on what a round of exploration found, and once a round finds
nothing to ask and nothing to train on the run ends its sessions early, well before max_ticks
(before: it spun to max_ticks and exited 3, as `bt-robot run --human-error-rate 0.1 --seed 3` did
in the default apartment's session 6)."""

import json
import subprocess
import sys

import pytest


@pytest.mark.slow
def test_a_run_with_nothing_left_to_ask_ends_its_sessions_early(tmp_path):
    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--scene", "small", "--sessions", "8",
           "--facts-per-session", "40", "--seed", "5", "--max-ticks", "200000", "--run-dir", str(run_dir)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "found nothing to ask and no new fact to train on; the run ends after" in done.stdout
    records = [json.loads(line) for line in (run_dir / "sessions.jsonl").read_text().splitlines()]
    assert len(records) >= 2 and 0 < records[1]["train_facts"] < 40  # trained on what it had
    state = json.loads((run_dir / "state.json").read_text())
    assert state["ticks"] < 200000 / 4 and "ends after" in state["ended_early"]
    assert (run_dir / "report.md").exists()


@pytest.mark.slow
def test_a_run_resumed_between_sessions_completes_them_as_the_unstopped_run_does(tmp_path):
    """Found in session 9 (test_faults' CI failure): the resumed run's session 2 made a look whose
    detections were still to be asked about when its round of exploration ran out, and the run
    ended its sessions early after 1 of 3; it does not end them while a look's detections wait."""
    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "bt_robot.cli", "run", *args], capture_output=True, text=True,
                              timeout=600)

    common = ["--no-render", "--scene", "small", "--facts-per-session", "4", "--seed", "7"]
    whole = run(*common, "--sessions", "3", "--run-dir", str(tmp_path / "whole"))
    assert whole.returncode == 0 and "the run ends after" not in whole.stdout, whole.stdout[-2000:]
    first = run(*common, "--sessions", "1", "--run-dir", str(tmp_path / "resumed"))
    assert first.returncode == 0, first.stdout[-2000:]
    resumed = run("--resume", str(tmp_path / "resumed"), "--no-render", "--sessions", "3")
    assert resumed.returncode == 0, resumed.stdout[-2000:]
    assert "the run ends after" not in resumed.stdout, resumed.stdout[-1500:]
