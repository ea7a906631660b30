"""What the behaviours share: the robot's services, and the blackboard's keys.

Behaviours get a :class:`RobotContext` in their constructor (py_trees style dependency
injection) for side effects (drive, look, ask, store, train) and pass data to each other
through the blackboard, each registering the keys it reads and writes with access rights.
"""

from __future__ import annotations

import queue
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Generic, TypeVar

from bt_robot.config import RunConfig
from bt_robot.ontology import Ontology
from bt_robot.tree import conditions, rules
from bt_robot.tree.dialogue import DialogueMemory
from bt_robot.tree.worth import PassedOver
from bt_robot.vocabulary import QuestionKind

if TYPE_CHECKING:
    from bt_robot.tree.believing import Beliefs
    from bt_robot.tree.services import TreeHuman, TreeKB, TreeLearner, TreeLive, TreeSessions, TreeTrainer
    from bt_robot.tree.worth import Ask
    from bt_robot.tree.worth_prior import WorthPrior
    from bt_robot.world.api import World

# Blackboard keys (relative to the tree's namespace).
DETECTIONS = "detections"  # list[Detection] still to handle from the last look
DETECTION = "detection"  # the Detection being handled
GUESS = "guess"  # Guess of phase A, or None when there is nothing to ask
QUESTION = "question"  # the Question asked in phase B / C
OUTCOME = "outcome"  # outcome of the last interaction: confirmed / corrected / rejected / unknown / timeout
NEW_FACTS = "new_facts"  # human-given facts stored since the last training session
SESSION = "session"  # the learning session being collected (1, 2, ...)
SESSIONS_DONE = "sessions_done"  # training sessions completed by the robot
PLACE = "place"  # where the robot is going or went last
ACTIVITY = "activity"  # exploring / asking / training / docking / answering / sleeping
USER_QUESTION = "user_question"  # (text, reply callback or None): a person's question being answered
LAST_ANSWER = "last_answer"  # the robot's last answer to a person
TRAINED_THIS_NIGHT = "trained_this_night"  # night condition: one session a night
CONVERSATION = "conversation"  # the Conversation under way (bt_robot.tree.interaction), None between them
KEYS = (
    DETECTIONS, DETECTION, GUESS, QUESTION, OUTCOME, NEW_FACTS, SESSION, SESSIONS_DONE,
    PLACE, ACTIVITY, USER_QUESTION, LAST_ANSWER, TRAINED_THIS_NIGHT, CONVERSATION,
)


GUESS_SOURCES = ("embedding", "experience", "untrained", "verify")
"""Where a :class:`Guess` comes from (a session's ``guess_sources`` counts each one's verdicts)."""


@dataclass(frozen=True)
class Guess:
    """Phase A's result: a fact to ask about, and where the guess came from."""

    head: str  # class key, e.g. "mug.o"
    relation: str
    tail: str
    score: float  # embedding: its share of the model's belief over the range; experience: detection confidence
    source: str  # one of GUESS_SOURCES ("verify": a doubted answer asked again)
    detection_id: str | None
    instance: str | None
    # simulated person only (a measurement, never used to choose): whether the person knew a tail
    # of (head, relation) the robot did not, i.e. whether the question had something to find
    findable: bool | None = None
    # how the gain rule would ask (bt_robot.tree.worth): the guess first, or the open question at
    # once ("Where is the mug?", the guess kept for the log only); None: the guess first, always
    ask: Ask | None = None

    @property
    def form(self) -> QuestionKind:
        """The kind of the first question: YES_NO (the guess) or OPEN."""
        return self.ask.form if self.ask is not None else QuestionKind.YES_NO


T = TypeVar("T")


class _Remembered(Generic[T]):
    """A field of the context's :class:`DialogueMemory`, read and set by the same name on the
    context (``ctx.rejected`` is ``ctx.memory.rejected``)."""

    def __init__(self, doc: str) -> None:
        self.__doc__ = doc
        self.name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: RobotContext, objtype: type | None = None) -> T:
        return getattr(obj.memory, self.name)

    def __set__(self, obj: RobotContext, value: T) -> None:
        setattr(obj.memory, self.name, value)


