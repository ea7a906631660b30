"""Relation rules: which relation phase A asks about, one registered function each.

A rule gets the robot's context, the class asked about, the sighting (or None) and the options
(each relation whose domain fits the class and that still has something to ask, with its known
and open tails) and returns the option to ask. Add one with::

    @relation_rule("my_rule")
    def my_rule(ctx, head, det, options):
        \"\"\"One line that says what it prefers (shown in --help and the docs).\"\"\"
        return options[0]

and a test of it; ``[run] relation_rule = "my_rule"``, the CLI's choices and the config check all
read :data:`RELATION_RULES`. ``tests/tree/test_rules.py`` runs every registered rule.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from bt_robot.checks import Registry

if TYPE_CHECKING:
    from bt_robot.ontology import Relation
    from bt_robot.tree.context import RobotContext
    from bt_robot.tree.worth import Ask


@dataclass(frozen=True)
class Option:
    """A relation phase A could ask about: its known tails and its open ones (``ask``: how a rule
    that weighs what a question should bring would ask it, bt_robot.tree.worth; None: the guess
    first, always)."""

    relation: "Relation"
    known: set[str]
    tails: list[str]
    ask: "Ask | None" = None


Rule = Callable[["RobotContext", str, Any, list[Option]], Option]
RELATION_RULES: Registry[Rule] = Registry("relation rule")


def relation_rule(name: str) -> Callable[[Rule], Rule]:
    """Registers a relation rule under ``name``."""
    def register(fn: Rule) -> Rule:
        RELATION_RULES.add(name, fn)
        return fn
    return register


def describe(name: str) -> str:
    """The first line of a rule's docstring."""
    return (RELATION_RULES[name].__doc__ or "").strip().splitlines()[0]


def _asked(ctx: "RobotContext", head: str, option: Option) -> int:
    return ctx.asked.get((head, option.relation.name), 0)


