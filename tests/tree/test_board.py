"""The robot's blackboard client reads, writes and fails as py_trees' own client does (bt_robot.tree.board)."""

from __future__ import annotations

import itertools
import types

import py_trees
import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Access

from bt_robot.tree import board

_ns = itertools.count()


def script(make_client) -> list:
    """A run of reads and writes, each one's result or error, with the namespace written as NS."""
    ns = f"/board-test-{next(_ns)}"
    me = make_client(name="me", namespace=ns)
    other = py_trees.blackboard.Client(name="other", namespace=ns)
    other.register_key("r", Access.WRITE)
    me.register_key("r", Access.READ)
    me.register_key("w", Access.WRITE)
    me.register_key("x", Access.EXCLUSIVE_WRITE)
    me.register_key("m", Access.WRITE, remap_to=f"{ns}/elsewhere")
    out = []

    def do(what, *args):
        try:
            result = getattr(me, what)(*args)
        except (KeyError, AttributeError) as exc:
            result = (type(exc).__name__, str(exc))
        out.append((what, repr(args).replace(ns, "NS"), repr(result).replace(ns, "NS")))

    do("get", "r")  # not set yet
    other.set("r", 1)
    for _ in range(2):  # the second time by the worked-out name
        do("get", "r")
        do("set", "r", 2)  # read only
        do("set", "w", [1])
        do("get", "w")
        do("set", "x", "x")
        do("get", "x")
        do("set", "m", 3)
        do("get", "m")
        do("get", "u")  # not registered
        do("set", "u", 1)
    out.append(("storage", Blackboard.storage.get(f"{ns}/elsewhere"), f"{ns}/m" in Blackboard.storage))
    other.set("r", 5)
    do("get", "r")  # another client's write is read
    do("set", "w", 7, False)  # no overwrite
    do("get", "w")
    do("set", "w", types.SimpleNamespace(a=1))
    do("get", "w.a")  # nested
    do("set", "w.a", 2)
    do("get", "w.a")
    do("get", "w.b")
    do("get", f"{ns}/w")  # by its absolute name
    do("set", f"{ns}/w", 8)
    do("get", "w")
    me.unregister_key("w")
    do("get", "w")  # no longer registered: refused
    do("set", "w", 9)
    me.register_key("w", Access.READ)
    do("set", "w", 10)  # read only now
    do("get", "w")
    return out


def test_the_client_reads_writes_and_refuses_as_py_trees_does():
    theirs = script(py_trees.blackboard.Client)
    ours = script(board.Client)
    assert ours == theirs
    refused = [r for what, args, r in ours if args == repr(("u",)) and what == "get"]
    assert refused and all("does not have read/write access to 'NS/u'" in r for r in refused)


def test_with_the_activity_stream_every_access_is_recorded_as_py_trees_records_it():
    Blackboard.enable_activity_stream(1000)
    try:
        streams = []
        for make in (py_trees.blackboard.Client, board.Client):
            Blackboard.activity_stream.clear()
            script(make)
            streams.append([(item.key.split("/", 2)[-1], item.activity_type, item.client_name, repr(item.current_value))
                            for item in Blackboard.activity_stream.data])
    finally:
        Blackboard.disable_activity_stream()
    assert streams[0] == streams[1] and len(streams[1]) > 30


def test_a_tree_s_behaviours_use_the_client(make_robot):
    from .fakes import FakeWorld, ScriptedHuman

    _, tree, bb = make_robot(FakeWorld([]), ScriptedHuman([]))
    assert isinstance(bb, board.Client)
    assert all(isinstance(c, board.Client) for node in tree.root.iterate() for c in node.blackboards)


@pytest.mark.parametrize("key", ["r", "w"])
def test_a_value_removed_from_the_blackboard_is_missing_again(key):
    ns = f"/board-test-{next(_ns)}"
    me = board.Client(name="me", namespace=ns)
    me.register_key(key, Access.WRITE)
    me.set(key, 1)
    assert me.get(key) == 1
    del Blackboard.storage[f"{ns}/{key}"]
    with pytest.raises(KeyError, match="does not yet exist"):
        me.get(key)
