"""The live view: a viser server that mirrors a :class:`LiveState` onto a web page.

The page is a set of panels (:mod:`bt_robot.viz.panels`), one per part of it, each owning its
GUI handles and its update; the server lays them out, holds the scene's geometry (where the
apartment and the graph are) and runs the update thread.

Threads: viser's own (websocket, callbacks), ``viz-update`` (polls the live state's
versions, copies what changed, has the panels that follow a part show it, throttled per part),
``viz-layout`` (the force layout). The robot's tick thread only ever meets the live state's lock,
for as long as a reference copy takes; nothing here runs on it.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from bt_robot.live import LiveState
from bt_robot.viz.layout import ForceLayout, LayoutThread
from bt_robot.viz.panels import (
    GRAPH_SIZE,
    THROTTLE,
    ChatPanel,
    GraphPanel,
    LearningPanel,
    Panel,
    QuestionPanel,
    RobotPanel,
    ScenePanel,
    StatusPanel,
    TreePanel,
)
from bt_robot.viz.run_dir import Recording


class GarbageFrameFilter(logging.Filter):
    """Turns websockets' "connection handler failed" traceback into one line when what failed is
    viser reading a client's frame (``_message_consumer``: a frame that is not a viser message,
    a text frame, a message of an unknown type or with missing fields). viser closes that one
    connection; the page and every other client stay up. Any other failure keeps its traceback."""

    def filter(self, record: logging.LogRecord) -> bool:
        """Rewrites a garbage frame's record to one line; passes every other record as it is."""
        if record.getMessage() != "connection handler failed" or not record.exc_info:
            return True
        exc = record.exc_info[1]
        tb = exc.__traceback__ if exc is not None else None
        while tb is not None and tb.tb_frame.f_code.co_name != "_message_consumer":
            tb = tb.tb_next
        if tb is None:
            return True
        peer = getattr(getattr(record, "websocket", None), "remote_address", None)
        detail = " ".join(str(exc).split())[:120]
        record.msg = (f"viser: closed a websocket connection{f' from {peer[0]}:{peer[1]}' if peer else ''} "
                      f"that sent a frame that is not a viser message ({type(exc).__name__}"
                      f"{': ' + detail if detail else ''})")
        record.args, record.exc_info, record.exc_text = (), None, None
        record.levelno, record.levelname = logging.WARNING, "WARNING"
        return True


def quiet_garbage_frames() -> None:
    """Installs :class:`GarbageFrameFilter` on websockets' server logger (once per process)."""
    logger = logging.getLogger("websockets.server")
    if not any(isinstance(f, GarbageFrameFilter) for f in logger.filters):
        logger.addFilter(GarbageFrameFilter())


@dataclass
class PushStats:
    """How long the last pushes took (seconds), for the benchmark and the status line."""

    graph_build: float = 0.0
    graph_send: float = 0.0
    graph_pushes: int = 0
    last_push: dict[str, float] = field(default_factory=dict)


