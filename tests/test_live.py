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


def test_graph_facts_carry_beliefs_of_people_and_draw_doubted_answers():
    from types import SimpleNamespace

    from bt_robot.live import graph_facts

    def row(h, r, t, belief, status, people):
        return SimpleNamespace(triple=(h, r, t), belief=belief, status=status, people=people)

    kb = SimpleNamespace(current_session=2, beliefs=lambda: [
        row("mug.o", "ObjInRoom", "kitchen.r", 0.97, "held", ("ann",)),
        row("mug.o", "HasMat", "glass.m", 0.6, "doubted", ("bob", "ann")),
        row("cup.o", "HasMat", "paper.m", 0.1, "disbelieved", ("bob",))])
    rows = [("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1), ("mug.o", "HasMat", "metal.m", "prior", 0)]
    facts = {(f.head, f.relation, f.tail): f for f in graph_facts(kb, rows)}
    assert facts[("mug.o", "ObjInRoom", "kitchen.r")].belief == 0.97
    assert facts[("mug.o", "ObjInRoom", "kitchen.r")].person == "ann"
    assert facts[("mug.o", "HasMat", "metal.m")].belief is None  # the prior keeps no belief
    doubted = facts[("mug.o", "HasMat", "glass.m")]
    assert doubted.status == "doubted" and doubted.session == 2 and doubted.person == "bob, ann"
    assert ("cup.o", "HasMat", "paper.m") not in facts  # disbelieved: not drawn


def test_scene_boxes_draw_only_the_objects_present():
    from bt_robot.live import scene_boxes
    from bt_robot.world import SMALL_SCENE, load_scene

    spec = load_scene(SMALL_SCENE)
    boxes = scene_boxes(spec)
    kinds = {b.kind for b in boxes}
    assert {"floor", "wall", "location", "object", "dock"} <= kinds
    assert all(isinstance(c, int) and 0 <= c <= 255 for b in boxes for c in b.color)
    first = spec.objects[0].name
    only = scene_boxes(spec, present={first})
    assert [b.name for b in only if b.kind == "object"] == [first]
