"""The page's parts, one panel each: its GUI handles (and scene nodes) and how it is updated.

A panel is built inside the folder or tab the server opens for it (so the server decides the
page's layout, the panel what it shows). ``follows`` names the :class:`~bt_robot.live.LiveState`
parts whose change calls :meth:`Panel.update` (throttled by the server, see ``THROTTLE``);
:meth:`Panel.poll` runs on every round of the server's update thread, for what changes without
a new publish (the graph's layout, a question's age). Callbacks run on viser's threads.
"""

from __future__ import annotations

import math
import threading
import time
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from bt_robot.live import GraphFact, PendingQuestion, SceneBox, TreeSnapshot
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

if TYPE_CHECKING:  # pragma: no cover
    from bt_robot.viz.server import ViewServer

# Minimum seconds between two pushes of a part: the page never sees more than this rate.
THROTTLE = {
    "robot": 0.1, "frame": 0.25, "tree": 0.25, "scene": 1.0, "graph": 0.5, "layout": 0.4,
    "chat": 0.2, "question": 0.1, "learning": 1.0,
}
ANSWERS = {"Yes": "yes", "No": "no", "Don't know": "I don't know"}
ANSWER_COLORS: tuple[tuple[str, Literal["green", "red", "gray"]], ...] = (
    ("Yes", "green"), ("No", "red"), ("Don't know", "gray"))
GRAPH_SIZE = 18.0  # metres the knowledge graph spans beside the apartment
NUMERIC_X: Any = {"x": {"time": False}}  # uPlot's x axis is a date by default
NO_NODE = "_Click a node (or type an entity) to see its facts._"


def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    p = (1 + math.sqrt(5)) / 2
    v = np.array([[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p], [0, -1, -p], [0, 1, -p],
                  [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]], dtype=np.float32)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.uint32)
    return v, f


class Panel:
    """One part of the page. Subclasses build their handles in ``__init__`` (inside the folder
    or tab the server has opened) and update them in :meth:`update`."""

    name = "panel"
    follows: tuple[str, ...] = ()  # LiveState parts whose change calls update(part)
    what = ""  # how an error while drawing it is named on the status line ("" = the part's name)

    def __init__(self, view: ViewServer) -> None:
        self.view = view
        self.live = view.live
        self.gui = view.viser_server.gui
        self.scene = view.viser_server.scene

    def update(self, part: str) -> None:
        """``part`` of the live state changed: show it."""

    def poll(self, now: float) -> None:
        """Every round of the update thread (``now``: time.monotonic())."""


class StatusPanel(Panel):
    """The line at the top: the tree's rate, the robot's activity and session, a recording's name."""

    name = "status"
    follows = ("tree", "robot")

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        self.md = self.gui.add_markdown("**bt-robot live view** · waiting for the robot…")

    def update(self, part: str) -> None:
        """Shows the tree's rate and the robot's activity."""
        r, snap = self.live.robot, self.live.tree
        recording = self.view.recording
        parts = ["**bt-robot live view**"]
        if snap is not None:
            parts.append(f"tree {snap.tick_hz:.1f} Hz")
        if r is not None:
            parts.append(f"{r.activity}, session {r.session}")
        if recording is not None:
            parts.append(f"recorded run {T.md_escape(recording.run_dir.name)}")
            if recording.missing:
                parts.append("missing: " + ", ".join(T.md_escape(m) for m in recording.missing))
        self.md.content = " · ".join(parts)

    def error(self, what: str, exc: BaseException) -> None:
        """Says on the status line that drawing ``what`` failed."""
        self.md.content = f"**view error** while drawing {what}: {T._esc(repr(exc))}"


