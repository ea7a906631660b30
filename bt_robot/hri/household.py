"""The household: the people the robot can ask, one of whom answers each dialogue.

A :class:`Household` is itself a :class:`~bt_robot.hri.human.Human` (``ask`` / ``poll`` /
``close`` / ``name``): it passes each question to its current *speaker*, and ``name`` is that
speaker's name, so every answer is stored with who gave it. The robot picks the speaker before
each dialogue with :meth:`Household.choose`: members take turns, and a question about a triple
or a (class, relation) goes to someone who has not yet answered it when there is one ("I don't
know" means: ask someone else; a doubted answer: check it with someone else).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from bt_robot.errors import UserError


class Household:
    """The people the robot can ask; a Human that passes each question to its current speaker."""

    def __init__(self, members: Sequence[Any]) -> None:
        if not members:
            raise UserError("a household needs at least one member")
        names = [m.name for m in members]
        if len(set(names)) != len(names):
            raise UserError(f"household members need distinct names, got {names}")
        self.members = list(members)
        self._speaker = 0
        self._turn = 0

    # ---- who speaks ----------------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        """The members' names, in turn order."""
        return [m.name for m in self.members]

    @property
    def speaker(self) -> Any:
        """The member asked now."""
        return self.members[self._speaker]

    @property
    def name(self) -> str:
        """The current speaker's name (what the KB records as who answered)."""
        return str(self.speaker.name)

    @property
    def gone(self) -> bool:
        """Whether nobody is left who could answer: every member's input has ended (a terminal
        person's end of file); a simulated or web person is never gone."""
        return all(bool(getattr(m, "gone", False)) for m in self.members)

    @property
    def truth(self) -> Any:
        """A simulated speaker's household truth (None for a real person): a measurement only."""
        return getattr(self.speaker, "truth", None)

    def choose(self, avoid: Iterable[str] = (), prefer: Sequence[str] = ()) -> str:
        """Makes the next member in turn who is not in ``avoid`` the speaker (the next in turn
        when everyone is); among those, the first of ``prefer`` wins. Returns the speaker's name."""
        avoid = set(avoid)
        n = len(self.members)
        order = [(self._turn + i) % n for i in range(n)]
        free = [i for i in order if self.members[i].name not in avoid] or order
        for p in prefer:
            hit = [i for i in free if self.members[i].name == p]
            if hit:
                free = hit
                break
        self._speaker = free[0]
        self._turn = (free[0] + 1) % n
        return self.name

    # ---- the Human protocol ----------------------------------------------------------------------
    def ask(self, question: Any, now: float) -> None:
        """Poses the question to the current speaker."""
        self.speaker.ask(question, now)

    def poll(self, now: float) -> str | None:
        """The current speaker's answer, once given."""
        return self.speaker.poll(now)

    def wait(self, timeout: float) -> None:
        """The current speaker's :meth:`~bt_robot.hri.terminal.TerminalHuman.wait`, where it has
        one (a person whose answers come from another thread); else returns at once."""
        wait = getattr(self.speaker, "wait", None)
        if wait is not None:
            wait(timeout)

    def close(self) -> None:
        """Closes every member."""
        for m in self.members:
            m.close()

    def __len__(self) -> int:
        return len(self.members)


__all__ = ["Household"]
