"""The state the robot publishes while it runs, read by the live view and the logs.

One :class:`LiveState` per run: the tick thread *writes* (cheap: it stores references under a
lock and bumps a version counter), readers (the viser page, a recorder) *poll* the versions and
copy what changed. Nothing here imports the simulator, torch or viser.

The web human goes the other way: the page calls :meth:`LiveState.submit_answer`, and the
``WebHuman`` in :mod:`bt_robot.hri` takes it with :meth:`LiveState.take_answer` from the tick
thread. The chat box calls the handlers the run registers (``ask_handler``: the reasoner;
``sparql_handler``: a read-only SPARQL query), on the page's thread.

What the run publishes is built here too: :func:`scene_boxes` (the apartment as boxes, from a
scene spec) and :func:`graph_facts` (the knowledge-graph panel's facts, from the KB's fact rows
and beliefs).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:  # pragma: no cover
    from bt_robot.world.scene import SceneSpec


@dataclass(frozen=True)
class TreeNode:
    """One behaviour in the tree: ``status`` is py_trees' INVALID / RUNNING / SUCCESS / FAILURE."""

    id: str
    name: str
    kind: str  # "Sequence", "Selector", "Parallel", a decorator or behaviour class name
    status: str
    parent: str | None
    depth: int


@dataclass(frozen=True)
class TreeSnapshot:
    """The tree at one tick: its nodes in pre-order, the tip's name, the blackboard's values."""

    tick: int
    tick_hz: float
    tip: str | None
    nodes: tuple[TreeNode, ...]
    blackboard: dict[str, str]
    tick_ms: float = 0.0  # cost of the last tick itself


@dataclass(frozen=True)
class RobotState:
    """The robot at one tick: pose, battery, simulated time, session, activity and head camera."""

    x: float
    y: float
    yaw: float
    battery: float  # 0..1
    charging: bool
    sim_time: str  # ISO 8601, tz-aware
    night: bool
    session: int
    activity: str  # "exploring", "asking", "training", "docking", "answering", "idle"
    camera_height: float = 1.1
    camera_pitch: float = 0.35  # radians, positive looks down
    camera_fov: float = 1.0  # vertical field of view, radians
    camera_aspect: float = 4 / 3


@dataclass(frozen=True)
class SceneBox:
    """A box of the apartment for drawing: walls, furniture (locations), objects, the dock."""

    name: str
    kind: str  # "wall" | "floor" | "location" | "object" | "dock"
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    color: tuple[int, int, int]
    room: str | None = None
    cls: str | None = None
    yaw: float = 0.0  # about z, radians


FACT_STATUSES = ("held", "doubted", "retracted")
PEOPLE_SOURCES = ("human-confirmed", "human-corrected")


@dataclass(frozen=True)
class GraphFact:
    """A class-level fact for the knowledge-graph panel.

    ``belief``: the robot's belief in [0, 1] that the fact is true (None for prior facts and
    wherever the robot keeps none). ``person``: who told it (None when nobody did).
    ``status``: "held" (the robot holds it true), "doubted" (an answer it does not yet believe:
    drawn dashed, never as a held fact) or "retracted" (held once, given up: not drawn)."""

    head: str
    relation: str
    tail: str
    source: str  # "prior" | "human-confirmed" | "human-corrected" | "predicted"
    session: int
    new: bool = False  # learnt since the last training session
    belief: float | None = None
    person: str | None = None
    status: str = "held"  # one of FACT_STATUSES

    @property
    def from_people(self) -> bool:
        """A fact a person gave (confirmed or corrected), or an answer the robot doubts."""
        return self.source in PEOPLE_SOURCES or self.status == "doubted"


@dataclass(frozen=True)
class PendingQuestion:
    """A question waiting for the web human's answer."""

    id: str
    text: str
    kind: str  # "yes_no" | "open" | "check_back"
    asked_at: float = field(default_factory=time.time)


@dataclass(frozen=True)
class ChatLine:
    """One line of the conversation shown in the chat history."""

    speaker: str  # "robot" | "human" | "system"
    text: str
    time: float = field(default_factory=time.time)


class BeliefSource(Protocol):
    """What :func:`graph_facts` reads of a knowledge base (:class:`bt_robot.kb.KnowledgeBase`)."""

    @property
    def current_session(self) -> int:
        """The session the KB is in."""
        ...

    def beliefs(self) -> list[Any]:
        """The belief graph's rows (bt_robot.kb.BeliefRow: triple, belief, people, status)."""
        ...