class QuestionPanel(Panel):
    """The pending question and the answer buttons (the web human answers here)."""

    name = "question"
    follows = ("question",)

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.shown: PendingQuestion | None = None
        self.sent_note: str | None = None
        self._age_shown = 0.0
        self.md = gui.add_markdown(T.question_markdown(None))
        self.buttons = []
        for label, color in ANSWER_COLORS:
            b = gui.add_button(label, color=color, disabled=True)
            b.on_click(self._answer_with(ANSWERS[label]))
            self.buttons.append(b)
        self.text = gui.add_text("Correct answer", "", hint="Type the right answer, then Send")
        self.send = gui.add_button("Send answer", disabled=True)
        self.send.on_click(lambda _e: self.submit(self.text.value.strip(), from_text=True))

    def _answer_with(self, text: str):
        return lambda _e: self.submit(text)

    def submit(self, text: str, from_text: bool = False) -> None:
        """Sends ``text`` as the answer to the question shown, and says how that went."""
        q = self.shown
        if q is None:
            self.sent_note = "No question is pending."
        elif not text:
            self.sent_note = "Type an answer first."
        elif self.live.submit_answer(q.id, text):
            self.sent_note = f"Sent: {text!r}"
            if from_text:
                self.text.value = ""
        else:
            self.sent_note = "That question is no longer pending."
        self.md.content = T.question_markdown(q, self.sent_note)

    def update(self, part: str) -> None:
        """Shows the pending question; the buttons are enabled while there is one."""
        q = self.live.question
        if q is None or self.shown is None or q.id != self.shown.id:
            if q is not None:
                self.sent_note = None
        self.shown = q
        for b in self.buttons:
            b.disabled = q is None
        self.send.disabled = q is None
        self.md.content = T.question_markdown(q, self.sent_note)

    def poll(self, now: float) -> None:
        """Refreshes the shown question's age every 2 s."""
        if self.shown is not None and now - self._age_shown > 2.0:  # keep "asked N s ago" fresh at a calm rate
            self._age_shown = now
            self.md.content = T.question_markdown(self.shown, self.sent_note)


