"""The kinds of human a run can talk to: one registry, one factory each.

Add a kind with::

    @human_kind("my_person", wall_clock=False)
    def my_person(setup: HumanSetup) -> Human:
        \"\"\"One line for --help and the docs.\"\"\"
        return MyPerson(...)

and a test of it: ``[run] human = "my_person"``, ``bt-robot run --human``'s choices and the config
check read :data:`HUMANS`. ``wall_clock``: the person answers in wall-clock seconds (a real
person), not simulated ones; ``needs_view``: the person answers on the live view's page, which the
run then serves. ``tests/hri/test_kinds.py`` makes every registered kind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from bt_robot.checks import Registry
from bt_robot.hri.human import Human

if TYPE_CHECKING:
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.live import LiveState
    from bt_robot.ontology import Ontology


class HumanSettings(Protocol):
    """The run's settings a simulated person reads (a :class:`bt_robot.config.RunConfig`; hri
    lies below the run's settings and does not import them)."""

    human_error_rate: float
    human_dont_know_rate: float
    human_delay: tuple[float, float]
    human_silence_rate: float
    human_closed_world: bool
    human_lists: int
    seed: int


@dataclass(frozen=True)
class HumanSetup:
    """What a factory may use: the household truth (what a simulated person knows), the
    ontology, the run's settings and the live view (None without one)."""

    truth: HouseholdTruth
    ontology: Ontology
    config: HumanSettings
    live: LiveState | None = None


@dataclass(frozen=True)
class HumanKind:
    """A registered kind of human: its factory and how it answers."""

    name: str
    make: Callable[[HumanSetup], Human]
    wall_clock: bool
    needs_view: bool = False  # answers on the live view's page: the run serves it

    @property
    def help(self) -> str:
        """The first line of the factory's docstring."""
        return (self.make.__doc__ or "").strip().splitlines()[0]


HUMANS: Registry[HumanKind] = Registry("kind of human")


def human_kind(name: str, *, wall_clock: bool,
               needs_view: bool = False) -> Callable[[Callable[[HumanSetup], Human]], Callable[[HumanSetup], Human]]:
    """Registers a factory of humans under ``name``."""
    def register(fn: Callable[[HumanSetup], Human]) -> Callable[[HumanSetup], Human]:
        HUMANS.add(name, HumanKind(name, fn, wall_clock, needs_view))
        return fn
    return register


@human_kind("simulated", wall_clock=False)
def simulated(setup: HumanSetup) -> Human:
    """A simulated person who answers from the household truth (the exams withheld)."""
    from bt_robot.hri.simulated import SimulatedHuman

    c = setup.config
    return SimulatedHuman(setup.truth, setup.ontology, error_rate=c.human_error_rate,
                          dont_know_rate=c.human_dont_know_rate,
                          delay=(float(c.human_delay[0]), float(c.human_delay[1])),
                          silence_rate=c.human_silence_rate, seed=c.seed, closed_world=bool(c.human_closed_world),
                          lists=int(getattr(c, "human_lists", 1)))


@human_kind("terminal", wall_clock=True)
def terminal(setup: HumanSetup) -> Human:
    """A person typing at the terminal."""
    from bt_robot.hri.terminal import TerminalHuman

    return TerminalHuman()


@human_kind("web", wall_clock=True, needs_view=True)
def web(setup: HumanSetup) -> Human:
    """A person answering on the live view's page (needs --view)."""
    from bt_robot.errors import UserError
    from bt_robot.hri.web import WebHuman

    if setup.live is None:
        raise UserError("--human web needs the live view: add --view")
    return WebHuman(setup.live, echo=False)


class DontKnowHuman:
    """Says "I don't know" to every question, after ``delay`` simulated seconds."""

    def __init__(self, name: str = "dont_know", delay: float = 1.0) -> None:
        self.name, self.delay = name, delay
        self.asked: list = []
        self._due: float | None = None

    def ask(self, q, now: float) -> None:
        """Notes the question; the answer is due after the delay."""
        self.asked.append(q)
        self._due = now + self.delay

    def poll(self, now: float) -> str | None:
        """"I don't know" once the delay has passed."""
        if self._due is None or now < self._due:
            return None
        self._due = None
        return "I don't know"

    def close(self) -> None:
        """Forgets the pending question."""
        self._due = None


@human_kind("dont_know", wall_clock=False)
def dont_know(setup: HumanSetup) -> Human:
    """A person who knows nothing: "I don't know" to every question (an example kind)."""
    return DontKnowHuman()
