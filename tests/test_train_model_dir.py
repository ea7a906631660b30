"""``bt-robot train --model-dir`` that cannot hold a model is one line and exit 2, said before
any training starts (the TSV is not even read), and nothing is left behind."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bt_robot.cli import main


def _train(tmp_path: Path, model_dir: Path, capsys) -> str:
    # a train file that would fail to load: a refusal that comes after reading it names the TSV instead
    missing = tmp_path / "never-read.tsv"
    assert main(["train", "--train", str(missing), "--epochs", "1", "--model-dir", str(model_dir)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "never-read.tsv" not in err, err
    return err


def test_a_directory_the_process_cannot_write_is_refused(tmp_path, capsys):
    err = _train(tmp_path, Path("/sys/bt-robot-model"), capsys)  # sysfs: mkdir refused, root or not
    assert "--model-dir /sys/bt-robot-model: cannot write there (it would be made in /sys)" in err, err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes a read-only directory all the same")
def test_a_read_only_directory_is_refused(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        err = _train(tmp_path, ro / "model", capsys)
        assert "cannot write there" in err and "Permission denied" in err, err
    finally:
        ro.chmod(0o755)


def test_a_file_or_a_name_too_long_is_refused_and_nothing_is_left(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert "a file is there" in _train(tmp_path, afile, capsys)
    assert "is a file, so no directory" in _train(tmp_path, afile / "m", capsys)
    err = _train(tmp_path, tmp_path / ("m" * 300) / "x", capsys)
    assert "is longer than 255 bytes" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