class RobotPanel(Panel):
    """The Robot tab (state, camera image, where to look) and the robot in the scene: its body,
    the camera frustum (showing the camera's frame) and the path it drove."""

    name = "robot"
    follows = ("robot", "frame")

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.md = gui.add_markdown(T.robot_markdown(None))
        self.image = gui.add_image(np.full((120, 160, 3), 40, dtype=np.uint8), label="camera", format="jpeg",
                                   visible=False)  # shown with the first frame
        b1 = gui.add_button("Look at the apartment")
        b1.on_click(lambda e: view.look(e.client, "apartment"))
        b2 = gui.add_button("Look at the knowledge graph")
        b2.on_click(lambda e: view.look(e.client, "graph"))
        recording = view.recording
        self.path: list[tuple[float, float]] = [(r.x, r.y) for r in (recording.robot_path if recording else [])]
        self.path_drawn = -1
        self._frame: Any = None  # the robot's scene frame, made with its first state
        self._frustum: Any = None

    def update(self, part: str) -> None:
        """Shows the robot's state (``robot``) or the camera's image (``frame``)."""
        if part == "frame":
            self._show_frame()
        else:
            self._show_robot()

    def _show_robot(self) -> None:
        r = self.live.robot
        if r is None:
            return
        self.md.content = T.robot_markdown(r)
        scene = self.scene
        if self._frame is None:
            self._frame = scene.add_frame("/robot", show_axes=False)
            scene.add_cylinder("/robot/body", radius=0.27, height=1.0, color=(225, 85, 20), position=(0, 0, 0.5),
                               cast_shadow=False, receive_shadow=False)
            scene.add_box("/robot/nose", dimensions=(0.25, 0.15, 0.15), color=(40, 40, 40), position=(0.3, 0, 0.9),
                          cast_shadow=False, receive_shadow=False)
        self._frame.wxyz = yaw_wxyz(r.yaw)
        self._frame.position = (r.x, r.y, 0.0)
        wxyz, pos = camera_pose(r)
        if self._frustum is None:
            self._frustum = scene.add_camera_frustum("/camera", fov=r.camera_fov, aspect=r.camera_aspect, scale=0.6,
                                                     color=(255, 140, 0), wxyz=wxyz, position=pos, thickness=2.0,
                                                     thickness_units="screen")
        self._frustum.wxyz = wxyz
        self._frustum.position = pos
        self._frustum.fov = r.camera_fov
        self._frustum.aspect = r.camera_aspect
        if not self.path or math.hypot(self.path[-1][0] - r.x, self.path[-1][1] - r.y) > 0.1:
            self.path.append((r.x, r.y))
        if len(self.path) >= 2 and (self.path_drawn < 0 or len(self.path) - self.path_drawn >= 5):
            p = np.array(self.path[-2000:], dtype=np.float32)
            seg = np.zeros((len(p) - 1, 2, 3), dtype=np.float32)
            seg[:, 0, :2], seg[:, 1, :2] = p[:-1], p[1:]
            seg[:, :, 2] = 0.03
            scene.add_line_segments("/robot_path", seg, (255, 140, 0), thickness=2.0, thickness_units="screen")
            self.path_drawn = len(self.path)

    def _show_frame(self) -> None:
        rgb, dets = self.live.frame
        if rgb is None:
            return
        img = draw_detections(rgb, dets)
        self.image.image = img
        self.image.visible = True
        if self._frustum is not None:
            small = img[:: max(1, img.shape[0] // 60), :: max(1, img.shape[0] // 60)]
            self._frustum.image = np.ascontiguousarray(small)


class TreePanel(Panel):
    """The Tree tab: the tree, its blackboard, and a recording's replay slider."""

    name = "tree"
    follows = ("tree",)

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.snapshots: list[TreeSnapshot] = list(view.recording.tree_snapshots) if view.recording else []
        self.replay = None
        if len(self.snapshots) > 1:
            n = len(self.snapshots)
            self.replay = gui.add_slider("Replay snapshot", 0, n - 1, 1, n - 1)
            self.replay.on_update(lambda _e: self.show(self._replayed()))
        self.md = gui.add_markdown(T.tree_markdown(None))
        with gui.add_folder("Blackboard", expand_by_default=True):
            self.bb_md = gui.add_markdown(T.blackboard_markdown(None))

    def _replayed(self) -> TreeSnapshot:
        assert self.replay is not None
        return self.snapshots[int(self.replay.value)]

    def show(self, snap: TreeSnapshot | None) -> None:
        """Shows ``snap`` (a live or a replayed snapshot)."""
        self.md.content = T.tree_markdown(snap)
        self.bb_md.content = T.blackboard_markdown(snap)

    def update(self, part: str) -> None:
        """Shows the latest snapshot, or the replay slider's."""
        self.show(self._replayed() if self.replay is not None else self.live.tree)  # the slider picks the snapshot


class ScenePanel(Panel):
    """The apartment in the scene: boxes, labels and the ground grid; its bounds place the graph
    and the camera (the server's geometry)."""

    name = "scene"
    follows = ("scene",)

    def update(self, part: str) -> None:
        """Draws the apartment's boxes and labels, moves the graph beside it."""
        boxes: tuple[SceneBox, ...] = self.live.scene
        if not boxes:
            return
        scene, view = self.scene, self.view
        lo = np.min([np.array(b.center) - np.array(b.size) / 2 for b in boxes], axis=0)
        hi = np.max([np.array(b.center) + np.array(b.size) / 2 for b in boxes], axis=0)
        view.set_scene_bounds((float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])))
        width = view.graph_origin[0] + GRAPH_SIZE / 2 - float(lo[0]) + 4.0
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
        view.graph.invalidate()  # the graph moves with the apartment: redraw it


