import math

import numpy as np
import pytest

from bt_robot.live import ChatLine, GraphFact, PendingQuestion, RobotState, TreeNode, TreeSnapshot
from bt_robot.viz import text as T
from bt_robot.viz.camera import camera_pose, camera_rotation, draw_detections, rotation_to_wxyz


def _snap():
    nodes = (TreeNode("r", "Life", "Selector", "RUNNING", None, 0), TreeNode("a", "Ask *human*", "Sequence", "RUNNING", "r", 1),
             TreeNode("w", "Wait", "WaitAnswer", "RUNNING", "a", 2), TreeNode("x", "Explore", "Sequence", "INVALID", "r", 1))
    return TreeSnapshot(12, 9.5, "w", nodes, {"question": "Is the mug | in?", "b": "2"}, 1.25)


def test_tree_markdown_marks_tip_status_and_rate():
    md = T.tree_markdown(_snap())
    assert "9.5 Hz" in md and "Tick** 12" in md
    assert "**Wait** ◀ tip" in md
    assert "Ask \\*human\\*" in md  # names are escaped
    assert "· Explore" in md and "INVALID" in md
    assert T.tree_markdown(None).startswith("_No tree")


def test_blackboard_table_escapes_pipes():
    md = T.blackboard_markdown(_snap())
    assert "| question | Is the mug \\| in? |" in md


def test_question_chat_and_predictions():
    q = PendingQuestion("q1", "Is the mug in the kitchen?", "yes_no")
    assert "Is the mug in the kitchen?" in T.question_markdown(q)
    assert "No question" in T.question_markdown(None)
    chat = T.chat_markdown([ChatLine("robot", "first"), ChatLine("human", "second")])
    assert chat.index("second") < chat.index("first")  # newest first
    assert "not available in this view" in T.predictions_markdown("mug.o", None)
    md = T.predictions_markdown("mug.o", lambda k: [("ObjInRoom", "kitchen.r", 0.91, True), ("HasMat", "glass.m", 0.4, False)])
    assert "0.910" in md and "**guess**" in md
    assert "failed" in T.predictions_markdown("mug.o", lambda k: 1 / 0)
    facts = [GraphFact("mug.o", "ObjInRoom", "kitchen.r", "prior", 0, True)]
    assert "★new" in T.facts_markdown("mug.o", "mug", facts)


def test_camera_rotation_is_opencv_convention():
    r = camera_rotation(0.0, 0.0)
    assert np.allclose(r[:, 2], [1, 0, 0])  # +Z forward along world +x at yaw 0
    assert np.allclose(r[:, 1], [0, 0, -1])  # +Y down
    assert np.allclose(r @ r.T, np.eye(3))
    r = camera_rotation(math.pi / 2, 0.3)
    assert np.isclose(np.linalg.det(r), 1.0) and r[2, 2] < 0  # looks down
    w, x, y, z = rotation_to_wxyz(r)
    assert np.isclose(w * w + x * x + y * y + z * z, 1.0)
    robot = RobotState(1.0, 2.0, 0.5, 1.0, False, "2026-01-01T00:00:00+00:00", False, 1, "exploring")
    _, pos = camera_pose(robot)
    assert pos == (1.0, 2.0, 1.1)


def test_draw_detections_draws_boxes_and_leaves_input_alone():
    img = np.zeros((120, 160, 3), dtype=np.uint8)
    out = draw_detections(img, [{"label": "mug", "instance": "mug_1", "bbox": (40, 50, 30, 20), "confidence": 0.8},
                                {"label": "bad", "bbox": "nonsense"}])
    assert img.sum() == 0 and out.shape == img.shape
    assert out[50, 55].any() and out[70, 55].any()  # top and bottom edges
    assert not out[60, 55].any()  # inside the box untouched


def test_learning_series_reads_both_session_formats():
    from bt_robot.viz.learning import learning_series

    flat = {"session": 1, "loss": [1.0, 0.5], "valid_mrr": [0.1, 0.2], "valid_hits10": [0.3, 0.4], "mrr": 0.25,
            "hits10": 0.5, "confirmed_share": 0.6}
    nested = {"session": 2, "loss": [0.4, 0.3, 0.2], "valid_mrr": [0.3], "home_exam": {"mrr": 0.35, "hits10": 0.7},
              "thor_u_test": {"mrr": 0.4, "hits10": 0.8}, "confirmed_share": None}
    s = learning_series([flat, nested])
    assert s.epoch.tolist() == [1, 2, 3, 4, 5] and s.loss.tolist() == [1.0, 0.5, 0.4, 0.3, 0.2]
    assert s.valid_mrr[2] == 0.3 and np.isnan(s.valid_mrr[3])  # missing epochs are gaps
    assert s.mrr.tolist() == [0.25, 0.35] and s.hits10.tolist() == [0.5, 0.7]
    assert np.isnan(s.thor_mrr[0]) and s.thor_mrr[1] == 0.4
    assert s.confirmed_share[0] == 0.6 and np.isnan(s.confirmed_share[1])
    assert learning_series([]).loss.shape == (0,)


