"""The entry caches keep at most $BT_ROBOT_CACHE_MB megabytes: the least recently used go first."""

import os
import time

import pytest

from bt_robot import caches
from bt_robot.errors import UserError


def _entry(root, name, size, used):
    caches.write_entry(root, name, lambda tmp: ((tmp / "data").write_bytes(b"x" * size), {})[1])
    os.utime(root / name / "entry.json", (used, used))


def test_trim_removes_the_least_recently_used_until_the_rest_fit(tmp_path, monkeypatch):
    monkeypatch.setenv("BT_ROBOT_CACHE_MB", "1000")  # no trimming while the entries are made
    now = time.time()
    for i, name in enumerate(["a", "b", "c", "d"]):
        _entry(tmp_path, name, 1000, now - 100 + i)  # a the oldest, d the newest
    (tmp_path / ".tmp-being-filled").mkdir()  # another process's entry being written
    assert caches.entry_record(tmp_path / "a", "a") is not None  # a read now: the newest use
    removed = caches.trim(tmp_path, 2500, keep="b")
    assert removed == ["c", "d"]  # b is kept by name, a was read last
    left = sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("."))
    assert "a" in left and "b" in left  # read just now; kept by name
    assert sum(caches._size(tmp_path / n) for n in left) <= 2500
    assert (tmp_path / ".tmp-being-filled").is_dir()


def test_writing_an_entry_trims_the_cache_to_its_limit(tmp_path, monkeypatch):
    monkeypatch.setenv("BT_ROBOT_CACHE_MB", "1")
    now = time.time()
    for i in range(3):
        _entry(tmp_path, f"old{i}", 400_000, now - 100 + i)
    assert len([p for p in tmp_path.iterdir()]) == 2  # 1.2 MB written: the oldest went
    caches.write_entry(tmp_path, "new", lambda tmp: ((tmp / "data").write_bytes(b"y" * 400_000), {})[1])
    left = sorted(p.name for p in tmp_path.iterdir())
    assert "new" in left and "old0" not in left and "old1" not in left and len(left) == 2


def test_a_bad_limit_is_refused_naming_the_variable(monkeypatch):
    from bt_robot.config import RunConfig

    monkeypatch.setenv("BT_ROBOT_CACHE_MB", "lots")
    with pytest.raises(UserError, match="BT_ROBOT_CACHE_MB"):
        caches.limit_bytes()
    with pytest.raises(UserError, match="BT_ROBOT_CACHE_MB"):
        RunConfig().validate()
    monkeypatch.delenv("BT_ROBOT_CACHE_MB")
    assert caches.limit_bytes() == caches.DEFAULT_MB << 20


def test_each_cache_is_turned_off_by_its_one_switch(tmp_path, monkeypatch):
    import re
    from pathlib import Path

    import bt_robot
    from bt_robot import caches, prior_cache, prior_kb_cache

    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path))
    for var in caches.SWITCHES.values():
        monkeypatch.delenv(var, raising=False)
    for kind, var in caches.SWITCHES.items():
        assert caches.enabled(kind) and caches.folder(kind) == tmp_path / kind
        monkeypatch.setenv(var, "0")
        assert not caches.enabled(kind) and caches.folder(kind) is None
        assert all(caches.folder(k) is not None for k in caches.SWITCHES if k != kind)  # the others stay on
        monkeypatch.delenv(var)
    monkeypatch.setenv("BT_ROBOT_PRIOR_CACHE", "0")
    assert not prior_cache.enabled() and prior_cache.cache_root() is None and prior_kb_cache.cache_root() is not None
    # every cache the package opens is one of the switches' kinds
    src = "".join(p.read_text() for p in Path(bt_robot.__file__).parent.rglob("*.py"))
    opened = set(re.findall(r'cache_folder\("(\w+)"\)|[^_]folder\("(\w+)"\)', src))
    assert {k for pair in opened for k in pair if k} == set(caches.SWITCHES)