class GraphPanel(Panel):
    """The Graph tab (counts, legend, toggles, a node's facts and predictions, the facts people
    gave) and the knowledge graph in the scene, laid out by the server's force layout."""

    name = "graph"
    follows = ("graph",)
    what = "the graph"

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.layout = view.layout_thread
        self.lock = threading.RLock()  # guards the panel's copies below
        self._draw_lock = threading.Lock()  # one graph push at a time (update thread, checkboxes)
        self.facts: list[GraphFact] = []
        self.arrays: GraphArrays | None = None
        self.shape: tuple[int, ...] = (-1, -1, -1)
        self.labels: dict[str, Any] = {}
        self.fact_labels: dict[str, Any] = {}
        self.selected: str | None = None
        self._handles: dict[str, Any] = {}  # "nodes", "edges", "halo", "dashed": the scene's graph handles
        self._layout_seen = -1
        self._layout_pushed = 0.0
        self.counts_md = gui.add_markdown("_No facts yet._")
        gui.add_html(f'<div style="font-size:0.8em;padding:0 0.5em">{legend_markdown()}</div>')
        self.focus_md = gui.add_markdown("")
        self.show_prior = gui.add_checkbox(
            "All prior facts", False,
            hint="draw the whole prior; off: the facts people gave, and the prior facts that touch their nodes")
        self.show_predicted = gui.add_checkbox("Predicted facts", True, hint="draw the robot's guesses")
        for box in (self.show_prior, self.show_predicted):
            box.on_update(lambda _e: self.redraw())
        self.entity_text = gui.add_text("Entity", "", hint="e.g. mug.o or mug")
        show = gui.add_button("Show facts")
        show.on_click(lambda _e: self.select_typed())
        self.node_md = gui.add_markdown(NO_NODE)
        self.pred_md = gui.add_markdown("")
        with gui.add_folder("Facts people gave", expand_by_default=True):
            self.people_md = gui.add_markdown(T.people_facts_markdown([]))

    # ---- what the page does -------------------------------------------------------------------
    def set_show_prior(self, on: bool) -> None:
        """Draws the whole prior (``True``) or the focused graph."""
        self.show_prior.value = on
        self.redraw()

    def select(self, key: str | None) -> None:
        """Shows ``key``'s facts and predictions (what a node click does)."""
        with self.lock:
            self.selected = key
            facts = list(self.facts)
        if key is None:
            self.node_md.content = NO_NODE
            self.pred_md.content = ""
            return
        from bt_robot.ontology import default_label

        try:
            from bt_robot.ontology import shared_ontology

            label = shared_ontology().label(key)
        except Exception:
            label = default_label(key)
        self.node_md.content = T.facts_markdown(key, label, facts_about(facts, key))
        self.pred_md.content = T.predictions_markdown(key, self.live.predict_handler)
        self._push_labels()

    def select_typed(self) -> None:
        """Selects the entity typed in the Entity box (by key or by name), or says which ones come close."""
        name = self.entity_text.value.strip()
        with self.lock:
            keys = {f.head for f in self.facts} | {f.tail for f in self.facts}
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
        self.node_md.content = f"_Unknown entity {T.md_escape(name)}.{hint}_"
        self.pred_md.content = ""

    def on_node_click(self, event: Any) -> None:
        """A click on a node of the batched mesh: its instance index names the entity."""
        with self.lock:
            g = self.arrays
        i = event.instance_index
        if g is None or i is None or not (0 <= i < len(g.keys)):
            return
        self.select(g.keys[i])
        self.entity_text.value = g.keys[i]

    # ---- updates --------------------------------------------------------------------------------
    def update(self, part: str) -> None:
        """Takes the live graph's facts: the layout, counts and the facts people gave."""
        facts = self.live.facts
        with self.lock:
            self.facts = facts
        self._lay_out(facts)
        self.counts_md.content = T.counts_markdown(graph_counts(facts))
        self.people_md.content = T.people_facts_markdown(people_facts(facts))
        if self.selected is not None:
            self.select(self.selected)

    def poll(self, now: float) -> None:
        """Draws the layout's new positions (throttled)."""
        lv = self.layout.layout.version
        if lv != self._layout_seen and now - self._layout_pushed >= THROTTLE["layout"]:
            self._layout_seen = lv
            self._layout_pushed = now
            self.push_layout()

    def invalidate(self) -> None:
        """The next push redraws the graph's scene nodes from scratch (not only moves them)."""
        with self.lock:
            self.shape = (-1, -1, -1)

    def redraw(self) -> None:
        """Lays out and draws the graph again (after a toggle)."""
        with self.lock:
            facts = list(self.facts)
            self.shape = (-1, -1, -1)
        self._lay_out(facts)
        self.push_layout()

    def _drawn(self, facts: list[GraphFact]) -> list[GraphFact]:
        return drawn_facts(facts, show_prior=bool(self.show_prior.value),
                           show_predicted=bool(self.show_predicted.value))

    def _lay_out(self, facts: list[GraphFact]) -> None:
        """The layout gets the drawn graph only: the focused one opens small and readable."""
        drawn = self._drawn(facts)
        keys, edges = graph_structure(drawn)
        self.layout.set_graph(keys, edges)
        n_people = len(people_facts(facts))
        if self.show_prior.value:
            note = f"Drawn: all {len(drawn)} facts."
        elif n_people:
            note = (f"Drawn: the {n_people} facts people gave and {len(drawn) - n_people} facts touching their nodes "
                    f"(of {len(facts)}); tick *All prior facts* for the rest.")
        else:
            note = "_No facts from people yet: tick *All prior facts* to draw the prior._"
        self.focus_md.content = note

    def push_layout(self) -> None:
        """Draws the graph at the layout's positions (one push at a time)."""
        with self._draw_lock:
            self._push_layout_locked()

    def _push_layout_locked(self) -> None:
        t0 = time.perf_counter()
        keys, pos = self.layout.layout.positions()
        with self.lock:
            facts = self._drawn(list(self.facts))
            selected = self.selected
        if not keys:
            self._clear()
            return
        extent = float(np.max(np.ptp(pos, axis=0))) if len(pos) > 1 else 1.0
        spacing = GRAPH_SIZE / max(extent, 4.0)
        arrays = build_arrays(facts, keys, pos, origin=self.view.graph_origin, spacing=spacing,
                              max_labels=self.view.max_labels, selected=selected, label_spacing=GRAPH_SIZE / 16)
        t1 = time.perf_counter()
        self.draw(arrays)
        t2 = time.perf_counter()
        stats = self.view.stats
        stats.graph_build, stats.graph_send = t1 - t0, t2 - t1
        stats.graph_pushes += 1

    def _clear(self) -> None:
        with self.view.viser_server.atomic():
            for handle in self._handles.values():
                handle.remove()
            self._handles.clear()
            for labels in (self.labels, self.fact_labels):
                for label in labels.values():
                    label.remove()
                labels.clear()
            with self.lock:
                self.arrays = None
                self.shape = (-1, -1, -1)

    def _drop(self, name: str) -> None:
        handle = self._handles.pop(name, None)
        if handle is not None:
            handle.remove()

    def draw(self, g: GraphArrays) -> None:
        """The graph's scene nodes for ``g``: made anew when its shape changed, else moved."""
        scene, h = self.scene, self._handles
        n, m = len(g.keys), len(g.segments)
        shape = (n, m, len(g.new_nodes), len(g.dashed))
        with self.view.viser_server.atomic():
            if shape != self.shape:
                v, f = _icosahedron()
                wxyz = np.tile(np.array([1.0, 0, 0, 0], dtype=np.float32), (n, 1))
                h["nodes"] = scene.add_batched_meshes_simple(
                    "/graph/nodes", v, f, batched_wxyzs=wxyz, batched_positions=g.positions,
                    batched_scales=g.node_scales, batched_colors=g.node_colors, lod="off", cast_shadow=False,
                    receive_shadow=False)
                h["nodes"].on_click(self.on_node_click)
                # no held edge (only doubted answers): one zero-length segment keeps the one handle
                segments = g.segments if m else np.zeros((1, 2, 3), dtype=np.float32) + g.positions[:1, None]
                colors = g.segment_colors if m else np.zeros((1, 2, 3), dtype=np.uint8)
                h["edges"] = scene.add_line_segments("/graph/edges", segments, colors, thickness=1.5,
                                                     thickness_units="screen")
                if len(g.dashed):
                    h["dashed"] = scene.add_line_segments("/graph/doubted", g.dashed, g.dashed_colors, thickness=2.5,
                                                          thickness_units="screen")
                else:
                    self._drop("dashed")
                if len(g.new_nodes):
                    k = len(g.new_nodes)
                    h["halo"] = scene.add_batched_meshes_simple(
                        "/graph/new", v, f, batched_wxyzs=np.tile(np.array([1.0, 0, 0, 0], dtype=np.float32), (k, 1)),
                        batched_positions=g.positions[g.new_nodes], batched_scales=g.node_scales[g.new_nodes] * 1.8,
                        batched_colors=(255, 196, 0), opacity=0.35, lod="off", cast_shadow=False, receive_shadow=False)
                else:
                    self._drop("halo")
                self.shape = shape
            else:
                h["nodes"].batched_positions = g.positions
                h["nodes"].batched_scales = g.node_scales
                h["nodes"].batched_colors = g.node_colors
                if m:
                    h["edges"].points = g.segments
                    h["edges"].colors = g.segment_colors
                if len(g.dashed) and "dashed" in h:
                    h["dashed"].points = g.dashed
                    h["dashed"].colors = g.dashed_colors
                if len(g.new_nodes) and "halo" in h:
                    h["halo"].batched_positions = g.positions[g.new_nodes]
            with self.lock:
                self.arrays = g
            self._push_labels()
            self._push_fact_labels(g)

    def _push_fact_labels(self, g: GraphArrays) -> None:
        """The belief and the person of the facts people gave, at their edges' middles."""
        wanted = {fid: (text, pos) for fid, text, pos in g.fact_labels}
        for fid in list(self.fact_labels):
            if fid not in wanted:
                self.fact_labels.pop(fid).remove()
        for fid, (text, pos) in wanted.items():
            handle = self.fact_labels.get(fid)
            if handle is not None:
                if handle.text != text:
                    handle.text = text
                handle.position = pos
            else:
                self.fact_labels[fid] = self.scene.add_label(
                    f"/graph/facts/{fid}", text, position=pos, font_screen_scale=0.6, anchor="center-center")

    def _push_labels(self) -> None:
        with self.lock:
            g = self.arrays
            selected = self.selected
        if g is None:
            return
        index = {k: i for i, k in enumerate(g.keys)}
        wanted = list(g.label_keys)
        if selected and selected in index and selected not in wanted:
            wanted.append(selected)
        from bt_robot.ontology import default_label

        for key in list(self.labels):
            if key not in wanted:
                self.labels.pop(key).remove()
        for key in wanted:
            i = index[key]
            p = g.positions[i] + np.array([0, 0, g.node_scales[i] + 0.05], dtype=np.float32)
            if key in self.labels:
                self.labels[key].position = p
            else:
                text = default_label(key) + (" ◀" if key == selected else "")
                self.labels[key] = self.scene.add_label(f"/graph/labels/{key}", text, position=p,
                                                        font_screen_scale=0.75, anchor="bottom-center")


