"""A scripted robot that publishes into a :class:`LiveState`, for the view without a simulator.

It drives a loop through a three-room apartment, "sees" boxes in a synthetic camera image,
ticks a small tree whose branches take turns, asks yes/no questions and takes the page's
answers (a "yes" confirms the guess, a "no" or a text corrects it), and runs a learning
session every few answers. ``bt-robot view --demo`` serves it; the tests and the benchmark
use it as the robot.
"""

from __future__ import annotations

import math
import threading
import time
from collections import Counter
from pathlib import Path

import numpy as np

from bt_robot.live import GraphFact, LiveState, PendingQuestion, RobotState, SceneBox, TreeNode, TreeSnapshot
from bt_robot.paths import THOR_U_DIR

ROOMS = {  # name: (x0, y0, x1, y1)
    "kitchen": (0.0, 0.0, 4.0, 4.0),
    "living_room": (4.0, 0.0, 9.0, 4.0),
    "bedroom": (4.0, 4.0, 9.0, 8.0),
}
FURNITURE = [  # name, class, room, centre xy, size xyz, colour
    ("countertop_1", "countertop", "kitchen", (0.5, 2.0), (0.8, 3.0, 0.9), (150, 120, 90)),
    ("fridge_1", "fridge", "kitchen", (3.4, 0.5), (0.8, 0.8, 1.8), (220, 220, 225)),
    ("sofa_1", "sofa", "living_room", (6.5, 0.6), (2.2, 0.9, 0.8), (90, 110, 160)),
    ("coffeetable_1", "coffeetable", "living_room", (6.5, 2.0), (1.0, 0.6, 0.45), (120, 80, 50)),
    ("bed_1", "bed", "bedroom", (7.8, 6.5), (2.0, 1.6, 0.6), (200, 190, 230)),
    ("dresser_1", "dresser", "bedroom", (4.6, 7.4), (1.0, 0.5, 1.0), (130, 90, 60)),
]
OBJECTS = [  # name, class, centre xyz, colour
    ("mug_1", "mug", (0.5, 1.5, 0.97), (230, 230, 240)),
    ("apple_1", "apple", (0.5, 2.6, 0.95), (200, 30, 30)),
    ("remotecontrol_1", "remotecontrol", (6.4, 2.0, 0.5), (30, 30, 30)),
    ("book_1", "book", (4.6, 7.4, 1.05), (40, 120, 200)),
    ("pillow_1", "pillow", (7.8, 7.0, 0.7), (250, 250, 200)),
]
WAYPOINTS = [(2.0, 2.0), (3.8, 1.5), (6.5, 3.0), (6.5, 5.5), (5.5, 6.5), (6.5, 3.0), (3.8, 1.5)]
QUESTIONS = [
    ("mug.o", "ObjInRoom", "kitchen.r", "Is the mug usually in the kitchen?"),
    ("remotecontrol.o", "ObjOnLoc", "coffeetable.l", "Is the remote control usually on the coffee table?"),
    ("book.o", "ObjOnLoc", "dresser.l", "Is the book usually on the dresser?"),
    ("apple.o", "ObjInLoc", "fridge.l", "Is the apple usually in the fridge?"),
    ("pillow.o", "ObjOnLoc", "bed.l", "Is the pillow usually on the bed?"),
]


def demo_scene() -> list[SceneBox]:
    """A small apartment as boxes, for the view without a simulator."""
    boxes: list[SceneBox] = []
    for room, (x0, y0, x1, y1) in ROOMS.items():
        shade = {"kitchen": (235, 225, 205), "living_room": (215, 225, 235), "bedroom": (225, 235, 215)}[room]
        boxes.append(SceneBox(f"floor_{room}", "floor", ((x0 + x1) / 2, (y0 + y1) / 2, -0.01), (x1 - x0, y1 - y0, 0.02), shade, room))
    walls = [((4.5, 0.0), (9.0, 0.1)), ((0.0, 2.0), (0.1, 4.0)), ((2.0, 4.0), (4.0, 0.1)), ((9.0, 4.0), (0.1, 8.0)),
             ((6.5, 8.0), (5.0, 0.1)), ((4.0, 6.0), (0.1, 4.0)), ((4.0, 0.6), (0.1, 1.2)), ((7.6, 4.0), (2.8, 0.1))]
    for i, ((cx, cy), (sx, sy)) in enumerate(walls):
        boxes.append(SceneBox(f"wall_{i}", "wall", (cx, cy, 0.6), (sx, sy, 1.2), (190, 190, 195)))
    for name, cls, room, (cx, cy), size, color in FURNITURE:
        boxes.append(SceneBox(name, "location", (cx, cy, size[2] / 2), size, color, room, cls))
    for name, cls, center, color in OBJECTS:
        boxes.append(SceneBox(name, "object", center, (0.12, 0.12, 0.12), color, None, cls))
    boxes.append(SceneBox("dock", "dock", (2.0, 3.6, 0.05), (0.5, 0.3, 0.1), (255, 140, 0), "kitchen"))
    return boxes


