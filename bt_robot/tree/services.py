"""The services the behaviours act through, as Protocols: what :class:`RobotContext` holds.

``world`` follows :class:`bt_robot.world.api.World`; who answers, the KB, the embedding, the training worker, the run's
sessions and the live view follow the protocols here (the methods the tree calls, with the
record types they take), so a type checker can follow a detection from
:func:`bt_robot.tree.phases.observe` into the KB, and a session's training from
:class:`bt_robot.tree.training.TrainSession` into the run. The real services
(:class:`bt_robot.hri.household.Household`, :class:`bt_robot.kb.KnowledgeBase`, :class:`bt_robot.kge.ContinualLearner`,
:class:`bt_robot.tree.training.TrainingWorker`, :class:`bt_robot.sessions.SessionManager`,
:class:`bt_robot.live.LiveState`) satisfy them; tests pass fakes. The tree imports none of the
modules above it for them: ``sessions`` lies above the tree.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from bt_robot.hri.questions import Question
    from bt_robot.kb.records import QA, BeliefRow, Fact, Observation, Sighting
    from bt_robot.live import GraphFact, PendingQuestion

Triple = tuple[str, str, str]
Job = Callable[[Callable[[], bool]], Any]  # a training job: job(should_stop) -> its result


class TreeKB(Protocol):
    """What the tree reads from and writes to the knowledge base (:mod:`bt_robot.kb`)."""

    @property
    def current_session(self) -> int:
        """The learning session being collected."""
        ...

    def begin_session(self, n: int) -> None:
        """Starts collecting session ``n``."""

    def record_observation(self, obs: Observation) -> str:
        """Stores a sighting (experience); returns its id."""
        ...

    def known_tails(self, head: str, relation: str, sources: Iterable[str] | None = None) -> set[str]:
        """Tails stored for ``(head, relation, ?)``."""
        ...

    def known_tails_of(self, head: str, relations: Iterable[str]) -> dict[str, set[str]]:
        """:meth:`known_tails` of ``(head, r, ?)`` for each of ``relations``, read at once."""
        ...

    def instances(self) -> list[Sighting]:
        """The current state of every instance seen."""
        ...

    def last_seen(self, instance_or_class: str) -> list[Sighting]:
        """The latest sightings of an instance, or of each instance of a class."""
        ...

    def record_answer(self, qa: QA, fact: Fact | None = None, *, retract: Iterable[Triple] = (),
                      beliefs: Iterable[BeliefRow] = (),
                      reliabilities: Iterable[tuple[str, float, float, int]] = (),
                      more: Iterable[Fact] = ()) -> bool:
        """Stores an answer and the fact it produced (and a list answer's further ones) in one
        atomic write; whether the fact was new."""
        ...

    def correct_fact(self, qa: QA, wrong: Triple, fact: Fact | None = None) -> tuple[int, bool]:
        """Retracts ``wrong`` and stores ``fact`` with the correction's answer, in one write."""
        ...

    def fact_rows(self, sources: Iterable[str] | None = None) -> list[tuple[str, str, str, str, int]]:
        """Stored facts as (head, relation, tail, source, session)."""
        ...

    def answers(self, session: int | None = None) -> list[QA]:
        """Answered questions, oldest first, with the fact each produced."""
        ...


class TreeLearner(Protocol):
    """What the tree asks of the embedding (:class:`bt_robot.kge.ContinualLearner`)."""

    session: int

    @property
    def entities(self) -> list[str]:
        """The entities the embedding knows."""
        ...

    def add_entities(self, names: Iterable[str], like: Mapping[str, Sequence[tuple[str, float]]] | None = None) -> list[str]:
        """Grows the embedding by ``names`` (``like``: a new name's neighbours, whose rows it starts at);
        returns the ones that were new."""
        ...

    def tail_probabilities(self, head: str, relation: str, candidates: Iterable[str] | None = None) -> dict[str, float]:
        """The model's share of belief in each candidate tail (a softmax over them)."""
        ...

    def predict_tails(self, head: str, relation: str, k: int = 5, candidates: Iterable[str] | None = None,
                      known: set[tuple[str, str, str]] | None = None) -> list[Any]:
        """The ``k`` best tails, best first (each with a ``score``)."""
        ...


class TreeTrainer(Protocol):
    """The worker that trains in the background (:class:`bt_robot.tree.training.TrainingWorker`)."""

    @property
    def busy(self) -> bool:
        """Whether a job is running."""
        ...

    @property
    def started(self) -> bool:
        """Whether a job was started and not yet collected."""
        ...

    def wait(self, timeout: float) -> bool:
        """Waits up to ``timeout`` seconds for the running job to finish; whether it has."""
        ...

    def start(self, job: Job) -> None:
        """Runs ``job(should_stop)`` in the background."""

    def poll(self) -> tuple[bool, Any, str | None]:
        """(finished, result, error traceback)."""
        ...

    def cancel(self, wait: float = 10.0) -> None:
        """Asks the running job to stop and waits for it."""


class TreeSessions(Protocol):
    """The run's learning sessions, as the Learn branch drives them (:class:`bt_robot.sessions.SessionManager`)."""

    def prepare(self) -> Job:
        """Gathers the session's data (on the tick thread) and returns the worker's job."""
        ...

    def finish(self, record: dict[str, Any]) -> dict[str, Any]:
        """After the job (on the tick thread): the clock, the KB's next session, the record; its summary."""
        ...


class TreeLive(Protocol):
    """What the tree shows on the live view (:class:`bt_robot.live.LiveState`)."""

    def say(self, speaker: str, text: str) -> None:
        """A line of the conversation."""

    def set_question(self, question: PendingQuestion | None) -> None:
        """The question the page shows (None: none pending)."""

    def add_facts(self, facts: list[GraphFact]) -> None:
        """Adds or replaces facts of the graph."""

    def publish_frame(self, rgb: Any, detections: list[dict] | tuple[dict, ...] = ()) -> None:
        """The head camera's last frame and what was detected in it."""

    def publish_learning(self, sessions: list[dict]) -> None:
        """The sessions' learning figures."""

    def mark_session_done(self) -> None:
        """Facts learnt so far are no longer new."""


class TreeHuman(Protocol):
    """Who the tree asks (a :class:`bt_robot.hri.household.Household`, or one
    :class:`bt_robot.hri.human.Human`): asked, polled each tick, never blocking."""

    @property
    def name(self) -> str:
        """Who answers the question under way."""
        ...

    def ask(self, q: Question, now: float) -> None:
        """Poses ``q``; returns at once."""

    def poll(self, now: float) -> str | None:
        """The answer text once it has arrived (returned once), else None."""
        ...

    def close(self) -> None:
        """Releases what the human holds."""