@dataclass
class RobotContext:
    """The services behaviours act through. ``world`` follows the protocol of
    :mod:`bt_robot.world`; ``human``, ``kb``, ``learner``, ``trainer``, ``sessions`` and ``live``
    those of :mod:`bt_robot.tree.services`; tests pass fakes."""

    config: RunConfig
    ontology: Ontology
    world: World
    kb: TreeKB
    learner: TreeLearner
    human: TreeHuman
    trainer: TreeTrainer  # bt_robot.tree.training.TrainingWorker
    reasoner: Callable[[str], str] | None = None  # a person's question -> the robot's answer
    live: TreeLive | None = None  # bt_robot.live.LiveState: the live view, when there is one
    log: Callable[[str], None] = print
    namespace: str = "/robot"
    rng: random.Random = field(default_factory=lambda: random.Random(0))
    user_questions: "queue.Queue[tuple[str, Callable[[str], None] | None]]" = field(default_factory=queue.Queue)
    sessions: TreeSessions | None = None  # bt_robot.sessions.SessionManager: prepares and finishes training jobs
    wall_clock_human: bool = False  # terminal / web humans wait in wall-clock seconds
    counters: dict[str, int] = field(default_factory=dict)
    transcript: list[str] = field(default_factory=list)  # the current dialogue, for its one log line
    last_stored: tuple[str, str, str] | None = None  # the fact said back last: a person may correct it
    # the gain rule: (look, worth) of the questions it found not worth asking (bt_robot.tree.worth.worth_asking)
    passed_over: PassedOver = field(default_factory=PassedOver)
    beliefs: Beliefs | None = None  # what the robot believes of each answer (None: every answer is a fact, tests' default)
    memory: DialogueMemory = field(default_factory=DialogueMemory)  # what the dialogue remembers
    # what questions bought in other homes, read before the run's own tallies (None: their own alone)
    worth_prior: "WorthPrior | None" = None

    def __post_init__(self) -> None:
        if self.memory.members == 1:  # a household: who else can be asked after an "I don't know"
            self.memory.members = len(getattr(self.human, "members", [None]))

    # what the dialogue remembers, by the names the phases and the relation rules read
    rejected = _Remembered[set[tuple[str, str, str]]]("Guesses a person said no to.")
    undecided = _Remembered[set[tuple[str, str, str]]]("Guesses a person answered \"I don't know\" to.")
    asked = _Remembered[dict[tuple[str, str], int]]("(class, relation) -> times asked.")
    unanswerable = _Remembered[set[tuple[str, str]]]("(class, relation) nobody could answer: not asked again.")
    complete = _Remembered[set[tuple[str, str]]]("(class, relation) a person answered with a tail already known.")
    dont_know = _Remembered[dict[tuple[str, str], set[str]]]("(class, relation) -> who did not know.")

    def human_now(self) -> float:
        """The clock a human's delays and timeouts run on."""
        if self.wall_clock_human:
            import time

            return time.monotonic()
        return self.world.clock.elapsed

    def say(self, text: str) -> None:
        """Shows what the robot says on the live view (when there is one)."""
        if self.live is not None:
            self.live.say("robot", text)

    def count(self, name: str, n: int = 1) -> None:
        """Adds ``n`` to the run's counter ``name``."""
        self.counters[name] = self.counters.get(name, 0) + n


def check_settings(config: RunConfig, where: str = "config") -> None:
    """The names a run's config gives the tree (``condition``, ``relation_rule``), each checked by
    its registry: a UserError naming ``where``, the key, the value and the closest registered name."""
    conditions.TRAINING_CONDITIONS.check(config.condition, "run.condition", where)
    rules.RELATION_RULES.check(config.relation_rule, "run.relation_rule", where)