def graph_facts(kb: BeliefSource, rows: list[tuple[str, str, str, str, int]]) -> list[GraphFact]:
    """The live graph's facts: the held ones (``rows``: the KB's fact rows of the prior and of
    people), each person-given one with its belief and who told it, and the answers the robot
    doubts (drawn as such), from the KB's belief graph."""
    beliefs = {b.triple: b for b in kb.beliefs()}
    out = []
    for h, r, t, src, s in rows:
        b = beliefs.get((h, r, t)) if src != "prior" else None  # the prior keeps no belief
        out.append(GraphFact(h, r, t, src, s, belief=b.belief if b is not None else None,
                             person=", ".join(b.people) if b is not None and b.people else None))
    held = {(h, r, t) for h, r, t, _, _ in rows}
    for (h, r, t), b in beliefs.items():
        if b.status == "doubted" and (h, r, t) not in held:
            out.append(GraphFact(h, r, t, "human-confirmed", kb.current_session, belief=b.belief,
                                 person=", ".join(b.people) or None, status="doubted"))
    return out


def _rgb(c: tuple[float, ...]) -> tuple[int, int, int]:
    """A scene colour (0..1 floats, or 0..255) as 0..255 integers."""
    r, g, b = (int(round(255 * float(v))) if float(v) <= 1.0 else int(v) for v in c[:3])
    return r, g, b


def _size(half: tuple[float, float, float]) -> tuple[float, float, float]:
    return 2 * half[0], 2 * half[1], 2 * half[2]


def scene_boxes(spec: SceneSpec, present: set[str] | None = None) -> list[SceneBox]:
    """The apartment as boxes for drawing (walls, floors, furniture, objects, the dock); with
    ``present``, only those objects (the others have not arrived yet)."""
    from bt_robot.world.layout import location_boxes, object_boxes, wall_boxes

    out = []
    for room in spec.rooms:
        x0, y0, x1, y1 = room.rect
        out.append(SceneBox(room.name, "floor", ((x0 + x1) / 2, (y0 + y1) / 2, -0.005), (x1 - x0, y1 - y0, 0.01),
                            _rgb(room.color), room.name, room.cls))
    for b in wall_boxes(spec):
        out.append(SceneBox(b.name, "wall", b.center, _size(b.half), _rgb(b.color), None, None, b.yaw))
    for loc in spec.locations:
        for b in location_boxes(loc):
            out.append(SceneBox(b.name, "location", b.center, _size(b.half), _rgb(b.color), loc.room, loc.cls, b.yaw))
    classes = {o.name: o.cls for o in spec.objects}
    for b in object_boxes(spec):
        if present is not None and b.name not in present:
            continue
        out.append(SceneBox(b.name, "object", b.center, _size(b.half), _rgb(b.color), None, classes.get(b.name), b.yaw))
    x, y, yaw = spec.dock.pose
    out.append(SceneBox("dock", "dock", (x, y, 0.05), (0.5, 0.5, 0.1), (40, 160, 60), spec.dock.room, None, yaw))
    return out


PARTS = ("tree", "robot", "frame", "scene", "graph", "chat", "question", "learning")


