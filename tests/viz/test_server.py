import socket
import time

import pytest

from bt_robot.cli import main
from bt_robot.live import LiveState, PendingQuestion
from bt_robot.viz import serve
from bt_robot.viz.demo import ScriptedRun, record_demo_run, synthetic_graph
from bt_robot.viz.graph_model import drawn_facts


def _wait(cond, timeout=10.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return False


def test_serve_binds_localhost_free_port_and_draws_state():
    live = LiveState()
    robot = ScriptedRun(live, question_every=3, facts=synthetic_graph(40, 120))
    for _ in range(4):
        robot.step()
    view = serve(live)
    try:
        assert view.url == f"http://127.0.0.1:{view.port}/" and view.port > 0
        with socket.create_connection(("127.0.0.1", view.port), timeout=2):
            pass
        assert _wait(lambda: view.stats.graph_pushes > 0)
        assert _wait(lambda: view.panels['question'].shown is not None)
        assert "Is the mug" in view.panels['question'].md.content
        # the panel opens focused: the facts people gave and the facts touching their nodes
        assert _wait(lambda: view.graph.arrays is not None and len(view.graph.arrays.segments) == len(drawn_facts(live.facts)))
        assert len(drawn_facts(live.facts)) < len(live.facts)
        # the page's Yes button reaches the tree through submit_answer
        qid = view.panels['question'].shown.id
        view.panels['question'].submit("yes")
        assert live.take_answer(qid) == "yes"
        # a stale question is refused, and said so
        live.set_question(PendingQuestion("other", "Is it?", "yes_no"))
        view.panels['question'].shown = PendingQuestion("gone", "old", "yes_no")
        view.panels['question'].submit("no")
        assert "no longer pending" in view.panels['question'].md.content
        # clicking a node shows its facts; predictions say when unavailable
        live.predict_handler = None
        key = view.graph.arrays.keys[0]
        view.select(key)
        from bt_robot.viz.text import md_escape

        assert md_escape(key) in view.graph.node_md.content and "not available in this view" in view.graph.pred_md.content
        view.graph.entity_text.value = "nonexistent_thing"
        view.graph.select_typed()
        assert "Unknown entity" in view.graph.node_md.content
        view.panels['chat'].sparql()
        assert "not available" in view.panels['chat'].sparql_md.content
        # a click on a node of the batched mesh: its instance index names the entity
        from types import SimpleNamespace

        view.graph.on_node_click(SimpleNamespace(instance_index=3))
        assert view.graph.selected == view.graph.arrays.keys[3] and view.graph.entity_text.value == view.graph.arrays.keys[3]
        assert view.graph.arrays.keys[3] in view.graph.labels  # the selected node gets a label
        # the prior's toggle draws every fact (still one segment array), and back
        view.set_show_prior(True)
        assert len(view.graph.arrays.segments) == len(live.facts)
        view.set_show_prior(False)
        assert len(view.graph.arrays.segments) == len(drawn_facts(live.facts))
        live.sparql_handler = lambda q: "| s | p | o |\n| a | b | c |"
        view.panels['chat'].sparql()
        assert "| a | b | c |" in view.panels['chat'].sparql_md.content
        live.ask_handler = lambda q: "The mug is usually in the kitchen."
        view.panels['chat'].ask_text.value = "Where is the mug?"
        view.panels['chat'].ask()
        assert "usually in the kitchen" in view.panels['chat'].ask_md.content
    finally:
        view.stop()


def test_view_follows_a_publisher_at_full_speed():
    # the publisher never waits for the view (timing is in bench/bench_viz.py); the view
    # catches up with the latest state of every part
    live = LiveState()
    robot = ScriptedRun(live, question_every=7, facts=synthetic_graph(300, 2000))
    view = serve(live)
    try:
        for _ in range(60):
            robot.step()
        assert _wait(lambda: view.panels['question'].shown == live.question)
        assert _wait(lambda: f"Tick** {live.tree.tick}" in view.panels['tree'].md.content)
        assert _wait(lambda: view.graph.arrays is not None and len(view.graph.arrays.segments) == len(drawn_facts(live.facts)))
        assert _wait(lambda: f"x={live.robot.x:.2f}" in view.panels['robot'].md.content)
    finally:
        view.stop()


def test_view_command_serves_a_run_dir_and_exits(tmp_path, capsys):
    run_dir = record_demo_run(tmp_path / "run", steps=20)
    assert main(["view", str(run_dir), "--port", "0", "--exit-after", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "view: http://127.0.0.1:" in out and "read scene.json" in out


def test_view_command_errors_are_user_errors(tmp_path, capsys):
    assert main(["view"]) == 2
    assert "give either a run directory or --demo" in capsys.readouterr().err
    assert main(["view", str(tmp_path / "missing"), "--port", "0"]) == 2
    assert "does not exist" in capsys.readouterr().err
    with pytest.raises(SystemExit) as refused:  # argparse's own range check of the port
        main(["view", "--demo", "--port", "70000"])
    assert refused.value.code == 2 and "--port: 70000 is out of range" in capsys.readouterr().err


def test_recorded_run_has_replay_slider_and_path(tmp_path):
    from bt_robot.viz import load_recording

    rec = load_recording(record_demo_run(tmp_path / "run", steps=30))
    view = serve(rec.live, recording=rec)
    try:
        assert view.panels['tree'].replay.max == 29 and view.panels['tree'].replay.value == 29
        assert _wait(lambda: f"Tick** {rec.tree_snapshots[-1].tick}" in view.panels['tree'].md.content)
        view.panels['tree'].show(rec.tree_snapshots[3])  # what moving the slider does
        assert f"Tick** {rec.tree_snapshots[3].tick}" in view.panels['tree'].md.content
        assert _wait(lambda: view.panels['robot'].path_drawn >= 30)  # the recorded path is drawn
        assert _wait(lambda: "recorded run" in view.panels['status'].md.content)
    finally:
        view.stop()


def test_unbindable_host_is_a_user_error(capsys):
    from bt_robot.errors import UserError

    with pytest.raises(UserError, match="not a known address"):
        serve(LiveState(), host="no-such-host.invalid")
    assert main(["view", "--demo", "--host", "999.1.1.1", "--port", "0", "--exit-after", "0.1"]) == 2
    assert "use 127.0.0.1" in capsys.readouterr().err


def test_objects_that_arrive_are_drawn_once_each_when_the_scene_is_republished():
    from bt_robot.live import SceneBox

    def boxes(objects):
        return [SceneBox("kitchen_1", "floor", (2, 2, 0), (4, 4, 0.01), (200, 200, 200), "kitchen_1", "kitchen.r"),
                SceneBox("table_1", "location", (2, 2, 0.4), (1, 1, 0.8), (120, 90, 60), "kitchen_1", "diningtable.l")] + [
            SceneBox(n, "object", (1.5 + 0.3 * i, 2, 0.85), (0.1, 0.1, 0.1), (200, 0, 0), None, "mug.o")
            for i, n in enumerate(objects)]

    live = LiveState()
    live.publish_scene(boxes(["mug_1", "vase_1"]))
    view = serve(live)
    try:
        nodes = view.viser_server.scene._handle_from_node_name
        assert _wait(lambda: "/apartment/object/vase_1" in nodes)
        live.publish_scene(boxes(["mug_1", "cup_1", "vase_1"]))  # cup_1 came home
        assert _wait(lambda: "/apartment/object/cup_1" in nodes)
        objects = sorted(k for k in nodes if k.startswith("/apartment/object/"))
        assert objects == ["/apartment/object/cup_1", "/apartment/object/mug_1", "/apartment/object/vase_1"]
    finally:
        view.stop()


def _send_frames(port, frames):
    """Each frame on a fresh viser-protocol websocket to 127.0.0.1; what the server did with it."""
    import asyncio

    import viser
    from websockets.asyncio.client import connect

    async def go():
        closes = []
        for frame in frames:
            async with connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                               max_size=None, open_timeout=5) as ws:
                await ws.send(frame)
                try:
                    while True:  # the server's backlog, then its close
                        await asyncio.wait_for(ws.recv(), 5)
                except Exception:
                    pass
                closes.append(ws.close_code)
        return closes

    return asyncio.run(go())


def test_garbage_websocket_frames_leave_one_line_each_and_the_page_stays_up(caplog):
    import logging
    import os
    import urllib.request

    frames = [b"\x00garbage", os.urandom(512), "a text frame", b"\x93\x01\x02\x03",
              b"\x82\xa4type\xa3bad\xa1x\x01", b"\x81\xa4type\xb0GuiUpdateMessage"]
    view = serve(LiveState())
    try:
        with caplog.at_level(logging.INFO, logger="websockets.server"):
            closes = _send_frames(view.port, frames)
        assert closes == [1011] * len(frames)  # the sender's connection closed, nothing else
        failed = [r for r in caplog.records if r.name == "websockets.server" and r.levelno >= logging.WARNING]
        assert len(failed) == len(frames), [r.getMessage() for r in failed]
        for record in failed:
            assert record.exc_info is None and "\n" not in record.getMessage()
            assert "sent a frame that is not a viser message" in record.getMessage()
            assert "from 127.0.0.1:" in record.getMessage()
        with urllib.request.urlopen(view.url, timeout=5) as page:
            assert page.status == 200
        assert view._thread.is_alive()
    finally:
        view.stop()


def test_a_handler_failure_that_is_not_a_clients_frame_keeps_its_traceback():
    import logging
    import sys

    from bt_robot.viz.server import GarbageFrameFilter

    try:
        raise RuntimeError("the server's own bug")
    except RuntimeError:
        record = logging.LogRecord("websockets.server", logging.ERROR, __file__, 1, "connection handler failed",
                                   (), sys.exc_info())
    assert GarbageFrameFilter().filter(record)
    assert record.exc_info is not None and record.getMessage() == "connection handler failed"
