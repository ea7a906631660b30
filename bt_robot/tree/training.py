"""Training in a worker thread, and the conditions that start it.

:class:`TrainingWorker` runs one job at a time in a daemon thread and hands the result over;
the behaviour :class:`TrainSession` starts it and returns RUNNING until the result is there,
then writes the blackboard itself (worker threads never touch the blackboard: it has no locks).
"""

from __future__ import annotations

import threading
import traceback
from collections.abc import Callable
from typing import Any

from py_trees.common import Status
from typing_extensions import override

from bt_robot.tree import context as K
from bt_robot.tree.behaviour import RobotBehaviour
from bt_robot.tree.context import RobotContext


class TrainingWorker:
    """One background job at a time; ``poll()`` hands its result to the tick thread."""

    def __init__(self) -> None:
        self._thread: threading.Thread | None = None
        self._result: Any = None
        self._error: str | None = None
        self._done = threading.Event()
        self._cancel = threading.Event()

    @property
    def busy(self) -> bool:
        """Whether a job is running."""
        return self._thread is not None and not self._done.is_set()

    @property
    def started(self) -> bool:
        """Whether a job was started and not yet collected by :meth:`poll`."""
        return self._thread is not None

    def start(self, job: Callable[[Callable[[], bool]], Any]) -> None:
        """Runs ``job(should_stop)`` in a thread."""
        if self.busy:
            raise RuntimeError("a training job is already running")
        self._result, self._error = None, None
        self._done.clear()
        self._cancel.clear()

        def run() -> None:
            try:
                self._result = job(self._cancel.is_set)
            except BaseException:  # noqa: BLE001 - any failure of the job, whatever it is (torch's, a bug, an
                # interrupt in this thread), would die with the thread: handed over to the tick thread, which raises it
                self._error = traceback.format_exc()
            finally:
                self._done.set()

        self._thread = threading.Thread(target=run, name="bt-robot-training", daemon=True)
        self._thread.start()

    def wait(self, timeout: float) -> bool:
        """Waits up to ``timeout`` seconds for the running job to finish (at once when none runs);
        whether it has."""
        return self._thread is None or self._done.wait(timeout)

    def poll(self) -> tuple[bool, Any, str | None]:
        """(finished, result, error traceback). After a finished poll the worker is free again."""
        if self._thread is None or not self._done.is_set():
            return False, None, None
        self._thread = None
        return True, self._result, self._error

    def cancel(self, wait: float = 10.0) -> None:
        """Asks the running job to stop and waits up to ``wait`` seconds for it."""
        self._cancel.set()
        if self._thread is not None:
            self._thread.join(wait)


class TrainingCondition(RobotBehaviour):
    """SUCCESS when the configured condition for a learning session holds (one of
    :data:`bt_robot.tree.conditions.TRAINING_CONDITIONS`: ``facts``, ``battery``, ``night``, ...).

    A session whose worker is running keeps the condition true, so a pre-empted session is picked
    up again.
    """

    def __init__(self, ctx: RobotContext, name: str = "TrainingCondition?"):
        super().__init__(name, ctx, reads=(K.NEW_FACTS, K.TRAINED_THIS_NIGHT))
        from bt_robot.tree.conditions import TRAINING_CONDITIONS

        self.kind = ctx.config.condition
        self.condition = TRAINING_CONDITIONS[self.kind]
        self._seen: tuple[bool, int] | None = None  # (held, new facts) at the last update

    def _holds(self, new: int) -> bool:
        """Whether training is under way or its condition holds with ``new`` new facts."""
        ctx = self.ctx
        return ctx.trainer.started or self.condition.holds(ctx, new, bool(self.bb.get(K.TRAINED_THIS_NIGHT)))

    @override
    def update(self) -> Status:
        new = self.bb.get(K.NEW_FACTS) or 0
        holds = self._holds(new)
        self._seen = (holds, new)
        self.feedback_message = f"{self.kind}: {'holds' if holds else 'not yet'} ({new} new facts)"
        return Status.SUCCESS if holds else Status.FAILURE

    def fails_unchanged(self) -> bool:
        """Whether :meth:`update` would now return FAILURE and change nothing: the condition
        does not hold and the new facts are as many as at the last update, whose feedback line it
        would write again (bt_robot.tree.resting). Asking changes nothing the tree reads: the
        registered conditions read the context, and the one mark they keep (``round_found_nothing``'s,
        the counters at the last question) is the same whichever of this and :meth:`update` sets it."""
        new = self.bb.get(K.NEW_FACTS) or 0
        return self._seen == (False, new) and not self._holds(new)


class TrainSession(RobotBehaviour):
    """Trains the embedding on the session's facts in the worker; RUNNING until it is done.

    ``ctx.sessions`` (a :class:`bt_robot.sessions.SessionManager`) prepares the job on the tick
    thread (reads the KB) and finishes it on the tick thread (KB session counter, metrics).
    """

    def __init__(self, ctx: RobotContext, name: str = "TrainSession"):
        super().__init__(name, ctx, writes=(K.NEW_FACTS, K.SESSION, K.SESSIONS_DONE, K.ACTIVITY, K.TRAINED_THIS_NIGHT))

    @override
    def initialise(self) -> None:
        self.bb.set(K.ACTIVITY, "training")
        if not self.ctx.trainer.started:
            if self.ctx.sessions is None:
                raise RuntimeError("TrainSession needs ctx.sessions (the run's bt_robot.sessions.SessionManager)")
            job = self.ctx.sessions.prepare()
            self.ctx.trainer.start(job)
            self.ctx.log(f"session {self.ctx.kb.current_session}: training started")

    @override
    def update(self) -> Status:
        done, result, error = self.ctx.trainer.poll()
        if not done:
            self.feedback_message = "training"
            return Status.RUNNING
        if error is not None:
            self.ctx.log(f"training failed:\n{error}")
            raise RuntimeError(f"training session failed:\n{error}")
        assert self.ctx.sessions is not None  # initialise() started the job through it
        summary = self.ctx.sessions.finish(result)
        self.bb.set(K.NEW_FACTS, 0)
        self.bb.set(K.SESSION, self.ctx.kb.current_session)
        self.bb.set(K.SESSIONS_DONE, summary["session"])
        self.bb.set(K.TRAINED_THIS_NIGHT, self.ctx.world.clock.is_night())
        self.bb.set(K.ACTIVITY, "exploring")
        return Status.SUCCESS
