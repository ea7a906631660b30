import json

import pytest

from bt_robot.errors import DataFileError, UserError
from bt_robot.live import GraphFact, LiveState
from bt_robot.viz import load_recording, load_run
from bt_robot.viz.demo import ScriptedRun
from bt_robot.viz.run_dir import write_run


def _fake_run(tmp_path, steps=30):
    live = LiveState()
    robot = ScriptedRun(live, question_every=5, answers_per_session=1, facts=[
        GraphFact("mug.o", "ObjInRoom", "kitchen.r", "prior", 0),
        GraphFact("mug.o", "HasMat", "ceramic.m", "human-confirmed", 1, True),
    ])
    trees, path = [], []
    for i in range(steps):
        robot.step()
        if live.question is not None:
            live.submit_answer(live.question.id, "yes")
        trees.append(live.tree)
        path.append(live.robot)
    qa = [{"time": "2026-01-01T10:00:00+00:00", "session": 1, "question_id": "q1", "kind": "yes_no",
           "question": "Is the mug in the kitchen?", "answer": "yes", "outcome": "confirmed",
           "fact": ["mug.o", "ObjInRoom", "kitchen.r"], "statement": "OK: the mug is in the kitchen."}]
    return write_run(tmp_path / "run", live, trees, path, qa), live


def test_load_run_round_trips_every_part(tmp_path):
    run_dir, live = _fake_run(tmp_path)
    rec = load_recording(run_dir)
    got = rec.live
    assert rec.missing == []
    assert {(f.head, f.relation, f.tail, f.source) for f in got.facts} == {(f.head, f.relation, f.tail, f.source) for f in live.facts}
    assert got.scene == live.scene
    assert got.tree == live.tree and len(rec.tree_snapshots) == 30
    assert got.robot == live.robot and len(rec.robot_path) == 30
    assert len(got.learning) == len(live.learning) >= 1
    texts = [c.text for c in got.chat]
    assert "[session 1, 10:00] Is the mug in the kitchen?" in texts and "yes" in texts
    assert any("confirmed: OK: the mug is in the kitchen." in t for t in texts)


def test_missing_files_are_reported_not_fatal(tmp_path):
    run_dir, _ = _fake_run(tmp_path, steps=3)
    (run_dir / "tree.jsonl").unlink()
    (run_dir / "robot.jsonl").unlink()
    rec = load_recording(run_dir)
    assert rec.missing == ["tree.jsonl", "robot.jsonl"]
    assert rec.live.tree is None and rec.live.facts
    assert "missing tree.jsonl (the behaviour tree), robot.jsonl" in rec.summary()
    assert any("missing tree.jsonl" in c.text for c in rec.live.chat)


def test_bad_line_names_file_and_line(tmp_path):
    run_dir, _ = _fake_run(tmp_path, steps=3)
    with (run_dir / "facts.jsonl").open("a") as fh:
        fh.write('{"head": "mug.o", "relation": "ObjInRoom"}\n')
    n = len((run_dir / "facts.jsonl").read_text().splitlines())
    with pytest.raises(DataFileError, match=rf"facts.jsonl:{n}: GraphFact lacks session, source, tail"):
        load_run(run_dir)
    (run_dir / "facts.jsonl").write_text("{not json\n")
    with pytest.raises(DataFileError, match=r"facts.jsonl:1: not valid JSON"):
        load_run(run_dir)


