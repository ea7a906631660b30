"""Files a run replaces are whole or not there (bt_robot.atomic)."""

import json

import pytest

from bt_robot import atomic


def test_a_write_that_fails_half_way_leaves_the_old_file(tmp_path):
    path = tmp_path / "facts.jsonl"
    atomic.write_jsonl(path, [{"a": 1}, {"a": 2}])
    assert [json.loads(x) for x in path.read_text().splitlines()] == [{"a": 1}, {"a": 2}]

    def records():
        yield {"a": 3}
        raise RuntimeError("killed half way")

    with pytest.raises(RuntimeError):
        atomic.write_jsonl(path, records())
    assert [json.loads(x) for x in path.read_text().splitlines()] == [{"a": 1}, {"a": 2}]


def test_text_json_and_directories(tmp_path):
    atomic.write_json(tmp_path / "s.json", {"t": 1.5}, durable=False)
    assert json.loads((tmp_path / "s.json").read_text()) == {"t": 1.5}
    (tmp_path / "tmp").mkdir()
    (tmp_path / "tmp" / "x").write_text("new")
    (tmp_path / "final").mkdir()
    (tmp_path / "final" / "x").write_text("old")
    atomic.replace_dir(tmp_path / "tmp", tmp_path / "final")
    assert (tmp_path / "final" / "x").read_text() == "new" and not (tmp_path / "tmp").exists()
    assert atomic.write_lines(tmp_path / "sub" / "t.tsv", ["a\tb\tc"]) == 1