def test_tree_order_rebuilt_from_parents_whatever_the_listed_order():
    # post-order listing with leaf-relative depths, tip given by name (as a recorder may write)
    nodes = (TreeNode("c1", "Check", "Cond", "FAILURE", "s", 0), TreeNode("s", "Seq", "Sequence", "FAILURE", "root", 1),
             TreeNode("g", "GoTo", "GoTo", "RUNNING", "root", 0), TreeNode("root", "Life", "Selector", "RUNNING", None, 2))
    order = [(n.id, d) for n, d in T.tree_order(nodes)]
    assert order == [("root", 0), ("s", 1), ("c1", 2), ("g", 1)]
    md = T.tree_markdown(TreeSnapshot(1, 10.0, "GoTo", nodes, {}))
    assert "**GoTo** ◀ tip" in md
    assert md.index("Life") < md.index("Seq") < md.index("Check") < md.index("**GoTo** ◀")
    # a dangling parent or a cycle does not lose nodes
    bad = (TreeNode("a", "A", "x", "INVALID", "b", 0), TreeNode("b", "B", "x", "INVALID", "a", 0))
    assert {n.id for n, _ in T.tree_order(bad)} == {"a", "b"}


def test_camera_images_of_any_common_format_become_rgb8():
    from bt_robot.viz.camera import as_rgb8

    assert as_rgb8(np.zeros((4, 5))).shape == (4, 5, 3)
    rgba = np.zeros((4, 5, 4), dtype=np.uint8)
    rgba[..., 0] = 200
    out = as_rgb8(rgba)
    assert out.shape == (4, 5, 3) and out[0, 0, 0] == 200
    assert as_rgb8(np.full((2, 2, 3), 0.5))[0, 0, 0] == 127
    import pytest

    with pytest.raises(ValueError, match="expected H x W"):
        as_rgb8(np.zeros(5))


def test_people_facts_list_shows_belief_person_and_status_escaped():
    from bt_robot.viz.text import people_facts_markdown

    facts = [GraphFact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, belief=0.97, person="Ann"),
             GraphFact("apple.o", "ObjInRoom", "bathroom.r", "human-confirmed", 2, belief=0.31,
                       person="<b>Ben</b>", status="doubted")]
    md = people_facts_markdown(facts)
    lines = md.splitlines()
    assert "2 (1 held, 1 doubted, 0 retracted)" in lines[0]
    assert "0.31" in lines[4] and "**doubted**" in lines[4] and "&lt;b&gt;Ben&lt;/b&gt;" in lines[4]  # doubted first
    assert "0.97" in lines[5] and "Ann" in lines[5] and "<b>" not in md
    assert people_facts_markdown([]) == "_No facts from people yet._"


# ---- the panels themselves (bt_robot.viz.panels), on a real page server (127.0.0.1) -------------


@pytest.fixture
def page():
    from bt_robot.live import LiveState
    from bt_robot.viz import serve

    live = LiveState()
    view = serve(live)
    try:
        yield live, view
    finally:
        view.stop()


def test_the_page_is_made_of_the_panels_each_following_parts_of_the_live_state(page):
    from bt_robot.viz import panels as P

    live, view = page
    kinds = {type(p) for p in view.panels.values()}
    assert {P.StatusPanel, P.QuestionPanel, P.TreePanel, P.ChatPanel, P.LearningPanel} <= kinds
    assert all(isinstance(p, P.Panel) and p.name == name for name, p in view.panels.items())
    assert {part for p in view.panels.values() for part in p.follows} >= {"tree", "robot", "question", "chat", "learning"}


def test_the_status_and_tree_panels_show_the_latest_tick(page):
    live, view = page
    status, tree = view.panels["status"], view.panels["tree"]
    live.publish_tree(_snap())
    live.publish_robot(RobotState(1.0, 2.0, 0.5, 0.8, False, "2026-01-01T00:00:00+00:00", False, 3, "asking"))
    status.update("robot")
    tree.update("tree")
    assert "tree 9.5 Hz" in status.md.content and "asking, session 3" in status.md.content
    assert tree.md.content == T.tree_markdown(_snap()) and "Is the mug \\| in?" in tree.bb_md.content


def test_the_question_panel_enables_its_answers_only_while_a_question_is_pending(page):
    live, view = page
    panel = view.panels["question"]
    live.set_question(PendingQuestion("q7", "Is the mug in the kitchen?", "yes_no"))
    panel.update("question")
    assert panel.shown.id == "q7" and not any(b.disabled for b in panel.buttons) and not panel.send.disabled
    panel.submit("")
    assert "Type an answer first" in panel.md.content
    panel.submit("yes")
    assert live.take_answer("q7") == "yes" and "Sent" in panel.md.content and "&#39;yes&#39;" in panel.md.content
    live.set_question(None)
    panel.update("question")
    assert panel.shown is None and all(b.disabled for b in panel.buttons) and panel.send.disabled


def test_the_chat_and_learning_panels_show_the_conversation_and_the_sessions(page):
    live, view = page
    chat, learning = view.panels["chat"], view.panels["learning"]
    live.say("robot", "Is the mug in the kitchen?")
    live.say("human", "yes")
    chat.update("chat")
    assert chat.history_md.content.index("yes") < chat.history_md.content.index("Is the mug")  # newest first
    chat.ask_text.value = "Where is the mug?"
    live.ask_handler = lambda q: "In the kitchen."
    chat.ask()
    assert "**Robot**: In the kitchen" in chat.ask_md.content
    learning.update("learning")
    assert "No learning session" in learning.md.content and not learning.metric_plot.visible
    live.publish_learning([{"session": 1, "loss": [1.0, 0.5], "valid_mrr": [0.1, 0.2], "valid_hits10": [0.3, 0.4],
                            "home_exam": {"mrr": 0.25, "hits10": 0.5}, "confirmed_share": 0.6}])
    learning.update("learning")
    assert "1 sessions" in learning.md.content and "MRR 0.250" in learning.md.content
    assert learning.metric_plot.visible and learning.loss_plot.visible