def test_not_a_run_dir(tmp_path):
    with pytest.raises(UserError, match="does not exist"):
        load_run(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(UserError, match="none of the run files"):
        load_run(tmp_path / "empty")


def test_scene_json_must_be_a_list(tmp_path):
    d = tmp_path / "r"
    d.mkdir()
    (d / "scene.json").write_text(json.dumps({"name": "x"}))
    with pytest.raises(DataFileError, match="scene.json: expected a JSON list"):
        load_run(d)


def test_record_demo_run_writes_questions_and_sessions(tmp_path):
    from bt_robot.viz.demo import record_demo_run

    rec = load_recording(record_demo_run(tmp_path / "demo", steps=60))
    assert rec.missing == [] and len(rec.tree_snapshots) == 60
    assert any(f.source == "human-confirmed" for f in rec.live.facts)
    assert rec.live.learning and "loss" in rec.live.learning[0]


def test_a_run_s_beliefs_are_drawn_with_its_facts(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    facts = [{"head": "mug.o", "relation": "HasMat", "tail": "ceramic.m", "source": "prior", "session": 0, "new": False},
             {"head": "mug.o", "relation": "ObjUsedTo", "tail": "pour.a", "source": "human-confirmed", "session": 1,
              "new": True}]
    (run_dir / "facts.jsonl").write_text("".join(json.dumps(f) + "\n" for f in facts))
    rows = [{"head": "mug.o", "relation": "ObjUsedTo", "tail": "pour.a", "belief": 0.97, "status": "held",
             "people": ["ana"]},
            {"head": "mug.o", "relation": "ObjInRoom", "tail": "bathroom.r", "belief": 0.4, "status": "doubted",
             "people": ["bo", "cy"]},
            {"head": "mug.o", "relation": "HasMat", "tail": "wood.m", "belief": 0.02, "status": "disbelieved",
             "people": ["bo"]},
            {"person": "ana", "sensitivity": 0.9, "specificity": 0.9, "answers": 3}]
    (run_dir / "beliefs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    got = {(f.head, f.relation, f.tail): f for f in load_run(run_dir).facts}
    assert got[("mug.o", "ObjUsedTo", "pour.a")].belief == 0.97 and got[("mug.o", "ObjUsedTo", "pour.a")].person == "ana"
    assert got[("mug.o", "HasMat", "ceramic.m")].belief is None  # the prior has no belief
    doubted = got[("mug.o", "ObjInRoom", "bathroom.r")]
    assert doubted.status == "doubted" and doubted.person == "bo, cy" and doubted.belief == 0.4
    assert ("mug.o", "HasMat", "wood.m") not in got  # disbelieved: not drawn
    (run_dir / "beliefs.jsonl").write_text('{"head": "mug.o"}\n')
    with pytest.raises(DataFileError, match="beliefs.jsonl"):
        load_run(run_dir)


def _format_1(tree) -> str:
    """A tree.jsonl line as bt-robot wrote it before session 15: the whole snapshot."""
    import dataclasses

    return json.dumps(dataclasses.asdict(tree))


def test_a_run_dir_of_whole_lines_and_one_of_changes_give_the_same_snapshots_and_states(tmp_path):
    import dataclasses

    run_dir, live = _fake_run(tmp_path, steps=40)
    compact = load_recording(run_dir)
    lines = (run_dir / "tree.jsonl").read_text().splitlines()
    assert "shape" in json.loads(lines[0]) and len(lines) == 41  # the shape once, then a line a snapshot
    assert sum(1 for line in lines if '"board"' in line) == 1 and any('"changed"' in line for line in lines)
    robot_lines = (run_dir / "robot.jsonl").read_text().splitlines()
    assert '"delta"' not in robot_lines[0] and any('"delta"' in line for line in robot_lines[1:])  # as a run writes it
    (run_dir / "tree.jsonl").write_text("".join(_format_1(t) + "\n" for t in compact.tree_snapshots))
    (run_dir / "robot.jsonl").write_text("".join(json.dumps(dataclasses.asdict(r)) + "\n" for r in compact.robot_path))
    whole = load_recording(run_dir)
    assert whole.tree_snapshots == compact.tree_snapshots and whole.robot_path == compact.robot_path
    assert compact.tree_snapshots[-1] == live.tree and len({s.tick for s in compact.tree_snapshots}) == 40


def test_a_file_begun_in_format_1_and_resumed_in_format_2_with_another_tree(tmp_path):
    from bt_robot.live import TreeNode, TreeSnapshot
    from bt_robot.run_log import TreeLogWriter

    def tree(tick, ids, statuses, board):
        nodes = (TreeNode(ids[0], "Root", "Selector", statuses[0], None, 0),
                 TreeNode(ids[1], "Leaf", "Running", statuses[1], ids[0], 1))
        return TreeSnapshot(tick, 10.0 + tick, "Leaf", nodes, board, 0.5)

    run, fail, ok = ("RUNNING", "RUNNING"), ("FAILURE", "RUNNING"), ("SUCCESS", "SUCCESS")
    old = [tree(1, "ab", run, {"k": "1"}), tree(2, "ab", ok, {"k": "2"})]  # an older bt-robot's lines
    new = [tree(3, "cd", run, {"k": "2"}), tree(4, "cd", fail, {"k": "3", "j": "x"}),  # a key comes
           tree(5, "cd", fail, {"k": "3", "j": "x"}), tree(6, "cd", run, {"k": "4", "j": "x"}),
           tree(7, "cd", ("odd", "RUNNING"), {"j": "x"})]  # a status py_trees has not; a key gone
    resumed = [tree(8, "ef", run, {"j": "x"})]  # a resume: a new tree, new ids
    first, second = TreeLogWriter(full_every=3), TreeLogWriter(full_every=3)
    lines = [_format_1(t) for t in old] + [x for t in new for x in first.lines(t)] + second.lines(resumed[0])
    rows = [json.loads(x) for x in lines]
    assert [sorted(set(d) & {"shape", "nodes", "board", "changed"}) for d in rows] == [
        ["nodes"], ["nodes"], ["shape"], ["board"], ["changed"], [], ["board"], ["board"], ["shape"], ["board"]]
    assert rows[7]["status"] == ["odd", "RUNNING"] and rows[4]["status"] == "FR"
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "tree.jsonl").write_text("\n".join(lines) + "\n")
    assert load_recording(run_dir).tree_snapshots == old + new + resumed


@pytest.mark.parametrize("lines, what", [
    (['{"tick": 1, "status": "R", "board": {}}'], r"tree.jsonl:1: a tree snapshot line \(format 2\) before any shape"),
    (['{"version": 3, "shape": []}'], r"tree.jsonl:1: a tree shape line of format 3"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A"}]}'], r"tree.jsonl:1: TreeNode lacks depth, kind, parent"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": 1, "status": "X", "board": {}}'], r"tree.jsonl:2: a tree snapshot's 'status' must give one of IRSF"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": 1, "status": "RR", "board": {}}'], r"tree.jsonl:2: .* for each of the 1 nodes"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": 1, "status": "R", "changed": {"k": "v"}}'], r"tree.jsonl:2: .* no line since the shape line gave the whole"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": 1, "status": "R", "board": {}}', '{"tick": 2, "status": "R", "changed": [1]}'],
     r"tree.jsonl:3: a tree snapshot's 'changed' must be a JSON object"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": "x", "status": "R", "board": {}}'], r"tree.jsonl:2: bad tree snapshot"),
    (['{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}',
      '{"tick": 1, "status": "R", "cha', '{"tick": 2, "status": "R", "board": {}}'], r"tree.jsonl:2: not valid JSON"),
])
def test_a_damaged_compact_tree_line_names_its_file_line_and_fault(tmp_path, lines, what):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "tree.jsonl").write_text("\n".join(lines))  # the last without its newline, as a killed run leaves it
    with pytest.raises(DataFileError, match=what):
        load_recording(run_dir)


