"""What a question is worth: the new facts it should bring, per question asked.

The ``gain`` relation rule (:mod:`bt_robot.tree.rules`) asks where this is largest, in the form
that makes it largest, and not at all where it is below ``[run] ask_worth``. Every figure is
the run's own tally of what its questions bought (:class:`bt_robot.tree.dialogue.Worth`, rebuilt
from the KB's answers on resume), never the simulated person's truth:

- ``pays``: the share of open questions about this relation that named a tail new to the robot,
  kept apart by whether a tail of (class, relation) was known when asked (where one is known, a
  relation with one tail a class, such as a material, has nothing left to teach; where none is,
  a relation the household's people rarely speak of has nothing to teach either; kept by how
  many were known, none, one, two or more, it changed nothing on tuning seeds 1-6: docs/robot.md);
- ``confirm``: the share of yes/no guesses of the guess's group (experience, embedding) that a
  person confirmed.

Each tally is read after what the same questions bought in other homes (``[run] worth_prior``,
:mod:`bt_robot.tree.worth_prior`: a share read as ``worth_prior_weight`` questions asked before
the run's own), so the first questions are chosen by those homes and the run's own answers
outweigh them as they come.

Asking the guess first costs one question, and a second (the open question) after a no; that
second question names a new tail with the chance ``(pays - confirm) / (1 - confirm)``. Asking the open question at once costs one question and
names a new tail with the chance ``pays``. The form with more new facts per question is asked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from bt_robot.tree.dialogue import share
from bt_robot.vocabulary import QuestionKind

if TYPE_CHECKING:
    from bt_robot.tree.context import RobotContext


@dataclass(frozen=True)
class Ask:
    """How to ask about a (class, relation), and what that should bring."""

    form: QuestionKind  # YES_NO: the guess first; OPEN: the open question at once
    value: float  # expected new facts per question asked
    pays: float  # the chance an open question names a new tail
    confirm: float  # the chance the guess is confirmed


def pooled_share(table: dict, key, same=lambda k: True) -> float:
    """A tally's share shrunk towards the share of every tally of ``table`` whose key is ``same``
    (``(paid + 2 q) / (asked + 2)``, q the pooled share): before any question, a half, as
    :func:`~bt_robot.tree.dialogue.share`; then a relation seldom asked reads as the others have
    paid, not as a coin."""
    asked, paid = table.get(key, (0, 0))
    pool = [0, 0]
    for k, (a, p) in table.items():
        if same(k):
            pool[0] += a
            pool[1] += p
    return (paid + 2.0 * share(pool)) / (asked + 2.0)


def _with_prior(ctx: RobotContext, name: str, table: dict) -> dict:
    """The run's tally ``name`` with what other homes' questions bought read before it
    (``[run] worth_prior``, :class:`bt_robot.tree.worth_prior.WorthPrior`), or as it is."""
    prior = ctx.worth_prior
    return table if prior is None else prior.tallies(name, table)


def open_pays(ctx: RobotContext, relation: str, known: bool) -> float:
    """The run's share of open questions about ``relation`` (with a tail ``known`` or none) that
    named a new tail (``[run] worth_pooled``: shrunk towards the pooled share of every relation's
    open questions asked with a tail known, or with none, as this one: :func:`pooled_share`)."""
    opened = _with_prior(ctx, "opened", ctx.memory.worth.opened)
    if ctx.config.worth_pooled:
        return pooled_share(opened, (relation, known), lambda k: k[1] == known)
    return share(opened.get((relation, known)))


def confirms(ctx: RobotContext, group: str) -> float:
    """The run's share of yes/no guesses of ``group`` a person confirmed."""
    return share(_with_prior(ctx, "guessed", ctx.memory.worth.guessed).get(group))


def follow_up_pays(ctx: RobotContext, relation: str) -> float:
    """The run's share of "Anything else?" about ``relation`` that named a new tail
    (``[run] worth_pooled``: shrunk towards every relation's: :func:`pooled_share`)."""
    followed = _with_prior(ctx, "followed", ctx.memory.worth.followed)
    if ctx.config.worth_pooled:
        return pooled_share(followed, relation)
    return share(followed.get(relation))


def after_no(pays: float, confirm: float) -> float:
    """The chance the open question after a no names a new tail: a confirmed guess is one such
    tail, so what is left of ``pays`` once the guess is false."""
    return max(0.0, (pays - confirm) / (1.0 - confirm)) if confirm < 1.0 else 0.0


def best_ask(pays: float, confirm: float, open_first: bool = True) -> Ask:
    """The form of question with the more new facts per question (the guess first on a tie, as
    in the method's paper; the open question always follows a no, since its "I don't know"
    closes the (class, relation): without it, guess after guess is rejected there);
    ``open_first`` false: always the guess first."""
    then = after_no(pays, confirm)
    guess_first = (confirm + (1.0 - confirm) * then) / (2.0 - confirm)
    if guess_first >= pays or not open_first:
        return Ask(QuestionKind.YES_NO, guess_first, pays, confirm)
    return Ask(QuestionKind.OPEN, pays, pays, confirm)


def threshold(ctx: RobotContext) -> float:
    """The least a question must be expected to bring to be asked: ``[run] ask_worth``, falling
    to nothing over a round of exploration that asks nothing (so a round always asks the best it
    finds before the run decides there is nothing left; bt_robot.tree.conditions)."""
    from bt_robot.tree.conditions import looks_without_a_question, places_a_round

    places = places_a_round(ctx)
    return float(ctx.config.ask_worth) * max(0.0, 1.0 - looks_without_a_question(ctx) / places)


@dataclass
class PassedOver:
    """The questions the gain rule found not worth asking lately: (look, worth) within the last
    round of exploration, and the look since which it has been passing questions over (None: it
    asked one worth ``ask_worth`` since). A transient, as the robot's pose is: a resumed run
    starts it afresh."""

    recent: list[tuple[int, float]] = field(default_factory=list)
    since: int | None = None


def worth_asking(ctx: RobotContext, value: float) -> bool:
    """Whether a question expected to bring ``value`` new facts is asked: when it brings at least
    :func:`threshold`; or, once questions have been passed over for a whole round of exploration,
    when it brings at least as much as each one passed over in the last round (the best on offer
    is asked, not waited past for another round); after two rounds, whatever is on offer (the
    run is not made to explore for what is not there). Remembers a question passed over."""
    from bt_robot.tree.conditions import places_a_round

    places = places_a_round(ctx)
    look = int(ctx.counters.get("looks", 0))
    passed = ctx.passed_over
    passed.recent = [(at, v) for at, v in passed.recent if at > look - places]
    if value <= 0.0:  # nothing at all to expect (the oracle bound's questions without a new tail)
        return False
    if value >= float(ctx.config.ask_worth):
        passed.since = None
        return True
    if value >= threshold(ctx) or (passed.since is not None and passed.since <= look - places
                                   and value >= max((v for _, v in passed.recent), default=0.0)):
        return True
    if passed.since is not None and passed.since <= look - 2 * places:  # two rounds: what is left is asked
        return True
    passed.recent.append((look, value))
    if passed.since is None:
        passed.since = look
    return False


def ask_for(ctx: RobotContext, relation: str, known: bool, group: str) -> Ask:
    """How to ask about ``relation`` of a class (``known``: a tail of it is known) whose guess is
    of ``group``, and what that should bring."""
    return best_ask(open_pays(ctx, relation, known), confirms(ctx, group), open_first=bool(ctx.config.ask_open_first))

