"""A person at the live view's page: questions go to the page through the shared LiveState."""

from __future__ import annotations

from bt_robot.hri.questions import Question
from bt_robot.language.typed import as_kept
from bt_robot.live import LiveState, PendingQuestion


class WebHuman:
    """``ask`` shows the question on the page and in the chat; ``poll`` takes the page's answer.

    When an answer arrives the page's pending question is cleared and (``echo``) the answer is
    said in the chat as the human's line. ``echo=False`` leaves both chat lines (the question
    and the answer) to the caller, for a caller that already writes them.
    """

    def __init__(self, live: LiveState, name: str = "web", echo: bool = True) -> None:
        self.name = name
        self.live = live
        self.echo = echo
        self._current: Question | None = None

    def ask(self, q: Question, now: float) -> None:
        """Put the question ``q`` to the person (``now``: the simulated time, seconds)."""
        self._current = q
        self.live.set_question(PendingQuestion(q.id, q.text, q.kind))
        if self.echo:
            self.live.say("robot", q.text)

    def poll(self, now: float) -> str | None:
        """The person's answer when there is one, else None (never blocks)."""
        if self._current is None:
            return None
        text = self.live.take_answer(self._current.id)
        if text is None:
            return None
        text = as_kept(text)  # the chat shows no escapes nor control characters
        self._current = None
        if self.echo:
            self.live.say("human", text)
        self.live.set_question(None)
        return text

    def close(self) -> None:
        """Stop asking (nothing is pending after this)."""
        if self._current is not None:
            pending = self.live.question
            if pending is not None and pending.id == self._current.id:
                self.live.set_question(None)
        self._current = None