def demo_tree_nodes() -> list[tuple[str, str, str, str | None, int]]:
    """The robot's tree as (id, name, kind, parent, depth) rows, for scripted snapshots."""
    return [
        ("root", "Life", "Selector", None, 0),
        ("battery", "Battery low?", "Sequence", "root", 1),
        ("dock", "Go to dock", "GoToDock", "battery", 2),
        ("ask", "Ask the human", "Sequence", "root", 1),
        ("pick", "Pick a guess", "PickQuestion", "ask", 2),
        ("wait", "Wait for answer", "WaitAnswer", "ask", 2),
        ("learn", "Learning session", "Sequence", "root", 1),
        ("train", "Train embedding", "TrainSession", "learn", 2),
        ("explore", "Explore", "Sequence", "root", 1),
        ("goto", "Go to waypoint", "GoTo", "explore", 2),
        ("detect", "Detect objects", "Detect", "explore", 2),
    ]


def thor_facts(limit: int | None = None, path: Path | None = None) -> list[GraphFact]:
    """THOR_U's training triples as prior facts (at most ``limit``)."""
    path = path or THOR_U_DIR / "all.tsv"
    from bt_robot.tsv import read_tsv

    triples = [t for _, t in read_tsv(path)]
    return [GraphFact(h, r, t, "prior", 0) for h, r, t in triples[:limit]]


def synthetic_graph(n_entities: int = 300, n_facts: int = 2000, seed: int = 0) -> list[GraphFact]:
    """A random household-like graph: kinds by suffix, the 15 relations, mixed sources."""
    from bt_robot.viz.colors import RELATION_ORDER

    rng = np.random.default_rng(seed)
    suffixes = rng.choice(list("olrmsa"), size=n_entities, p=[0.45, 0.15, 0.05, 0.1, 0.15, 0.1])
    keys = [f"e{i}.{s}" for i, s in enumerate(suffixes)]
    sources = ["prior", "human-confirmed", "human-corrected", "predicted"]
    seen: set[tuple[str, str, str]] = set()
    facts: list[GraphFact] = []
    while len(facts) < n_facts:
        h, t = rng.integers(0, n_entities, size=2)
        if h == t:
            continue
        r = RELATION_ORDER[int(rng.integers(0, len(RELATION_ORDER)))]
        k = (keys[h], r, keys[t])
        if k in seen:
            continue
        seen.add(k)
        src = sources[int(rng.choice(4, p=[0.7, 0.15, 0.05, 0.1]))]
        facts.append(GraphFact(k[0], r, k[2], src, int(rng.integers(0, 5)), bool(rng.random() < 0.05)))
    return facts


