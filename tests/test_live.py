import threading

from bt_robot.live import GraphFact, LiveState, PendingQuestion


def test_versions_move_only_for_the_part_written():
    live = LiveState()
    v0 = live.versions()
    live.say("robot", "hello")
    v1 = live.versions()
    assert v1["chat"] == v0["chat"] + 1 and v1["graph"] == v0["graph"]


def test_web_answer_reaches_only_the_pending_question():
    live = LiveState()
    live.set_question(PendingQuestion("q1", "Is the mug in the kitchen?", "yes_no"))
    assert not live.submit_answer("q0", "yes")
    assert live.submit_answer("q1", "yes")
    assert live.take_answer("q1") == "yes"
    assert live.take_answer("q1") is None


def test_new_facts_are_cleared_by_a_session():
    live = LiveState()
    live.add_facts([GraphFact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, new=True)])
    live.mark_session_done()
    assert [f.new for f in live.facts] == [False]


def test_reader_wakes_on_change():
    live = LiveState()
    since = live.versions()
    t = threading.Timer(0.05, lambda: live.say("robot", "x"))
    t.start()
    after = live.wait_for_change(since, timeout=5)
    assert after["chat"] == since["chat"] + 1