class ChatPanel(Panel):
    """The Chat tab: ask the robot, a read-only SPARQL box, and the conversation's history."""

    name = "chat"
    follows = ("chat",)

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.ask_text = gui.add_text("Ask the robot", "", hint="e.g. Where is the mug?")
        ask = gui.add_button("Ask")
        ask.on_click(lambda _e: self.ask())
        self.ask_md = gui.add_markdown("")
        self.sparql_text = gui.add_text("SPARQL (read-only)", "SELECT ?s ?p ?o WHERE { ?s ?p ?o } LIMIT 10",
                                        multiline=True)
        run = gui.add_button("Run query")
        run.on_click(lambda _e: self.sparql())
        self.sparql_md = gui.add_markdown("")
        with gui.add_folder("History", expand_by_default=True):
            self.history_md = gui.add_markdown(T.chat_markdown([]))

    def ask(self) -> None:
        """Asks the robot the question in the box, shows its answer."""
        question = self.ask_text.value.strip()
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
        self.ask_md.content = f"**You**: {T._esc(question)}<br/>**Robot**: {T._esc(answer)}"

    def sparql(self) -> None:
        """Runs the SPARQL box's query through the run's handler, shows the result."""
        query = self.sparql_text.value.strip()
        handler = self.live.sparql_handler
        if handler is None:
            self.sparql_md.content = "_SPARQL: not available in this view._"
            return
        try:
            result = str(handler(query))
        except Exception as exc:  # noqa: BLE001 - any handler (PageQueries answers in text and does not raise): the page shows it and stays up
            result = f"error: {exc}"
        self.sparql_md.content = T.md_escape(result[:8000], block=True)

    def update(self, part: str) -> None:
        """Shows the conversation's history."""
        # a recording's lines all carry the time it was loaded: leave the stamps out
        self.history_md.content = T.chat_markdown(self.live.chat, show_time=self.view.recording is None)


