"""The lean tick gives what py_trees' tick gives; the tree record's lines read back as the snapshots
to_json(snapshot(...)) gives."""

from __future__ import annotations

import dataclasses
import json

import py_trees

from bt_robot.live import RobotState
from bt_robot.tree.snapshot import TreeRecord, snapshot, to_json
from bt_robot.tree.ticking import tick_tree

from .conftest import statuses
from .fakes import FakeWorld, ScriptedHuman, mug_on_counter


def _read(tmp_path, name: str, lines: list[str]):
    from bt_robot.viz.run_dir import load_recording

    d = tmp_path / name
    d.mkdir()
    (d / "tree.jsonl").write_text("".join(line + "\n" for line in lines))
    return load_recording(d).tree_snapshots


def test_record_lines_read_back_as_the_snapshots_the_whole_lines_give_through_a_dialogue(make_robot, tmp_path):
    ctx, tree, bb = make_robot(FakeWorld([mug_on_counter()]), ScriptedHuman(["no", "the bedroom"]))
    rec = TreeRecord(tree, bb, full_every=7)  # whole boards now and then, changes between
    compact, whole, snaps = [], [], []
    seen_tips, seen_status = set(), set()
    for t in range(120):
        ctx.world.step(0.5)
        tick_tree(tree)
        hz, ms = 12.345 + t, 0.06789 * t
        compact.extend(rec.line(t, hz, ms).split("\n"))
        whole.append(to_json(snapshot(tree, bb, t, hz, ms)))
        snaps.append(snapshot(tree, bb, t, round(hz, 2), round(ms, 4)))
        assert rec.snapshot(t, 1.0, 0.1) == snapshot(tree, bb, t, 1.0, 0.1)
        seen_tips.add(snaps[-1].tip)
        seen_status |= set(statuses(tree).values())
    assert len(seen_tips) > 3 and seen_status == {"INVALID", "RUNNING", "SUCCESS", "FAILURE"}
    assert len(compact) == 121 and "shape" in json.loads(compact[0]) and "board" in json.loads(compact[1])
    changed = [json.loads(line) for line in compact[2:]]
    assert any("changed" in d for d in changed) and any("board" not in d and "changed" not in d for d in changed)
    assert _read(tmp_path, "compact", compact) == _read(tmp_path, "whole", whole) == snaps
    assert sum(map(len, compact)) * 5 < sum(map(len, whole))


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
