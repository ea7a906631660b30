import json

import py_trees

from bt_robot.live import LiveState, RobotState, TreeNode
from bt_robot.robot import Recorder
from bt_robot.viz.run_dir import load_recording


def _tree():
    root = py_trees.composites.Selector("Life", memory=False, children=[
        py_trees.behaviours.StatusQueue("Flip", queue=[py_trees.common.Status.FAILURE] * 3,
                                        eventually=py_trees.common.Status.SUCCESS),
        py_trees.behaviours.Running("Wait")])
    return py_trees.trees.BehaviourTree(root)


def _state():
    return RobotState(1.0, 2.0, 0.0, 0.5, False, "2026-01-05T08:00:00+00:00", False, 1, "exploring")


def test_the_recorder_is_a_post_tick_handler_recording_tip_changes_and_every_nth_tick(tmp_path):
    tree, live = _tree(), LiveState()
    rec = Recorder(tmp_path, None, _state, live=live, every=4)
    rec.attach(tree)
    for _ in range(9):
        tree.tick()
    rec.detach(tree)
    tree.tick()  # detached: not recorded, not published
    rec.close()
    lines = [json.loads(line) for line in (tmp_path / "tree.jsonl").read_text().splitlines()]
    assert [n["name"] for n in lines[0]["shape"]] == ["Life", "Flip", "Wait"]  # the tree's shape, once
    # ticks 1-3 tip Wait (Flip fails), then Flip succeeds: tip changes at 1 and 4, then every 4th
    assert [(d["tick"], d["tip"], d["status"]) for d in lines[1:]] == [(1, "Wait", "RFR"), (4, "Flip", "SSI"),
                                                                         (8, "Flip", "SSI")]
    robot = (tmp_path / "robot.jsonl").read_text().splitlines()
    assert len(robot) == 3 and json.loads(robot[0])["activity"] == "exploring"
    assert json.loads(robot[1]) == {"delta": True, "sim_time": _state().sim_time}  # the state did not change
    got = load_recording(tmp_path)
    assert [(s.tick, s.tip) for s in got.tree_snapshots] == [(1, "Wait"), (4, "Flip"), (8, "Flip")]
    assert got.tree_snapshots[0].nodes[1] == TreeNode(
        lines[0]["shape"][1]["id"], "Flip", "StatusQueue", "FAILURE", lines[0]["shape"][0]["id"], 1)
    assert got.robot_path == [_state()] * 3
    assert live.tree.tick == 9 and live.robot == _state()  # every tick is published
    assert tree.pre_tick_handlers == [] and tree.post_tick_handlers == []
    assert rec.last_cost > 0 and rec.hz > 0


def test_page_handlers_register_on_the_live_state_and_ask_through_the_tree_queue():
    import queue
    import threading
    from types import SimpleNamespace

    from bt_robot.robot import PageHandlers

    ctx = SimpleNamespace(user_questions=queue.Queue(), trainer=SimpleNamespace(busy=True))
    page = PageHandlers(kb=None, ctx=ctx)
    live = LiveState()
    page.register(live)
    assert live.ask_handler == page.ask and live.sparql_handler == page.sparql
    assert live.predict_handler("mug.o") == []  # no learner (and training): nothing to predict

    def tree_branch():
        text, reply = ctx.user_questions.get(timeout=5)
        reply(f"you asked {text!r}")

    threading.Thread(target=tree_branch, daemon=True).start()
    assert live.ask_handler("Where is the mug?") == "you asked 'Where is the mug?'"
    assert page.ask("unheard", timeout=0.01) == "(the robot did not answer in time)"
    assert PageHandlers(kb=None).ask("hello") == "Asking the robot is not available in this view."


def test_a_resumed_run_s_recorder_appends_its_own_tree_s_shape_and_whole_first_lines(tmp_path):
    first, second, third = _tree(), _tree(), _tree()  # a resume builds a new tree: new ids
    for trees in ([first], [second, third]):  # the run, then its resume, whose recorder meets a third tree
        rec = Recorder(tmp_path, None, _state, every=2)
        for tree in trees:
            rec.attach(tree)
            for _ in range(4):
                tree.tick()
            rec.detach(tree)
        rec.close()
    lines = [json.loads(line) for line in (tmp_path / "tree.jsonl").read_text().splitlines()]
    shapes = [i for i, d in enumerate(lines) if "shape" in d]
    assert len(shapes) == 3 and shapes[0] == 0 and all("board" in lines[i + 1] for i in shapes)
    robot = [json.loads(line) for line in (tmp_path / "robot.jsonl").read_text().splitlines()]
    assert [("delta" in d) for d in robot].count(False) == 2  # whole at each recorder's start
    got = load_recording(tmp_path)
    roots = [str(t.root.id) for t in (first, second, third)]  # each snapshot's nodes are its own tree's
    assert [s.nodes[0].id for s in got.tree_snapshots] == [roots[0]] * 3 + [roots[1]] * 3 + [roots[2]] * 3
    assert all(s.nodes[2].parent == s.nodes[0].id for s in got.tree_snapshots)
    assert [s.tick for s in got.tree_snapshots] == [1, 2, 4] * 3 and got.robot_path == [_state()] * 9
