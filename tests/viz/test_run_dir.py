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
