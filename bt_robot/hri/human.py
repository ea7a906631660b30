"""The one interface every kind of human has: asked, then polled each tick, never blocking.

``now`` is the simulated clock in seconds, so a simulated person's delay is simulated time and a
silent person can be tested without waiting.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from bt_robot.hri.questions import Question


@runtime_checkable
class Human(Protocol):
    """Who answers the robot's questions: asked, polled each tick, closed; never blocks."""

    name: str

    def ask(self, q: Question, now: float) -> None:
        """Poses ``q``; replaces any question still pending. Returns at once."""

    def poll(self, now: float) -> str | None:
        """The answer text once it has arrived (returned once), else None."""

    def close(self) -> None:
        """Releases what the human holds (threads, the page's pending question)."""
