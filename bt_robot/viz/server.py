"""The live view: a viser server that mirrors a :class:`LiveState` onto a web page.

Threads: viser's own (websocket, callbacks), ``viz-update`` (polls the live state's
versions, copies what changed, pushes it throttled per part), ``viz-layout`` (the force
layout). The robot's tick thread only ever meets the live state's lock, for as long as a
reference copy takes; nothing here runs on it.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from bt_robot.live import GraphFact, LiveState, PendingQuestion, SceneBox, TreeSnapshot
from bt_robot.viz import text as T
from bt_robot.viz.camera import camera_pose, draw_detections, yaw_wxyz
from bt_robot.viz.colors import legend_markdown
from bt_robot.viz.graph_model import (
    GraphArrays,
    build_arrays,
    drawn_facts,
    facts_about,
    graph_counts,
    graph_structure,
    people_facts,
)
from bt_robot.viz.layout import ForceLayout, LayoutThread
from bt_robot.viz.run_dir import Recording

# Minimum seconds between two pushes of a part: the page never sees more than this rate.
THROTTLE = {
    "robot": 0.1, "frame": 0.25, "tree": 0.25, "scene": 1.0, "graph": 0.5, "layout": 0.4,
    "chat": 0.2, "question": 0.1, "learning": 1.0,
}
ANSWERS = {"Yes": "yes", "No": "no", "Don't know": "I don't know"}
GRAPH_SIZE = 18.0
NUMERIC_X = {"x": {"time": False}}  # uPlot's x axis is a date by default  # metres the knowledge graph spans beside the apartment


def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    p = (1 + math.sqrt(5)) / 2
    v = np.array([[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p], [0, -1, -p], [0, 1, -p],
                  [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]], dtype=np.float32)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.uint32)
    return v, f


@dataclass
class PushStats:
    """How long the last pushes took (seconds), for the benchmark and the status line."""

    graph_build: float = 0.0
    graph_send: float = 0.0
    graph_pushes: int = 0
    last_push: dict[str, float] = field(default_factory=dict)


class ViewServer:
    """Serves the page for one :class:`LiveState`; see :func:`bt_robot.viz.serve`."""

    def __init__(self, live: LiveState, host: str = "127.0.0.1", port: int = 0,
                 recording: Recording | None = None, max_labels: int = 30) -> None:
        import viser

        self.live = live
        self.recording = recording
        self.max_labels = max_labels
        self.stats = PushStats()
        self._server = viser.ViserServer(host=host, port=port, verbose=False)
        self.host = host
        self.port = int(self._server.get_port())
        self._stop = threading.Event()
        self._lock = threading.RLock()  # guards the view's own copies below
        self._draw_lock = threading.Lock()  # one graph push at a time (update thread, checkboxes)
        self._facts: list[GraphFact] = []
        self._graph: GraphArrays | None = None
        self._graph_shape: tuple[int, ...] = (-1, -1, -1)
        self._labels: dict[str, object] = {}
        self._fact_labels: dict[str, object] = {}
        self._selected: str | None = None
        self._shown_question: PendingQuestion | None = None
        self._sent_note: str | None = None
        self._path: list[tuple[float, float]] = [(r.x, r.y) for r in (recording.robot_path if recording else [])]
        self._path_drawn = -1
        self._scene_bounds = (0.0, 0.0, 10.0, 8.0)
        self._graph_origin = (self._scene_bounds[2] + 2 + GRAPH_SIZE / 2, (self._scene_bounds[1] + self._scene_bounds[3]) / 2, 0.05)
        self._layout = LayoutThread(ForceLayout())
        self._build_gui()
        self._set_initial_camera()
        self._layout.start()
        self._thread = threading.Thread(target=self._update_loop, name="viz-update", daemon=True)
        self._thread.start()

    # ---- public ----------------------------------------------------------------------------------
    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    @property
    def viser_server(self):  # the underlying viser.ViserServer (tests, benchmark)
        return self._server

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=3)
        self._layout.stop()
        self._server.stop()

    def set_show_prior(self, on: bool) -> None:
        """Draws the whole prior (``True``) or the focused graph (what the page's toggle does)."""
        self._show_prior.value = on  # type: ignore[misc]
        self._redraw_graph()

    def select(self, key: str | None) -> None:
        """Shows ``key``'s facts and predictions in the graph panel (what a node click does)."""
        with self._lock:
            self._selected = key
            facts = list(self._facts)
        if key is None:
            self._node_md.content = "_Click a node (or type an entity) to see its facts._"
            self._pred_md.content = ""
            return
        from bt_robot.ontology import default_label

        try:
            from bt_robot.ontology import default_ontology

            label = default_ontology().label(key)
        except Exception:
            label = default_label(key)
        self._node_md.content = T.facts_markdown(key, label, facts_about(facts, key))
        self._pred_md.content = T.predictions_markdown(key, self.live.predict_handler)
        self._push_labels()

    # ---- the page --------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self._server.gui
        srv = self._server
        srv.scene.set_up_direction("+z")
        # nothing here casts a shadow (every object is added with cast_shadow=False), yet the default
        # light's shadow pass still ran each frame: in a software renderer it cost about half a frame
        srv.scene.configure_default_lights(True, cast_shadow=False)
        gui.configure_theme(control_width="large", dark_mode=False, show_logo=False, show_share_button=False)
        self._status_md = gui.add_markdown("**bt-robot live view** · waiting for the robot…")
        with gui.add_folder("Question"):
            self._question_md = gui.add_markdown(T.question_markdown(None))
            self._answer_buttons = []
            for label, color in (("Yes", "green"), ("No", "red"), ("Don't know", "gray")):
                b = gui.add_button(label, color=color, disabled=True)
                b.on_click(lambda _e, text=ANSWERS[label]: self._submit(text))
                self._answer_buttons.append(b)
            self._answer_text = gui.add_text("Correct answer", "", hint="Type the right answer, then Send")
            self._send_button = gui.add_button("Send answer", disabled=True)
            self._send_button.on_click(lambda _e: self._submit(self._answer_text.value.strip(), from_text=True))
        tabs = gui.add_tab_group()
        self._tabs = tabs
        with tabs.add_tab("Robot"):
            self._robot_md = gui.add_markdown(T.robot_markdown(None))
            self._image = gui.add_image(np.full((120, 160, 3), 40, dtype=np.uint8), label="camera", format="jpeg",
                                        visible=False)  # shown with the first frame
            b1 = gui.add_button("Look at the apartment")
            b1.on_click(lambda e: self._look(e.client, "apartment"))
            b2 = gui.add_button("Look at the knowledge graph")
            b2.on_click(lambda e: self._look(e.client, "graph"))
        with tabs.add_tab("Tree"):
            if self.recording is not None and len(self.recording.tree_snapshots) > 1:
                n = len(self.recording.tree_snapshots)
                self._replay = gui.add_slider("Replay snapshot", 0, n - 1, 1, n - 1)
                self._replay.on_update(lambda _e: self._show_tree(self.recording.tree_snapshots[int(self._replay.value)]))
            self._tree_md = gui.add_markdown(T.tree_markdown(None))
            with gui.add_folder("Blackboard", expand_by_default=True):
                self._bb_md = gui.add_markdown(T.blackboard_markdown(None))
        with tabs.add_tab("Graph"):
            self._counts_md = gui.add_markdown("_No facts yet._")
            gui.add_html(f'<div style="font-size:0.8em;padding:0 0.5em">{legend_markdown()}</div>')
            self._focus_md = gui.add_markdown("")
            self._show_prior = gui.add_checkbox(
                "All prior facts", False,
                hint="draw the whole prior; off: the facts people gave, and the prior facts that touch their nodes")
            self._show_predicted = gui.add_checkbox("Predicted facts", True, hint="draw the robot's guesses")
            for box in (self._show_prior, self._show_predicted):
                box.on_update(lambda _e: self._redraw_graph())
            self._entity_text = gui.add_text("Entity", "", hint="e.g. mug.o or mug")
            show = gui.add_button("Show facts")
            show.on_click(lambda _e: self._select_typed())
            self._node_md = gui.add_markdown("_Click a node (or type an entity) to see its facts._")
            self._pred_md = gui.add_markdown("")
            with gui.add_folder("Facts people gave", expand_by_default=True):
                self._people_md = gui.add_markdown(T.people_facts_markdown([]))
        with tabs.add_tab("Chat"):
            self._ask_text = gui.add_text("Ask the robot", "", hint="e.g. Where is the mug?")
            ask = gui.add_button("Ask")
            ask.on_click(lambda _e: self._ask())
            self._ask_md = gui.add_markdown("")
            self._sparql_text = gui.add_text("SPARQL (read-only)", "SELECT ?s ?p ?o WHERE { ?s ?p ?o } LIMIT 10", multiline=True)
            run = gui.add_button("Run query")
            run.on_click(lambda _e: self._sparql())
            self._sparql_md = gui.add_markdown("")
            with gui.add_folder("History", expand_by_default=True):
                self._chat_md = gui.add_markdown(T.chat_markdown([]))
        with tabs.add_tab("Learning"):
            self._learn_md = gui.add_markdown("_No learning session yet._")
            zero = np.zeros(2)
            xs = np.array([0.0, 1.0])
            self._loss_plot = gui.add_uplot(
                (xs, zero), ({"label": "epoch"}, {"label": "loss", "stroke": "#d62728", "width": 2}),
                title="Training loss (epochs of all sessions)", aspect=1.6, visible=False, scales=NUMERIC_X)
            self._valid_plot = gui.add_uplot(
                (xs, zero, zero), ({"label": "epoch"}, {"label": "valid MRR", "stroke": "#1f77b4", "width": 2},
                                   {"label": "valid Hits@10", "stroke": "#2ca02c", "width": 2}),
                title="Validation per epoch", aspect=1.6, visible=False, scales=NUMERIC_X)
            self._metric_plot = gui.add_uplot(
                (xs, zero, zero, zero, zero),
                ({"label": "session"}, {"label": "MRR", "stroke": "#1f77b4", "width": 2},
                 {"label": "Hits@10", "stroke": "#2ca02c", "width": 2},
                 {"label": "THOR_U MRR", "stroke": "#9467bd", "width": 2},
                 {"label": "confirmed share", "stroke": "#ff7f0e", "width": 2}),
                title="Per session", aspect=1.6, visible=False, scales=NUMERIC_X)

    def _set_initial_camera(self) -> None:
        # both the apartment and the graph in view, shifted left of the control panel
        x0, y0, x1, y1 = self._scene_bounds
        right = self._graph_origin[0] + GRAPH_SIZE / 2
        width = right - x0
        cx, cy = x0 + 0.62 * width, (y0 + y1) / 2
        self._server.initial_camera.position = (cx, cy - 0.42 * width, 0.5 * width)
        self._server.initial_camera.look_at = (cx, cy + 0.04 * width, 0.0)

    def _look(self, client, what: str) -> None:
        x0, y0, x1, y1 = self._scene_bounds
        if what == "graph":
            gx, gy, _ = self._graph_origin
            client.camera.position = (gx, gy - 6.0, 13.0)
            client.camera.look_at = (gx, gy, 0.0)
        else:
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            client.camera.position = (cx, cy - 7.0, 9.0)
            client.camera.look_at = (cx, cy, 0.0)

    # ---- callbacks (viser's threads) ------------------------------------------------------------
    def _submit(self, text: str, from_text: bool = False) -> None:
        q = self._shown_question
        if q is None:
            self._sent_note = "No question is pending."
        elif not text:
            self._sent_note = "Type an answer first."
        elif self.live.submit_answer(q.id, text):
            self._sent_note = f"Sent: {text!r}"
            if from_text:
                self._answer_text.value = ""
        else:
            self._sent_note = "That question is no longer pending."
        self._question_md.content = T.question_markdown(q, self._sent_note)

    def _select_typed(self) -> None:
        name = self._entity_text.value.strip()
        with self._lock:
            keys = {f.head for f in self._facts} | {f.tail for f in self._facts}
        if name in keys:
            self.select(name)
            return
        by_stem = [k for k in sorted(keys) if k.rpartition(".")[0] == name.replace(" ", "_").lower()]
        if by_stem:
            self.select(by_stem[0])
            return
        from bt_robot.errors import closest

        near = closest(name, sorted(keys))
        hint = f" Did you mean {', '.join(T.md_escape(k) for k in near)}?" if near else ""
        self._node_md.content = f"_Unknown entity {T.md_escape(name)}.{hint}_"
        self._pred_md.content = ""

    def _ask(self) -> None:
        question = self._ask_text.value.strip()
        if not question:
            return
        handler = self.live.ask_handler
        if handler is None:
            answer = "Asking the robot is not available in this view."
        else:
            try:
                answer = str(handler(question))
            except Exception as exc:
                answer = f"The reasoner failed: {exc}"
        self._ask_md.content = f"**You**: {T._esc(question)}<br/>**Robot**: {T._esc(answer)}"

    def _sparql(self) -> None:
        query = self._sparql_text.value.strip()
        handler = self.live.sparql_handler
        if handler is None:
            self._sparql_md.content = "_SPARQL: not available in this view._"
            return
        try:
            result = str(handler(query))
        except Exception as exc:  # a bad query is the user's: show the message
            result = f"error: {exc}"
        self._sparql_md.content = T.md_escape(result[:8000], block=True)

    # ---- the update thread ----------------------------------------------------------------------
    def _update_loop(self) -> None:
        seen = {p: -1 for p in THROTTLE if p != "layout"}
        last_push = {p: 0.0 for p in THROTTLE}
        layout_seen = -1
        while not self._stop.is_set():
            versions = self.live.wait_for_change(seen, timeout=0.1)
            now = time.monotonic()
            for part, version in versions.items():
                if part not in seen or version == seen[part] or now - last_push[part] < THROTTLE[part]:
                    continue
                seen[part] = version
                last_push[part] = now
                try:
                    getattr(self, f"_push_{part}")()
                except Exception as exc:  # never let a bad publish kill the view
                    self._status_md.content = f"**view error** while drawing {part}: {T._esc(repr(exc))}"
                self.stats.last_push[part] = time.monotonic() - now
            lv = self._layout.layout.version
            if lv != layout_seen and now - last_push["layout"] >= THROTTLE["layout"]:
                layout_seen = lv
                last_push["layout"] = now
                try:
                    self._push_layout()
                except Exception as exc:
                    self._status_md.content = f"**view error** while drawing the graph: {T._esc(repr(exc))}"
            if self._shown_question is not None:  # keep "asked N s ago" fresh at a calm rate
                if now - last_push.get("question_age", 0.0) > 2.0:
                    last_push["question_age"] = now
                    self._question_md.content = T.question_markdown(self._shown_question, self._sent_note)
            # throttled parts whose version moved meanwhile are picked up on a later round
            self._stop.wait(0.02)

    def _push_robot(self) -> None:
        r = self.live.robot
        if r is None:
            return
        self._robot_md.content = T.robot_markdown(r)
        scene = self._server.scene
        if not hasattr(self, "_robot_frame"):
            self._robot_frame = scene.add_frame("/robot", show_axes=False)
            scene.add_cylinder("/robot/body", radius=0.27, height=1.0, color=(225, 85, 20), position=(0, 0, 0.5),
                               cast_shadow=False, receive_shadow=False)
            scene.add_box("/robot/nose", dimensions=(0.25, 0.15, 0.15), color=(40, 40, 40), position=(0.3, 0, 0.9),
                          cast_shadow=False, receive_shadow=False)
        self._robot_frame.wxyz = yaw_wxyz(r.yaw)
        self._robot_frame.position = (r.x, r.y, 0.0)
        wxyz, pos = camera_pose(r)
        self._frustum = scene.add_camera_frustum("/camera", fov=r.camera_fov, aspect=r.camera_aspect, scale=0.6,
                                                 color=(255, 140, 0), wxyz=wxyz, position=pos, thickness=2.0,
                                                 thickness_units="screen") if not hasattr(self, "_frustum") else self._frustum
        self._frustum.wxyz = wxyz
        self._frustum.position = pos
        self._frustum.fov = r.camera_fov
        self._frustum.aspect = r.camera_aspect
        if not self._path or math.hypot(self._path[-1][0] - r.x, self._path[-1][1] - r.y) > 0.1:
            self._path.append((r.x, r.y))
        if len(self._path) >= 2 and (self._path_drawn < 0 or len(self._path) - self._path_drawn >= 5):
            p = np.array(self._path[-2000:], dtype=np.float32)
            seg = np.zeros((len(p) - 1, 2, 3), dtype=np.float32)
            seg[:, 0, :2], seg[:, 1, :2] = p[:-1], p[1:]
            seg[:, :, 2] = 0.03
            scene.add_line_segments("/robot_path", seg, (255, 140, 0), thickness=2.0, thickness_units="screen")
            self._path_drawn = len(self._path)
        self._push_status()

    def _push_status(self) -> None:
        r, snap = self.live.robot, self.live.tree
        parts = ["**bt-robot live view**"]
        if snap is not None:
            parts.append(f"tree {snap.tick_hz:.1f} Hz")
        if r is not None:
            parts.append(f"{r.activity}, session {r.session}")
        if self.recording is not None:
            parts.append(f"recorded run {T.md_escape(self.recording.run_dir.name)}")
            if self.recording.missing:
                parts.append("missing: " + ", ".join(T.md_escape(m) for m in self.recording.missing))
        self._status_md.content = " · ".join(parts)

    def _push_frame(self) -> None:
        rgb, dets = self.live.frame
        if rgb is None:
            return
        img = draw_detections(rgb, dets)
        self._image.image = img
        self._image.visible = True
        if hasattr(self, "_frustum"):
            small = img[:: max(1, img.shape[0] // 60), :: max(1, img.shape[0] // 60)]
            self._frustum.image = np.ascontiguousarray(small)

    def _show_tree(self, snap: TreeSnapshot | None) -> None:
        self._tree_md.content = T.tree_markdown(snap)
        self._bb_md.content = T.blackboard_markdown(snap)

    def _push_tree(self) -> None:
        if self.recording is not None and hasattr(self, "_replay"):  # the slider picks the snapshot
            self._show_tree(self.recording.tree_snapshots[int(self._replay.value)])
        else:
            self._show_tree(self.live.tree)
        self._push_status()

    def _push_scene(self) -> None:
        boxes: tuple[SceneBox, ...] = self.live.scene
        if not boxes:
            return
        scene = self._server.scene
        lo = np.min([np.array(b.center) - np.array(b.size) / 2 for b in boxes], axis=0)
        hi = np.max([np.array(b.center) + np.array(b.size) / 2 for b in boxes], axis=0)
        self._scene_bounds = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        self._graph_origin = (float(hi[0]) + 2.0 + GRAPH_SIZE / 2, float((lo[1] + hi[1]) / 2), 0.05)
        self._set_initial_camera()
        width = self._graph_origin[0] + GRAPH_SIZE / 2 - float(lo[0]) + 4.0
        height = max(float(hi[1] - lo[1]), GRAPH_SIZE) + 4.0
        scene.add_grid("/grid", width=width, height=height, cell_size=1.0, plane="xy",
                       position=(float(lo[0]) - 2.0 + width / 2, float((lo[1] + hi[1]) / 2), -0.03))
        from bt_robot.ontology import default_label

        rooms: dict[str, list[SceneBox]] = {}
        for i, b in enumerate(boxes):
            opacity = {"wall": 0.55, "floor": None}.get(b.kind, None)
            # objects by name alone: a re-push after objects arrived redraws each at its one node
            node = f"/apartment/object/{b.name}" if b.kind == "object" else f"/apartment/{b.kind}/{i}_{b.name}"
            scene.add_box(node, dimensions=b.size, color=b.color, position=b.center,
                          wxyz=yaw_wxyz(float(getattr(b, "yaw", 0.0) or 0.0)), opacity=opacity,
                          cast_shadow=False, receive_shadow=False)  # shadows would double a software redraw
            if b.kind == "floor" and b.room:
                rooms.setdefault(b.room, []).append(b)
            if b.kind == "location":
                scene.add_label(f"/apartment/labels/{b.name}", default_label(b.cls) if b.cls else b.name.replace("_", " "),
                                position=(b.center[0], b.center[1], b.center[2] + b.size[2] / 2 + 0.1),
                                font_screen_scale=0.7, anchor="bottom-center")
        for room, floor in rooms.items():
            c = floor[0].center
            scene.add_label(f"/apartment/rooms/{room}", room.replace("_", " "), position=(c[0], c[1], 0.05),
                            font_screen_scale=1.1, anchor="center-center")
        self._graph_shape = (-1, -1, -1)  # the graph moves with the apartment: redraw it

    def _push_graph(self) -> None:
        facts = self.live.facts
        with self._lock:
            self._facts = facts
        self._lay_out(facts)
        self._counts_md.content = T.counts_markdown(graph_counts(facts))
        self._people_md.content = T.people_facts_markdown(people_facts(facts))
        if self._selected is not None:
            self.select(self._selected)

    def _lay_out(self, facts: list[GraphFact]) -> None:
        """The layout gets the drawn graph only: the focused one opens small and readable."""
        drawn = self._drawn_facts(facts)
        keys, edges = graph_structure(drawn)
        self._layout.set_graph(keys, edges)
        n_people = len(people_facts(facts))
        if self._show_prior.value:
            note = f"Drawn: all {len(drawn)} facts."
        elif n_people:
            note = (f"Drawn: the {n_people} facts people gave and {len(drawn) - n_people} facts touching their nodes "
                    f"(of {len(facts)}); tick *All prior facts* for the rest.")
        else:
            note = "_No facts from people yet: tick *All prior facts* to draw the prior._"
        self._focus_md.content = note

    def _redraw_graph(self) -> None:
        with self._lock:
            facts = list(self._facts)
            self._graph_shape = (-1, -1, -1)
        self._lay_out(facts)
        self._push_layout()

    def _drawn_facts(self, facts: list[GraphFact]) -> list[GraphFact]:
        return drawn_facts(facts, show_prior=bool(self._show_prior.value),
                           show_predicted=bool(self._show_predicted.value))

    def _push_layout(self) -> None:
        with self._draw_lock:
            self._push_layout_locked()

    def _push_layout_locked(self) -> None:
        t0 = time.perf_counter()
        keys, pos = self._layout.layout.positions()
        with self._lock:
            facts = self._drawn_facts(list(self._facts))
            selected = self._selected
        if not keys:
            self._clear_graph()
            return
        extent = float(np.max(np.ptp(pos, axis=0))) if len(pos) > 1 else 1.0
        spacing = GRAPH_SIZE / max(extent, 4.0)
        arrays = build_arrays(facts, keys, pos, origin=self._graph_origin, spacing=spacing,
                              max_labels=self.max_labels, selected=selected, label_spacing=GRAPH_SIZE / 16)
        t1 = time.perf_counter()
        self._draw_graph(arrays)
        t2 = time.perf_counter()
        self.stats.graph_build, self.stats.graph_send = t1 - t0, t2 - t1
        self.stats.graph_pushes += 1

    def _clear_graph(self) -> None:
        with self._server.atomic():
            for name in ("_nodes", "_edges", "_halo", "_dashed"):
                if hasattr(self, name):
                    getattr(self, name).remove()
                    delattr(self, name)
            for labels in (self._labels, self._fact_labels):
                for handle in labels.values():
                    handle.remove()  # type: ignore[attr-defined]
                labels.clear()
            with self._lock:
                self._graph = None
                self._graph_shape = (-1, -1, -1)

    def _draw_graph(self, g: GraphArrays) -> None:
        scene = self._server.scene
        n, m = len(g.keys), len(g.segments)
        shape = (n, m, len(g.new_nodes), len(g.dashed))
        with self._server.atomic():
            if shape != self._graph_shape:
                v, f = _icosahedron()
                wxyz = np.tile(np.array([1.0, 0, 0, 0], dtype=np.float32), (n, 1))
                self._nodes = scene.add_batched_meshes_simple(
                    "/graph/nodes", v, f, batched_wxyzs=wxyz, batched_positions=g.positions,
                    batched_scales=g.node_scales, batched_colors=g.node_colors, lod="off", cast_shadow=False,
                    receive_shadow=False)
                self._nodes.on_click(self._on_node_click)
                # no held edge (only doubted answers): one zero-length segment keeps the one handle
                segments = g.segments if m else np.zeros((1, 2, 3), dtype=np.float32) + g.positions[:1, None]
                colors = g.segment_colors if m else np.zeros((1, 2, 3), dtype=np.uint8)
                self._edges = scene.add_line_segments("/graph/edges", segments, colors, thickness=1.5,
                                                      thickness_units="screen")
                if len(g.dashed):
                    self._dashed = scene.add_line_segments("/graph/doubted", g.dashed, g.dashed_colors, thickness=2.5,
                                                           thickness_units="screen")
                elif hasattr(self, "_dashed"):
                    self._dashed.remove()
                    del self._dashed
                if len(g.new_nodes):
                    k = len(g.new_nodes)
                    self._halo = scene.add_batched_meshes_simple(
                        "/graph/new", v, f, batched_wxyzs=np.tile(np.array([1.0, 0, 0, 0], dtype=np.float32), (k, 1)),
                        batched_positions=g.positions[g.new_nodes], batched_scales=g.node_scales[g.new_nodes] * 1.8,
                        batched_colors=(255, 196, 0), opacity=0.35, lod="off", cast_shadow=False, receive_shadow=False)
                elif hasattr(self, "_halo"):
                    self._halo.remove()
                    del self._halo
                self._graph_shape = shape
            else:
                self._nodes.batched_positions = g.positions
                self._nodes.batched_scales = g.node_scales
                self._nodes.batched_colors = g.node_colors
                if m:
                    self._edges.points = g.segments
                    self._edges.colors = g.segment_colors
                if len(g.dashed) and hasattr(self, "_dashed"):
                    self._dashed.points = g.dashed
                    self._dashed.colors = g.dashed_colors
                if len(g.new_nodes) and hasattr(self, "_halo"):
                    self._halo.batched_positions = g.positions[g.new_nodes]
            with self._lock:
                self._graph = g
            self._push_labels()
            self._push_fact_labels(g)

    def _push_fact_labels(self, g: GraphArrays) -> None:
        """The belief and the person of the facts people gave, at their edges' middles."""
        wanted = {fid: (text, pos) for fid, text, pos in g.fact_labels}
        for fid in list(self._fact_labels):
            if fid not in wanted:
                self._fact_labels.pop(fid).remove()  # type: ignore[attr-defined]
        for fid, (text, pos) in wanted.items():
            handle = self._fact_labels.get(fid)
            if handle is not None:
                if handle.text != text:  # type: ignore[attr-defined]
                    handle.text = text  # type: ignore[attr-defined]
                handle.position = pos  # type: ignore[attr-defined]
            else:
                self._fact_labels[fid] = self._server.scene.add_label(
                    f"/graph/facts/{fid}", text, position=pos, font_screen_scale=0.6, anchor="center-center")

    def _push_labels(self) -> None:
        with self._lock:
            g = self._graph
            selected = self._selected
        if g is None:
            return
        index = {k: i for i, k in enumerate(g.keys)}
        wanted = list(g.label_keys)
        if selected and selected in index and selected not in wanted:
            wanted.append(selected)
        scene = self._server.scene
        from bt_robot.ontology import default_label

        for key in list(self._labels):
            if key not in wanted:
                self._labels.pop(key).remove()  # type: ignore[attr-defined]
        for key in wanted:
            i = index[key]
            p = g.positions[i] + np.array([0, 0, g.node_scales[i] + 0.05], dtype=np.float32)
            if key in self._labels:
                self._labels[key].position = p  # type: ignore[attr-defined]
            else:
                text = default_label(key) + (" ◀" if key == selected else "")
                self._labels[key] = scene.add_label(f"/graph/labels/{key}", text, position=p, font_screen_scale=0.75,
                                                    anchor="bottom-center")

    def _on_node_click(self, event) -> None:
        with self._lock:
            g = self._graph
        i = event.instance_index
        if g is None or i is None or not (0 <= i < len(g.keys)):
            return
        self.select(g.keys[i])
        self._entity_text.value = g.keys[i]

    def _push_chat(self) -> None:
        # a recording's lines all carry the time it was loaded: leave the stamps out
        self._chat_md.content = T.chat_markdown(self.live.chat, show_time=self.recording is None)

    def _push_question(self) -> None:
        q = self.live.question
        if q is None or self._shown_question is None or q.id != self._shown_question.id:
            if q is not None:
                self._sent_note = None
        self._shown_question = q
        for b in self._answer_buttons:
            b.disabled = q is None
        self._send_button.disabled = q is None
        self._question_md.content = T.question_markdown(q, self._sent_note)

    def _push_learning(self) -> None:
        from bt_robot.viz.learning import learning_series

        sessions = list(self.live.learning)
        if not sessions:
            self._learn_md.content = "_No learning session yet._"
            return
        ls = learning_series(sessions)
        if len(ls.epoch) >= 2:
            self._loss_plot.data = (ls.epoch, ls.loss)
            self._loss_plot.visible = True
            if not np.all(np.isnan(ls.valid_mrr)):
                self._valid_plot.data = (ls.epoch, ls.valid_mrr, ls.valid_hits10)
                self._valid_plot.visible = True
        x, cols = ls.session, (ls.mrr, ls.hits10, ls.thor_mrr, ls.confirmed_share)
        if len(x) == 1:  # a line needs two points: repeat the only session
            x = np.array([x[0] - 0.5, x[0] + 0.5])
            cols = tuple(np.repeat(c, 2) for c in cols)
        self._metric_plot.data = (x, *cols)
        self._metric_plot.visible = True

        def fmt(v: float, spec: str = ".3f") -> str:
            return "–" if np.isnan(v) else format(v, spec)

        self._learn_md.content = (
            f"{len(ls.session)} sessions · last: MRR {fmt(ls.mrr[-1])}, Hits@10 {fmt(ls.hits10[-1])}, "
            f"THOR_U MRR {fmt(ls.thor_mrr[-1])}, confirmed share {fmt(ls.confirmed_share[-1], '.2f')}"
        )
