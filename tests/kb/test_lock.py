"""One process owns a KB directory; stale locks are taken over; store-format checks."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bt_robot.errors import UserError
from bt_robot.kb import KnowledgeBase, StaleLockWarning

OPEN = "import sys; from bt_robot.kb import KnowledgeBase; KnowledgeBase.open(sys.argv[1]).close(); print('opened')"


def test_second_process_gets_clear_error(tmp_path):
    with KnowledgeBase.open(tmp_path / "kb"):
        out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "sparql", str(tmp_path / "kb"), "ASK {}"],
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 2
        assert str(tmp_path / "kb") in out.stderr and "in use by pid" in out.stderr
        assert "Traceback" not in out.stderr
    out = subprocess.run([sys.executable, "-c", OPEN, str(tmp_path / "kb")], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "opened"


def test_second_open_in_same_process_is_refused(tmp_path):
    with KnowledgeBase.open(tmp_path / "kb"):
        with pytest.raises(UserError, match="in use"):
            KnowledgeBase.open(tmp_path / "kb")


def test_stale_lock_is_taken_over_with_warning(tmp_path):
    KnowledgeBase.open(tmp_path / "kb").close()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (tmp_path / "kb" / "LOCK").write_text(json.dumps({"pid": int(dead.stdout), "host": "here", "command": "old run"}))
    with pytest.warns(StaleLockWarning, match="old run"):
        KnowledgeBase.open(tmp_path / "kb").close()


def test_incompatible_store_version(tmp_path):
    KnowledgeBase.open(tmp_path / "kb").close()
    (tmp_path / "kb" / "FORMAT").write_text(json.dumps({"format": "bt-robot-kb", "version": 99}))
    with pytest.raises(UserError, match="version 99"):
        KnowledgeBase.open(tmp_path / "kb")


def test_not_a_kb_directory_and_missing(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(UserError, match="not a bt-robot knowledge base"):
        KnowledgeBase.open(tmp_path)
    with pytest.raises(UserError, match="does not exist"):
        KnowledgeBase.open(tmp_path / "nope", create=False)
    assert not (tmp_path / "nope").exists()