def test_a_killed_runs_cut_last_line_is_left_out_and_a_resume_cuts_it_off(tmp_path):
    from bt_robot.atomic import open_append

    run_dir = tmp_path / "run"
    run_dir.mkdir()
    shape = '{"version": 2, "shape": [{"id": "a", "name": "A", "kind": "K", "parent": null, "depth": 0}]}'
    lines = [shape, '{"tick": 1, "tip": "A", "status": "R", "board": {}}', '{"tick": 2, "status": "R", "cha']
    (run_dir / "tree.jsonl").write_text("\n".join(lines))  # no newline after the last: a kill cut its write
    assert [s.tick for s in load_recording(run_dir).tree_snapshots] == [1]
    with open_append(run_dir / "tree.jsonl") as fh:  # a resumed run appends after the whole lines only
        fh.write('{"tick": 3, "tip": "A", "status": "S"}\n')
    assert (run_dir / "tree.jsonl").read_text() == "\n".join(lines[:2]) + '\n{"tick": 3, "tip": "A", "status": "S"}\n'
    assert [(s.tick, s.nodes[0].status) for s in load_recording(run_dir).tree_snapshots] == [(1, "RUNNING"), (3, "SUCCESS")]
    (run_dir / "one.jsonl").write_text('{"tick": 1, "st')  # a first line cut short: nothing kept
    open_append(run_dir / "one.jsonl").close()
    assert (run_dir / "one.jsonl").read_text() == ""


def test_robot_lines_give_the_changes_and_read_back_as_the_states(tmp_path):
    from dataclasses import asdict, replace

    from bt_robot.live import RobotState
    from bt_robot.run_log import RobotLines

    s = RobotState(1.0, 2.0, 0.0, 0.5, False, "2026-01-05T08:00:00+00:00", False, 1, "exploring")
    states = [s, replace(s, battery=0.4, sim_time="2026-01-05T08:00:01+00:00"), replace(s, battery=0.4, yaw=-0.0),
              replace(s, battery=0.4, yaw=-0.0, charging=True), replace(s, session=2), replace(s, session=2)]
    writer = RobotLines(full_every=5)
    lines = [writer.line(vars(x)) for x in states]
    assert [json.loads(x) for x in lines[1:4]] == [
        {"delta": True, "battery": 0.4, "sim_time": "2026-01-05T08:00:01+00:00"},
        {"delta": True, "yaw": -0.0, "sim_time": s.sim_time}, {"delta": True, "charging": True, "sim_time": s.sim_time}]
    assert "delta" not in lines[0] and "delta" not in lines[5]  # whole: the first and the fifth after it
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "robot.jsonl").write_text("".join(x + "\n" for x in lines))
    got = load_recording(run_dir).robot_path
    assert got == states and [json.dumps(asdict(x)) for x in got] == [json.dumps(asdict(x)) for x in states]
    (run_dir / "robot.jsonl").write_text("".join(x + "\n" for x in lines[1:]))
    with pytest.raises(DataFileError, match=r"robot.jsonl:1: a robot state's changes .* before any whole state"):
        load_recording(run_dir)
