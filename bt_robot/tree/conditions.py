"""Training conditions: when the robot stops to learn, one registered function each.

A condition gets the robot's context, the human-given facts gathered since the last session and
whether a session was trained this night, and says whether a learning session should start now.
``before`` and ``after`` give the steps the Learn branch takes around the training (docking
first, charging or sleeping after). Add one with::

    @training_condition("my_condition", before=dock, after=charge)
    def my_condition(ctx, new_facts, trained_this_night):
        \"\"\"One line that says when it trains (shown in --help and the docs).\"\"\"
        return new_facts > 0 and ...

and a test of it; ``[run] condition = "my_condition"``, ``bt-robot run --condition``'s choices and
the config check (``TRAINING_CONDITIONS.check``, with "did you mean") all read
:data:`TRAINING_CONDITIONS`. ``tests/tree/test_conditions.py`` builds
the tree of every registered condition and starts its training.

A run never waits for nothing: when a whole round of exploration (a look at every place) asked
nothing (:func:`round_found_nothing`), the ``facts`` condition trains on the facts it has, and with
no new fact at all :func:`nothing_left` gives the line with which the run ends its sessions early.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from bt_robot.checks import Registry

if TYPE_CHECKING:
    import py_trees

    from bt_robot.tree.context import RobotContext

Holds = Callable[["RobotContext", int, bool], bool]
Steps = Callable[["RobotContext"], "list[py_trees.behaviour.Behaviour]"]


def no_steps(ctx: "RobotContext") -> "list[py_trees.behaviour.Behaviour]":
    """Nothing around the training: the robot trains where it is."""
    return []


def dock(ctx: "RobotContext") -> "list[py_trees.behaviour.Behaviour]":
    """Go to the dock first."""
    from bt_robot.tree.exploration import GoToDock

    return [GoToDock(ctx)]


def charge(ctx: "RobotContext") -> "list[py_trees.behaviour.Behaviour]":
    """Charge at the dock afterwards, up to ``resume_battery``."""
    from bt_robot.tree.exploration import ChargeUntil

    return [ChargeUntil(ctx, ctx.config.resume_battery)]


def sleep(ctx: "RobotContext") -> "list[py_trees.behaviour.Behaviour]":
    """Sleep at the dock afterwards until the morning."""
    from bt_robot.tree.exploration import SleepUntilMorning

    return [SleepUntilMorning(ctx)]


@dataclass(frozen=True)
class TrainingConditionKind:
    """A registered training condition: when it holds, and the steps around its training."""

    name: str
    holds: Holds
    before: Steps = no_steps
    after: Steps = no_steps

    @property
    def help(self) -> str:
        """The first line of the condition's docstring."""
        return (self.holds.__doc__ or "").strip().splitlines()[0]


TRAINING_CONDITIONS: Registry[TrainingConditionKind] = Registry("training condition")


def training_condition(name: str, *, before: Steps = no_steps, after: Steps = no_steps) -> Callable[[Holds], Holds]:
    """Registers a training condition under ``name``."""
    def register(fn: Holds) -> Holds:
        TRAINING_CONDITIONS.add(name, TrainingConditionKind(name, fn, before, after))
        return fn
    return register


# ---- a round of exploration that asked nothing -----------------------------------------------------
_MARKS: dict[int, tuple[int, int, int]] = {}  # id(ctx) -> (sessions trained, questions, looks) at the last question


def looks_without_a_question(ctx: "RobotContext") -> int:
    """Looks the robot took since its last question (or since its last training session, or
    since this was first asked of ``ctx``)."""
    now = (int(ctx.learner.session), ctx.counters.get("questions", 0), ctx.counters.get("looks", 0))
    key = id(ctx)
    mark = _MARKS.get(key)
    if mark is None:
        weakref.finalize(ctx, _MARKS.pop, key, None)
    if mark is None or mark[:2] != now[:2]:
        _MARKS[key] = now
        return 0
    return now[2] - mark[2]


def places_a_round(ctx: "RobotContext") -> int:
    """The looks of a whole round of exploration: one at each place but the dock (at least 1)."""
    places = list(ctx.world.places())
    return max(1, len(places) - places.count("dock"))


def round_found_nothing(ctx: "RobotContext") -> bool:
    """Whether a whole round of exploration, a look at each place but the dock, went by with no
    question asked since the last question or training session."""
    n = looks_without_a_question(ctx)
    return n > 0 and n >= places_a_round(ctx)


def nothing_left(ctx: "RobotContext", new_facts: int) -> str | None:
    """The line with which the run ends its sessions early, when a whole round of exploration
    asked nothing and there is no new fact to train on (waiting would find nothing more: only
    training changes what the robot would ask); None otherwise."""
    if new_facts > 0 or ctx.trainer.started or not round_found_nothing(ctx):
        return None
    n = ctx.kb.current_session
    return (f"session {n}: a whole round of exploration ({looks_without_a_question(ctx)} looks) found nothing to ask "
            f"and no new fact to train on; the run ends after {n - 1} of {ctx.config.sessions} sessions")


@training_condition("facts")
def facts(ctx: "RobotContext", new_facts: int, trained_this_night: bool) -> bool:
    """After facts_per_session new human-given facts, where the robot is (fewer, once a round asks nothing)."""
    return new_facts >= ctx.config.facts_per_session or (new_facts > 0 and round_found_nothing(ctx))


@training_condition("battery", before=dock, after=charge)
def battery(ctx: "RobotContext", new_facts: int, trained_this_night: bool) -> bool:
    """When the battery is below battery_threshold: at the dock, then charge."""
    return ctx.world.battery.level < ctx.config.battery_threshold and new_facts > 0


@training_condition("night", before=dock, after=sleep)
def night(ctx: "RobotContext", new_facts: int, trained_this_night: bool) -> bool:
    """Once a night, at the dock, then sleep until the morning."""
    return ctx.world.clock.is_night() and not trained_this_night and new_facts > 0