@relation_rule("least_known")
def least_known(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The relation with the fewest known facts about the class, questions already asked counted."""
    return min(options, key=lambda o: (len(o.known) + _asked(ctx, head, o), ctx.rng.random()))


@relation_rule("random")
def random_rule(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """A relation drawn at random, as in the method's paper."""
    return ctx.rng.choice(options)


@relation_rule("confident")
def confident(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The relation whose best open guess the embedding scores highest."""
    def best(o: Option) -> float:
        preds = ctx.learner.predict_tails(head, o.relation.name, k=1, candidates=o.tails)
        return preds[0].score if preds else -1.0

    return max(options, key=lambda o: (best(o), -_asked(ctx, head, o), ctx.rng.random()))


@relation_rule("expected")
def expected(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The relation whose best open guess the robot expects most to be confirmed."""
    from bt_robot.tree.estimates import expected_confirmation, experience_tail

    def value(o: Option) -> float:
        p = expected_confirmation(ctx, head, o.relation, len(o.known), o.tails)[1]
        seen = experience_tail(ctx, det, o.relation.name) if det is not None else None
        return max(p, float(det.confidence)) if seen is not None and seen in o.tails else p

    return max(options, key=lambda o: (value(o), ctx.rng.random()))


@relation_rule("least_asked")
def least_asked(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The relation asked least often so far (over every class), ties at random."""
    per_relation: dict[str, int] = {}
    for (_, r), n in ctx.asked.items():
        per_relation[r] = per_relation.get(r, 0) + n
    return min(options, key=lambda o: (per_relation.get(o.relation.name, 0), ctx.rng.random()))


def open_entropy(probs: dict[str, float], tails: list[str]) -> float:
    """The part of the entropy of ``probs`` (the model's distribution over a relation's range,
    known tails included) that lies on the open ``tails``: ``-sum p(t) log p(t)`` over them. It is
    large where the model leaves much belief to the open tails and spreads it over many (a person's
    answer there surprises it most, so training on it changes it most), and small where the known
    tails take the belief or one open tail is all but certain."""
    import math

    return -sum(p * math.log(p) for t in tails if (p := probs.get(t, 0.0)) > 0)


@relation_rule("uncertain")
def uncertain(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The relation whose answer should teach the most: the embedding's entropy on its open tails, times the chance of an answer."""
    from bt_robot.tree.estimates import answered_rate, candidates

    def gain(o: Option) -> float:
        probs = ctx.learner.tail_probabilities(head, o.relation.name, candidates=candidates(ctx, o.relation))
        p_answer = 1.0 if o.known else answered_rate(ctx, o.relation.name)
        return p_answer * open_entropy(probs, o.tails)

    return max(options, key=lambda o: (gain(o), -_asked(ctx, head, o), ctx.rng.random()))


def guess_group(ctx: "RobotContext", det: Any, option: Option) -> str:
    """The group of the guess phase A would ask about ``option`` first: the sighting's own tail
    where the tail rule takes it and it is open, else the embedding's."""
    from bt_robot.tree.estimates import embedding_group, experience_first_tail
    from bt_robot.vocabulary import Group

    if experience_first_tail(ctx, det, option.relation.name, option.tails) is not None:
        return Group.EXPERIENCE
    return embedding_group(ctx)


@relation_rule("gain")
def gain(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The question expected to bring the most new facts per question, in its best form (the guess first, or the open question at once): the run's own tally of what each kind of question bought."""
    return _most_worth(ctx, head, _gain_asks(ctx, det, options))


def _gain_asks(ctx: "RobotContext", det: Any, options: list[Option]) -> list[Option]:
    """Each option with how the gain rule would ask it and what that should bring (``ask``)."""
    import dataclasses

    from bt_robot.tree.worth import ask_for

    return [dataclasses.replace(o, ask=ask_for(ctx, o.relation.name, bool(o.known), guess_group(ctx, det, o)))
            for o in options]


@relation_rule("informative")
def informative(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """The gain rule's questions, the one chosen by its new facts per question times how much its answer should teach the embedding (its entropy on the open tails, over that of a uniform belief, to the power ``[run] teach_weight``)."""
    import math

    from bt_robot.tree.estimates import candidates

    weight = float(ctx.config.teach_weight)

    def teaches(o: Option) -> float:
        probs = ctx.learner.tail_probabilities(head, o.relation.name, candidates=candidates(ctx, o.relation))
        if not probs:
            return 1.0
        return (open_entropy(probs, o.tails) / math.log(max(2, len(probs)))) ** weight

    return max(_gain_asks(ctx, det, options),
               key=lambda o: ((o.ask.value if o.ask else 0.0) * teaches(o), -_asked(ctx, head, o), ctx.rng.random()))


def _most_worth(ctx: "RobotContext", head: str, asks: list[Option]) -> Option:
    """The option whose ``ask`` is worth most, then the one asked least, then one at random."""
    return max(asks, key=lambda o: (o.ask.value if o.ask else 0.0, -_asked(ctx, head, o), ctx.rng.random()))


@relation_rule("oracle")
def oracle(ctx: "RobotContext", head: str, det: Any, options: list[Option]) -> Option:
    """A bound, not a rule to use: asks only where the simulated person knows a tail the robot does not (it reads her truth)."""
    import dataclasses

    from bt_robot.tree.worth import Ask
    from bt_robot.vocabulary import QuestionKind

    truth = getattr(ctx.human, "truth", None)
    if truth is None:  # only a simulated person has a truth: the gain rule, then
        return gain(ctx, head, det, options)

    told = ctx.beliefs.claimed if ctx.beliefs is not None else (lambda t: False)

    def findable(o: Option) -> Option:  # worth 1 where she knows a tail the robot does not, nor has been told
        left = [t for t in truth.tails(head, o.relation.name) - o.known if not told((head, o.relation.name, t))]
        v = 1.0 if left else 0.0
        return dataclasses.replace(o, ask=Ask(QuestionKind.OPEN, v, v, 0.0))

    return _most_worth(ctx, head, [findable(o) for o in options])
