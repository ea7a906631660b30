"""``bt-robot experiment worth-prior``: real runs of homes, their tallies summed into the table
``[run] worth_prior`` reads."""

import json
import subprocess
import sys
import tomllib

from bt_robot.experiments.worth_prior import tallies
from bt_robot.tree import worth_prior


def test_the_table_is_the_sum_of_the_homes_own_tallies_and_a_done_home_is_not_run_again(tmp_path):
    runs, out = tmp_path / "runs", tmp_path / "prior.json"
    cmd = [sys.executable, "-m", "bt_robot.cli", "experiment", "worth-prior", "--seed", "5", "--seeds", "2",
           "--sessions", "1", "--runs", str(runs), "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    homes = sorted((runs / "homes").glob("seed*/"))
    assert [d.name for d in homes] == ["seed5", "seed6"]
    for d in homes:  # no table fed the homes that make one
        assert tomllib.loads((d / "config.toml").read_text())["run"]["worth_prior"] == "none"
    data = json.loads(out.read_text())
    assert data == {**worth_prior.table([tallies(d) for d in homes], about=data["about"])}
    asked = sum(a for by in data["opened"].values() for a, _ in by.values())
    assert asked > 0 and "seeds 5-6" in data["about"] and f"wrote {out}" in done.stdout
    assert worth_prior.load(str(out), 25) is not None
    stamp = [(d / "qa.jsonl").stat().st_mtime_ns for d in homes]
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and [(d / "qa.jsonl").stat().st_mtime_ns for d in homes] == stamp
    assert json.loads(out.read_text()) == data


def test_a_home_count_below_one_is_refused():
    done = subprocess.run([sys.executable, "-m", "bt_robot.cli", "experiment", "worth-prior", "--seeds", "0",
                           "--runs", "/tmp/x", "--out", "/tmp/y.json"], capture_output=True, text=True)
    assert done.returncode != 0 and "--seeds 0: at least one home" in done.stderr