class LearningPanel(Panel):
    """The Learning tab: the sessions' training curves and measures."""

    name = "learning"
    follows = ("learning",)

    def __init__(self, view: ViewServer) -> None:
        super().__init__(view)
        gui = self.gui
        self.md = gui.add_markdown("_No learning session yet._")
        zero = np.zeros(2)
        xs = np.array([0.0, 1.0])
        self.loss_plot = gui.add_uplot(
            (xs, zero), ({"label": "epoch"}, {"label": "loss", "stroke": "#d62728", "width": 2}),
            title="Training loss (epochs of all sessions)", aspect=1.6, visible=False, scales=NUMERIC_X)
        self.valid_plot = gui.add_uplot(
            (xs, zero, zero), ({"label": "epoch"}, {"label": "valid MRR", "stroke": "#1f77b4", "width": 2},
                               {"label": "valid Hits@10", "stroke": "#2ca02c", "width": 2}),
            title="Validation per epoch", aspect=1.6, visible=False, scales=NUMERIC_X)
        self.metric_plot = gui.add_uplot(
            (xs, zero, zero, zero, zero),
            ({"label": "session"}, {"label": "MRR", "stroke": "#1f77b4", "width": 2},
             {"label": "Hits@10", "stroke": "#2ca02c", "width": 2},
             {"label": "THOR_U MRR", "stroke": "#9467bd", "width": 2},
             {"label": "confirmed share", "stroke": "#ff7f0e", "width": 2}),
            title="Per session", aspect=1.6, visible=False, scales=NUMERIC_X)

    def update(self, part: str) -> None:
        """Plots the learning sessions' curves and measures."""
        from bt_robot.viz.learning import learning_series

        sessions = list(self.live.learning)
        if not sessions:
            self.md.content = "_No learning session yet._"
            return
        ls = learning_series(sessions)
        if len(ls.epoch) >= 2:
            self.loss_plot.data = (ls.epoch, ls.loss)
            self.loss_plot.visible = True
            if not np.all(np.isnan(ls.valid_mrr)):
                self.valid_plot.data = (ls.epoch, ls.valid_mrr, ls.valid_hits10)
                self.valid_plot.visible = True
        x = ls.session
        cols: tuple[np.ndarray, ...] = (ls.mrr, ls.hits10, ls.thor_mrr, ls.confirmed_share)
        if len(x) == 1:  # a line needs two points: repeat the only session
            x = np.array([x[0] - 0.5, x[0] + 0.5])
            cols = tuple(np.repeat(c, 2) for c in cols)
        self.metric_plot.data = (x, *cols)
        self.metric_plot.visible = True

        def fmt(v: float, spec: str = ".3f") -> str:
            return "–" if np.isnan(v) else format(v, spec)

        self.md.content = (
            f"{len(ls.session)} sessions · last: MRR {fmt(ls.mrr[-1])}, Hits@10 {fmt(ls.hits10[-1])}, "
            f"THOR_U MRR {fmt(ls.thor_mrr[-1])}, confirmed share {fmt(ls.confirmed_share[-1], '.2f')}"
        )