class ViewServer:
    """Serves the page for one :class:`LiveState`; see :func:`bt_robot.viz.serve`.

    ``panels`` maps each panel's name (status, question, robot, tree, graph, chat, learning,
    scene) to it, in the order they are updated."""

    def __init__(self, live: LiveState, host: str = "127.0.0.1", port: int = 0,
                 recording: Recording | None = None, max_labels: int = 30) -> None:
        import viser

        self.live = live
        self.recording = recording
        self.max_labels = max_labels
        self.stats = PushStats()
        quiet_garbage_frames()
        self._server = viser.ViserServer(host=host, port=port, verbose=False)
        self.host = host
        self.port = int(self._server.get_port())
        self._stop = threading.Event()
        self.scene_bounds = (0.0, 0.0, 10.0, 8.0)
        self.graph_origin = self._graph_origin_for(self.scene_bounds)
        self.layout_thread = LayoutThread(ForceLayout())
        self.panels: dict[str, Panel] = self._build_page()
        self._set_initial_camera()
        self.layout_thread.start()
        self._thread = threading.Thread(target=self._update_loop, name="viz-update", daemon=True)
        self._thread.start()

    # ---- public ----------------------------------------------------------------------------------
    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{self.host}:{self.port}/"

    @property
    def viser_server(self) -> Any:  # the underlying viser.ViserServer (tests, benchmark)
        """The underlying viser.ViserServer (tests, benchmark)."""
        return self._server

    def stop(self) -> None:
        """Stops the update and layout threads and the server."""
        self._stop.set()
        self._thread.join(timeout=3)
        self.layout_thread.stop()
        self._server.stop()

    def set_show_prior(self, on: bool) -> None:
        """Draws the whole prior (``True``) or the focused graph (what the page's toggle does)."""
        self.graph.set_show_prior(on)

    def select(self, key: str | None) -> None:
        """Shows ``key``'s facts and predictions in the graph panel (what a node click does)."""
        self.graph.select(key)

    @property
    def graph(self) -> GraphPanel:
        """The graph panel (``panels['graph']``)."""
        return self._graph_panel

    # ---- the page --------------------------------------------------------------------------------
    def _build_page(self) -> dict[str, Panel]:
        gui = self._server.gui
        srv = self._server
        srv.scene.set_up_direction("+z")
        # nothing here casts a shadow (every object is added with cast_shadow=False), yet the default
        # light's shadow pass still ran each frame: in a software renderer it cost about half a frame
        srv.scene.configure_default_lights(True, cast_shadow=False)
        gui.configure_theme(control_width="large", dark_mode=False, show_logo=False, show_share_button=False)
        self._status = StatusPanel(self)
        with gui.add_folder("Question"):
            question = QuestionPanel(self)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Robot"):
            robot = RobotPanel(self)
        with tabs.add_tab("Tree"):
            tree = TreePanel(self)
        with tabs.add_tab("Graph"):
            self._graph_panel = GraphPanel(self)
        with tabs.add_tab("Chat"):
            chat = ChatPanel(self)
        with tabs.add_tab("Learning"):
            learning = LearningPanel(self)
        scene = ScenePanel(self)  # the apartment: in the 3D scene only
        # the status line last: it sums up what the robot and tree panels have just shown
        order: list[Panel] = [question, robot, tree, self._graph_panel, chat, learning, scene, self._status]
        return {p.name: p for p in order}

    @staticmethod
    def _graph_origin_for(bounds: tuple[float, float, float, float]) -> tuple[float, float, float]:
        return bounds[2] + 2 + GRAPH_SIZE / 2, (bounds[1] + bounds[3]) / 2, 0.05

    def set_scene_bounds(self, bounds: tuple[float, float, float, float]) -> None:
        """The apartment's extent (x0, y0, x1, y1): the graph is placed beside it, the camera on both."""
        self.scene_bounds = bounds
        self.graph_origin = self._graph_origin_for(bounds)
        self._set_initial_camera()

    def _set_initial_camera(self) -> None:
        # both the apartment and the graph in view, shifted left of the control panel
        x0, y0, x1, y1 = self.scene_bounds
        right = self.graph_origin[0] + GRAPH_SIZE / 2
        width = right - x0
        cx, cy = x0 + 0.62 * width, (y0 + y1) / 2
        self._server.initial_camera.position = (cx, cy - 0.42 * width, 0.5 * width)
        self._server.initial_camera.look_at = (cx, cy + 0.04 * width, 0.0)

    def look(self, client: Any, what: str) -> None:
        """Points ``client``'s camera at the apartment or at the knowledge graph."""
        x0, y0, x1, y1 = self.scene_bounds
        if what == "graph":
            gx, gy, _ = self.graph_origin
            client.camera.position = (gx, gy - 6.0, 13.0)
            client.camera.look_at = (gx, gy, 0.0)
        else:
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            client.camera.position = (cx, cy - 7.0, 9.0)
            client.camera.look_at = (cx, cy, 0.0)

    # ---- the update thread ----------------------------------------------------------------------
    def _update_loop(self) -> None:
        panels = list(self.panels.values())
        followers = {part: [p for p in panels if part in p.follows] for part in THROTTLE if part != "layout"}
        seen = {p: -1 for p in followers}
        last_push = {p: 0.0 for p in followers}
        while not self._stop.is_set():
            versions = self.live.wait_for_change(seen, timeout=0.1)
            now = time.monotonic()
            for part, version in versions.items():
                if part not in seen or version == seen[part] or now - last_push[part] < THROTTLE[part]:
                    continue
                seen[part] = version
                last_push[part] = now
                try:
                    for panel in followers[part]:
                        panel.update(part)
                except Exception as exc:  # kept broad: a panel's update meets whatever the robot published
                    # (a value of a shape it does not expect, a viser handle refusing it); the status line
                    # names the part and the error, and the view goes on rather than freeze the page
                    self._status.error(part, exc)
                self.stats.last_push[part] = time.monotonic() - now
            for panel in panels:
                try:
                    panel.poll(now)
                except Exception as exc:  # kept broad, as above: a panel's poll (a person's input, the
                    # layout thread's positions) failing is shown on the status line, not the end of the view
                    self._status.error(panel.what or panel.name, exc)
            # throttled parts whose version moved meanwhile are picked up on a later round
            self._stop.wait(0.02)
