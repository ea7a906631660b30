"""The lean tick and the cached tree record give what py_trees' tick and to_json(snapshot(...)) give."""

from __future__ import annotations

import dataclasses
import json

import py_trees

from bt_robot.live import RobotState
from bt_robot.tree.snapshot import TreeRecord, snapshot, to_json
from bt_robot.tree.ticking import tick_tree

from .conftest import statuses
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def test_record_lines_are_to_json_of_the_snapshot_through_a_dialogue(make_robot):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "the bedroom"]))
    rec = TreeRecord(tree, bb)
    seen_tips, seen_status = set(), set()
    for t in range(120):
        ctx.world.step(0.5)
        tick_tree(tree)
        line = rec.line(t, 12.345, 0.06789)
        assert line == to_json(snapshot(tree, bb, t, 12.345, 0.06789)), t
        assert rec.snapshot(t, 1.0, 0.1) == snapshot(tree, bb, t, 1.0, 0.1)
        seen_tips.add(json.loads(line)["tip"])
        seen_status |= set(statuses(tree).values())
    assert len(seen_tips) > 3 and seen_status == {"INVALID", "RUNNING", "SUCCESS", "FAILURE"}


def test_tick_tree_runs_the_handlers_and_counts_as_py_trees_does(make_robot):
    _, tree, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    calls = []
    tree.add_pre_tick_handler(lambda t: calls.append(("pre", t.count)))
    tree.add_post_tick_handler(lambda t: calls.append(("post", t.count)))
    tick_tree(tree)
    tick_tree(tree)
    assert calls == [("pre", 0), ("post", 0), ("pre", 1), ("post", 1)] and tree.count == 2
    assert tree.tip() is not None and tree.tip().name == "GoToNextPlace"


def test_tick_tree_leaves_a_tree_with_visitors_to_py_trees(make_robot):
    _, tree, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    visitor = py_trees.visitors.SnapshotVisitor()
    tree.visitors.append(visitor)
    tick_tree(tree)
    assert tree.root.id in visitor.visited  # the visitor saw the tick


def test_a_robot_state_line_is_its_fields(make_robot):
    state = RobotState(1.5, -2.0, 0.3, 0.8, False, "2026-01-01T08:00:00+00:00", False, 2, "exploring")
    assert json.dumps(vars(state)) == json.dumps(dataclasses.asdict(state))