class LiveState:
    """Thread-safe hub between the running robot and its readers."""

    def __init__(self, chat_history: int = 500) -> None:
        self._lock = threading.Lock()
        self._versions = {p: 0 for p in PARTS}
        self._tree: TreeSnapshot | None = None
        self._robot: RobotState | None = None
        self._frame: Any = None  # HxWx3 uint8 numpy array
        self._detections: tuple[dict, ...] = ()
        self._scene: tuple[SceneBox, ...] = ()
        self._facts: dict[tuple[str, str, str], GraphFact] = {}
        self._chat: deque[ChatLine] = deque(maxlen=chat_history)
        self._question: PendingQuestion | None = None
        self._learning: tuple[dict, ...] = ()
        self._answers: dict[str, str] = {}
        self._changed = threading.Condition(self._lock)
        self.ask_handler: Callable[[str], str] | None = None
        self.sparql_handler: Callable[[str], str] | None = None
        self.predict_handler: Callable[[str], list[tuple[str, str, float, bool]]] | None = None

    # ---- writers (the robot) -----------------------------------------------------------------
    def _bump(self, part: str) -> None:
        self._versions[part] += 1
        self._changed.notify_all()

    def publish_tree(self, snapshot: TreeSnapshot) -> None:
        """The tree's latest snapshot."""
        with self._lock:
            self._tree = snapshot
            self._bump("tree")

    def publish_robot(self, state: RobotState) -> None:
        """The robot's latest state."""
        with self._lock:
            self._robot = state
            self._bump("robot")

    def publish_frame(self, rgb: Any, detections: list[dict] | tuple[dict, ...] = ()) -> None:
        """``detections``: dicts with ``label``, ``instance``, ``bbox`` (x, y, w, h), ``confidence``."""
        with self._lock:
            self._frame = rgb
            self._detections = tuple(detections)
            self._bump("frame")

    def publish_scene(self, boxes: list[SceneBox] | tuple[SceneBox, ...]) -> None:
        """The apartment's boxes (again after objects arrived)."""
        with self._lock:
            self._scene = tuple(boxes)
            self._bump("scene")

    def set_facts(self, facts: list[GraphFact]) -> None:
        """Replaces the whole graph (after loading a KB or after a training session)."""
        with self._lock:
            self._facts = {(f.head, f.relation, f.tail): f for f in facts}
            self._bump("graph")

    def add_facts(self, facts: list[GraphFact]) -> None:
        """Adds or replaces facts of the graph (keyed by head, relation, tail)."""
        with self._lock:
            for f in facts:
                self._facts[(f.head, f.relation, f.tail)] = f
            self._bump("graph")

    def mark_session_done(self) -> None:
        """Facts learnt so far are no longer 'new'."""
        with self._lock:
            self._facts = {k: replace(f, new=False) if f.new else f for k, f in self._facts.items()}
            self._bump("graph")

    def say(self, speaker: str, text: str) -> None:
        """A line of the conversation."""
        with self._lock:
            self._chat.append(ChatLine(speaker, text))
            self._bump("chat")

    def set_question(self, question: PendingQuestion | None) -> None:
        """The question the page shows (None: none pending)."""
        with self._lock:
            self._question = question
            self._bump("question")

    def publish_learning(self, sessions: list[dict]) -> None:
        """One dict a session: ``session``, ``loss`` (list per epoch), ``valid_mrr``,
        ``valid_hits10`` (lists), ``mrr``, ``hits10``, ``confirmed_share``, ``questions``."""
        with self._lock:
            self._learning = tuple(sessions)
            self._bump("learning")

    # ---- the web human -------------------------------------------------------------------------
    def submit_answer(self, question_id: str, text: str) -> bool:
        """Called by the page. False when that question is no longer pending."""
        with self._lock:
            if self._question is None or self._question.id != question_id:
                return False
            self._answers[question_id] = text
            self._bump("question")
            return True

    def take_answer(self, question_id: str) -> str | None:
        """Called by the tick thread; never blocks."""
        with self._lock:
            return self._answers.pop(question_id, None)

    # ---- readers ---------------------------------------------------------------------------------
    def versions(self) -> dict[str, int]:
        """Each part's version (it moves at every write of the part)."""
        with self._lock:
            return dict(self._versions)

    def wait_for_change(self, since: dict[str, int], timeout: float) -> dict[str, int]:
        """Blocks a *reader* thread until some part's version moved past ``since`` (or timeout)."""
        with self._changed:
            self._changed.wait_for(lambda: any(self._versions[p] != since.get(p, -1) for p in PARTS), timeout)
            return dict(self._versions)

    @property
    def tree(self) -> TreeSnapshot | None:
        """The latest tree snapshot (None before the first tick)."""
        with self._lock:
            return self._tree

    @property
    def robot(self) -> RobotState | None:
        """The robot's latest state (None before the first tick)."""
        with self._lock:
            return self._robot

    @property
    def frame(self) -> tuple[Any, tuple[dict, ...]]:
        """The latest camera image and its detections."""
        with self._lock:
            return self._frame, self._detections

    @property
    def scene(self) -> tuple[SceneBox, ...]:
        """The apartment's boxes."""
        with self._lock:
            return self._scene

    @property
    def facts(self) -> list[GraphFact]:
        """The graph's facts."""
        with self._lock:
            return list(self._facts.values())

    @property
    def chat(self) -> list[ChatLine]:
        """The conversation, oldest first."""
        with self._lock:
            return list(self._chat)

    @property
    def question(self) -> PendingQuestion | None:
        """The pending question."""
        with self._lock:
            return self._question

    @property
    def learning(self) -> tuple[dict, ...]:
        """The learning sessions' records."""
        with self._lock:
            return self._learning