def _frame(robot: RobotState, t: float, w: int = 320, h: int = 240) -> tuple[np.ndarray, list[dict]]:
    yy, xx = np.mgrid[0:h, 0:w]
    img = np.zeros((h, w, 3), dtype=np.uint8)
    img[..., 0] = 120 + (40 * yy / h).astype(np.uint8)
    img[..., 1] = 130 + (30 * xx / w).astype(np.uint8)
    img[..., 2] = 150
    img[h * 2 // 3 :] = (170, 150, 120)  # floor
    dets = []
    for i, (name, cls, center, color) in enumerate(OBJECTS):
        bearing = math.atan2(center[1] - robot.y, center[0] - robot.x) - robot.yaw
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        dist = math.hypot(center[0] - robot.x, center[1] - robot.y)
        if abs(bearing) > 0.6 or dist > 5.0:
            continue
        size = int(max(12, 60 / max(dist, 0.5)))
        cx = int(w / 2 - bearing / 0.6 * w / 2)
        cy = int(h * 0.6)
        x0, y0 = max(0, cx - size // 2), max(0, cy - size // 2)
        img[y0 : y0 + size, x0 : x0 + size] = color
        dets.append({"label": cls, "instance": name, "bbox": (x0, y0, size, size), "confidence": round(0.6 + 0.3 * math.cos(t + i) ** 2, 2)})
    return img, dets


class ScriptedRun:
    """Publishes a scripted robot's life into ``live`` from its own thread (``start``/``stop``),
    or one tick at a time with :meth:`step` (tests)."""

    def __init__(self, live: LiveState, tick_hz: float = 10.0, question_every: int = 20,
                 answers_per_session: int = 3, facts: list[GraphFact] | None = None,
                 frame_every: int = 2) -> None:
        self.live = live
        self.tick_hz = tick_hz
        self.question_every = question_every
        self.answers_per_session = answers_per_session
        self.frame_every = frame_every
        self.tick = 0
        self.session = 1
        self._x, self._y, self._yaw = WAYPOINTS[0][0], WAYPOINTS[0][1], 0.0
        self._wp = 1
        self._q_index = 0
        self._question: PendingQuestion | None = None
        self._answers_in_session = 0
        self._sessions: list[dict] = []
        self._confirmed = 0
        self._asked = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        live.publish_scene(demo_scene())
        live.set_facts(facts if facts is not None else thor_facts())
        live.ask_handler = self._ask
        live.predict_handler = self._predict
        live.say("system", "Scripted run: the robot is simulated by bt_robot.viz.demo.")

    # ---- handlers (the page's thread) ----------------------------------------------------------
    def _ask(self, text: str) -> str:
        words = [w.strip("?.!,").lower() for w in text.split()]
        facts = self.live.facts
        for w in words:
            hits = [f for f in facts if f.head.split(".")[0] == w]
            if hits:
                return "; ".join(f"{w} {f.relation} {f.tail.split('.')[0]}" for f in hits[:5])
        return "I don't know anything about that yet."

    def _predict(self, key: str) -> list[tuple[str, str, float, bool]]:
        facts = self.live.facts
        known = {(f.relation, f.tail) for f in facts if f.head == key}
        kind = key.rpartition(".")[2]
        counts: Counter[tuple[str, str]] = Counter(
            (f.relation, f.tail) for f in facts if f.head.rpartition(".")[2] == kind
        )
        total = max(1, sum(counts.values()))
        return [(r, t, c / total * 10, (r, t) in known) for (r, t), c in counts.most_common(10)]

    # ---- the tick ------------------------------------------------------------------------------
    def _tree(self, activity: str, tick_ms: float) -> TreeSnapshot:
        branch = {"asking": "ask", "training": "learn", "exploring": "explore", "docking": "battery"}[activity]
        tip = {"ask": "wait", "learn": "train", "explore": "goto" if self.tick % 4 else "detect", "battery": "dock"}[branch]
        order = ["battery", "ask", "learn", "explore"]
        nodes = []
        for nid, name, kind, parent, depth in demo_tree_nodes():
            status = "INVALID"
            top = nid if depth == 1 else parent
            if nid == "root" or nid == branch or nid == tip:
                status = "RUNNING"
            elif depth == 1 and order.index(nid) < order.index(branch):
                status = "FAILURE"
            elif top == branch and depth == 2 and nid != tip:
                status = "SUCCESS" if [n[0] for n in demo_tree_nodes()].index(nid) < [n[0] for n in demo_tree_nodes()].index(tip) else "INVALID"
            nodes.append(TreeNode(nid, name, kind, status, parent, depth))
        bb = {
            "session": str(self.session), "waypoint": str(WAYPOINTS[self._wp]),
            "question": self._question.text if self._question else "-", "asked": str(self._asked),
            "confirmed": str(self._confirmed),
        }
        return TreeSnapshot(self.tick, self.tick_hz, tip, tuple(nodes), bb, tick_ms)

    def step(self) -> None:
        """One scripted tick: the robot moves, the tree and the camera are published, now and then a question or a fact."""
        t0 = time.perf_counter()
        self.tick += 1
        live = self.live
        activity = "exploring"
        # drive towards the next waypoint
        tx, ty = WAYPOINTS[self._wp]
        dx, dy = tx - self._x, ty - self._y
        dist = math.hypot(dx, dy)
        if dist < 0.1:
            self._wp = (self._wp + 1) % len(WAYPOINTS)
        else:
            self._yaw = math.atan2(dy, dx)
            v = min(dist, 0.6 / self.tick_hz)
            self._x += v * dx / dist
            self._y += v * dy / dist
        # questions
        if self._question is not None:
            activity = "asking"
            answer = live.take_answer(self._question.id)
            if answer is not None:
                self._on_answer(answer)
        elif self.tick % self.question_every == 0:
            h, r, t, text = QUESTIONS[self._q_index % len(QUESTIONS)]
            self._q_index += 1
            self._asked += 1
            self._question = PendingQuestion(f"q{self._q_index}", text, "yes_no")
            live.set_question(self._question)
            live.say("robot", text)
            live.add_facts([GraphFact(h, r, t, "predicted", self.session)])
        if self._answers_in_session >= self.answers_per_session and self._question is None:
            activity = "training"
            self._train()
        robot = RobotState(self._x, self._y, self._yaw, 0.9 - 0.001 * (self.tick % 500), False,
                           time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime()), False, self.session, activity)
        live.publish_robot(robot)
        if self.tick % self.frame_every == 0:
            live.publish_frame(*_frame(robot, self.tick / self.tick_hz))
        live.publish_tree(self._tree(activity, (time.perf_counter() - t0) * 1000))

    def _on_answer(self, answer: str) -> None:
        q = self._question
        assert q is not None
        h, r, t, _ = QUESTIONS[(self._q_index - 1) % len(QUESTIONS)]
        live = self.live
        live.say("human", answer)
        a = answer.strip().lower()
        if a in ("yes", "y"):
            live.add_facts([GraphFact(h, r, t, "human-confirmed", self.session, True)])
            live.say("robot", f"OK: {h.split('.')[0]} {r} {t.split('.')[0]}.")
            self._confirmed += 1
        elif a in ("no", "n", "i don't know", "dont know", "don't know"):
            live.say("robot", "Thank you, I will ask someone else." if a != "no" else "OK, it is not.")
            live.set_facts([f for f in live.facts if (f.head, f.relation, f.tail) != (h, r, t) or f.source != "predicted"])
        else:
            tail = a.replace(" ", "") + "." + t.rpartition(".")[2]
            live.set_facts([f for f in live.facts if (f.head, f.relation, f.tail) != (h, r, t)])
            live.add_facts([GraphFact(h, r, tail, "human-corrected", self.session, True)])
            live.say("robot", f"OK: {h.split('.')[0]} {r} {tail.split('.')[0]}.")
        self._question = None
        live.set_question(None)
        self._answers_in_session += 1

    def _train(self) -> None:
        n = len(self._sessions)
        epochs = 8
        rng = np.random.default_rng(n)
        loss = [float(1.0 / (1 + 0.4 * e + 0.3 * n) + 0.02 * rng.random()) for e in range(epochs)]
        mrr = [float(0.2 + 0.05 * n + 0.01 * e) for e in range(epochs)]
        hits = [min(1.0, m * 1.8) for m in mrr]
        self._sessions.append({
            "session": self.session, "loss": loss, "valid_mrr": mrr, "valid_hits10": hits, "mrr": mrr[-1],
            "hits10": hits[-1], "confirmed_share": self._confirmed / max(1, self._asked), "questions": self._asked,
        })
        self.live.publish_learning(list(self._sessions))
        self.live.mark_session_done()
        self.live.say("system", f"Learning session {self.session} done: MRR {mrr[-1]:.3f}.")
        self.session += 1
        self._answers_in_session = 0

    # ---- thread --------------------------------------------------------------------------------
    def _loop(self) -> None:
        period = 1.0 / self.tick_hz
        next_t = time.perf_counter()
        while not self._stop.is_set():
            self.step()
            next_t += period
            self._stop.wait(max(0.0, next_t - time.perf_counter()))

    def start(self) -> "ScriptedRun":
        """Steps in a thread until :meth:`stop`; returns itself."""
        self._thread = threading.Thread(target=self._loop, name="scripted-robot", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stops the stepping thread."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)


def record_demo_run(run_dir: str | Path, steps: int = 200, answer: str = "yes") -> Path:
    """Runs the scripted robot for ``steps`` ticks, answering every question with ``answer``,
    and writes a run directory (the layout ``bt-robot view RUN_DIR`` reads)."""
    from bt_robot.viz.run_dir import write_run

    live = LiveState()
    robot = ScriptedRun(live, question_every=5, answers_per_session=2)
    trees, path, qa = [], [], []
    for _ in range(steps):
        q = live.question
        robot.step()
        if q is not None and live.submit_answer(q.id, answer):
            h, r, t, text = QUESTIONS[(robot._q_index - 1) % len(QUESTIONS)]
            qa.append({"time": time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime()), "session": robot.session,
                       "question_id": q.id, "kind": q.kind, "question": q.text, "answer": answer,
                       "outcome": "confirmed" if answer == "yes" else "corrected", "fact": [h, r, t],
                       "statement": None})
        if live.tree is not None:
            trees.append(live.tree)
        if live.robot is not None:
            path.append(live.robot)
    return write_run(run_dir, live, trees, path, qa)
