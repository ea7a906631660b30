"""Belief in what people say: how sure the robot is that a person-given triple is true.

People answer wrongly: they mishear, guess, or say "yes" to be polite. The robot does not store
every answer as truth. Each answer is a :class:`Claim` about one triple ("the mug is in the
kitchen": holds / does not hold), made by one person, weighed less when hedged ("I think so").
The robot's belief in a triple is the posterior of a two-coin Dawid-Skene model (Dawid & Skene,
1979, "Maximum likelihood estimation of observer error-rates using the EM algorithm"):

- each person has a *sensitivity* (says "holds" of a true triple) and a *specificity* (says
  "does not hold" of a false one), estimated by EM from all the answers at once, with a Beta
  prior that starts every person as fairly reliable;
- each triple's prior is the robot's own evidence, by where the question came from: a guess
  from its own sighting ("I saw a mug in the kitchen"), a guess of the embedding, a tail a person
  named in an open answer, a named place its sightings contradict. Each such group has its own
  base rate of truth (``group_prior``: settings, chosen on tuning seeds; with ``estimate_rates``
  the EM estimates them too, as Dawid-Skene's class prior, one per group; off by default, since
  with one person and one answer a triple, a group's rate and that person's coins cannot both be
  told from the data, and the estimate drifts to whatever the person says);
- triples the robot holds firmly (its prior knowledge) are gold: answers about them measure the
  person (an answer naming a known tail agrees; a "no" to one disagrees), their truth is fixed.

So a person who says "yes" to everything is found out: the data are best explained by a low
specificity, and that person's yes then carries little weight. With several people, agreement
between them is evidence of each one's reliability, as in crowdsourcing.

Why not crowd-kit's ``DawidSkene`` at run time: it takes one class prior for all tasks, while here
each triple's prior comes from the robot's own evidence (its group), and it would bring pandas,
pyarrow and transformers into a robot's process. The test suite checks this EM against
crowd-kit's on the same answers (tests/test_belief.py).

A triple is *held* (stored as a fact, trained on) once its belief reaches ``accept``; a held
triple whose belief falls below ``retract`` is retracted; a triple between ``reject`` and
``accept`` is *doubted*: the robot asks again, another member of the household if it can, up to
``max_claims`` answers about it; at or below ``reject`` it is *disbelieved*.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

Triple = tuple[str, str, str]

GROUPS = ("experience", "embedding", "untrained", "open", "open_first", "contradicted", "unlikely", "verify")
"""Where a claim's triple came from, which sets its prior (see :class:`BeliefConfig`)."""
NAMED = frozenset({"open", "open_first", "contradicted", "unlikely"})
"""The groups of a tail a person named. Their claims all say "holds", so nothing in the answers
tells their rate: ``estimate_rates`` leaves them at their prior's mean."""
STATUSES = ("held", "doubted", "disbelieved", "retracted")
RELIABILITY_FROM = ("all", "asked")
"""Which answers measure a person (``BeliefConfig.reliability_from``)."""
HEDGES = ("weight", "learned")
"""How a hedged answer counts (``BeliefConfig.hedges``)."""
SIGHTED = ("ObjInRoom", "ObjOnLoc", "ObjInLoc")
"""The relations whose tails the robot's own sightings show (``BeliefConfig.contradicts``)."""


@dataclass(frozen=True)
class Claim:
    """One answer's say about one triple."""

    triple: Triple
    person: str
    holds: bool  # True: the person says the triple holds (a yes, or named its tail)
    group: str = "embedding"  # one of GROUPS: where the question's triple came from
    weight: float = 1.0  # a hedged answer ("I think so") counts less (``hedges = "weight"``)
    question_id: str | None = None
    hedged: bool = False  # the answer was hedged ("I think so", "maybe")


@dataclass(frozen=True)
class Reliability:
    """What the robot estimates of one person."""

    person: str
    sensitivity: float  # P(says it holds | it is true)
    specificity: float  # P(says it does not | it is false)
    answers: int  # claims the estimate rests on

    @property
    def accuracy(self) -> float:
        """The mean of the two coins."""
        return (self.sensitivity + self.specificity) / 2


@dataclass
class BeliefConfig:
    """The belief model's settings (``[belief]`` in a run's config)."""

    accept: float = 0.9  # hold a triple at this belief
    retract: float = 0.5  # retract a held one below it
    reject: float = 0.15  # disbelieve at or below it (not asked again)
    max_claims: int = 3  # answers asked about one triple at most
    hedge_weight: float = 0.5  # the weight of a hedged answer (hedges = "weight")
    # how a hedged answer counts: "weight" (its evidence times hedge_weight, for everyone), or
    # "learned" (each person's hedged answers have two coins of their own, estimated from her
    # hedged answers with her own coins, from all her answers, as their prior, hedge_prior
    # pseudo-answers strong: a person whose hedges are as right as her plain answers is believed
    # as much; one whose hedges are often wrong, less)
    hedges: str = "learned"
    hedge_prior: float = 16.0
    # Beta prior of each person's sensitivity and specificity: (agreeing, disagreeing) pseudo-answers
    reliability_prior: tuple[float, float] = (16.0, 1.0)
    # each group's base rate of truth as a Beta prior (pseudo-counts of true, false triples): its
    # mean is the rate used; with estimate_rates, the EM's starting point and prior
    group_prior: dict[str, tuple[float, float]] = field(default_factory=lambda: {
        "experience": (18.0, 2.0), "embedding": (4.0, 16.0), "untrained": (2.0, 18.0), "open": (16.0, 4.0),
        "open_first": (16.0, 4.0), "contradicted": (4.0, 16.0), "unlikely": (4.0, 16.0), "verify": (10.0, 10.0)})
    # the EM estimates the rates of the guess groups (not NAMED's) too, the Beta prior above
    estimate_rates: bool = False
    # named groups whose rate the EM estimates too, each from its triples that more than one
    # answer spoke of (a lone named tail says only "holds", which tells its group's rate nothing),
    # with its group_prior as the Beta prior: e.g. ("unlikely", "contradicted"), whose fixed low
    # rate makes a person who is right about what the embedding found implausible look like a
    # yes-sayer once she confirms it
    estimate_named: tuple[str, ...] = ("unlikely", "contradicted")
    # a retracted triple is held again once its belief is back at accept on a new answer about it
    # (false: a retraction is for the rest of the run)
    rehold: bool = True
    # a tail a person names is "unlikely" (its own group) when the embedding ranks it outside the
    # top share of the relation's range (filtered: the known tails left out); 0: off
    plausible_share: float = 0.2
    # which answers measure a person's two coins: "all" (Dawid-Skene's), or "asked": all but a
    # tail a person named (NAMED's groups) that no other answer spoke of. Such a lone named tail
    # tells her reliability only through the named group's prior rate, which nothing in the
    # answers tells (they all say "holds"), so where that rate is off, "all" blames her for it
    reliability_from: str = "asked"
    # the relations (of SIGHTED) whose named tail a sighting elsewhere contradicts ("the apple is in
    # the bathroom", both apples seen in the kitchen): the claim goes to the "contradicted" group.
    # A tail is a class's, not one object's: a mug seen on the counter may well go on the shelf too,
    # so for the places on or in furniture a sighting elsewhere is no evidence against a name
    # (tuning seeds 1-8, one wrong answer in ten: 36 of the 38 such names the plausibility check
    # passed were true; docs/belief.md). A sighting *at* the named place supports it, for every
    # relation of SIGHTED, whatever this says
    contradicts: tuple[str, ...] = ("ObjInRoom",)
    iterations: int = 30

    def check(self) -> None:
        """Raises a UserError naming the setting that is out of range."""
        from bt_robot.errors import UserError

        if not 0.0 < self.reject < self.retract <= self.accept < 1.0:
            raise UserError(f"[belief]: need 0 < reject ({self.reject}) < retract ({self.retract}) <= accept "
                            f"({self.accept}) < 1")
        if self.max_claims < 1:
            raise UserError(f"[belief] max_claims must be >= 1, got {self.max_claims}")
        if self.reliability_from not in RELIABILITY_FROM:
            from bt_robot.errors import UnknownNameError

            raise UnknownNameError("[belief] reliability_from", self.reliability_from, RELIABILITY_FROM)
        if not 0.0 <= self.plausible_share < 1.0:
            raise UserError(f"[belief] plausible_share must be in [0, 1), got {self.plausible_share}")
        if self.hedges not in HEDGES:
            from bt_robot.errors import UnknownNameError

            raise UnknownNameError("[belief] hedges", self.hedges, HEDGES)
        if self.hedge_prior <= 0.0:
            raise UserError(f"[belief] hedge_prior must be > 0, got {self.hedge_prior}")
        if not 0.0 < self.hedge_weight <= 1.0:
            raise UserError(f"[belief] hedge_weight must be in (0, 1], got {self.hedge_weight}")
        for g in self.group_prior:
            if g not in GROUPS:
                from bt_robot.errors import UnknownNameError

                raise UnknownNameError("belief group", g, GROUPS)
        for r in self.contradicts:
            if r not in SIGHTED:
                from bt_robot.errors import UnknownNameError

                raise UnknownNameError("[belief] contradicts relation", r, SIGHTED)
        for g in self.estimate_named:
            if g not in NAMED:
                from bt_robot.errors import UnknownNameError

                raise UnknownNameError("[belief] estimate_named group", g, sorted(NAMED))


def _logit(p: float) -> float:
    p = min(max(p, 1e-6), 1 - 1e-6)
    return math.log(p / (1 - p))


class BeliefModel:
    """Claims in, beliefs and reliabilities out. Deterministic; refit on every :meth:`add`."""

    def __init__(self, config: BeliefConfig | None = None) -> None:
        self.config = config or BeliefConfig()
        self.claims: list[Claim] = []
        self._by_triple: dict[Triple, list[Claim]] = {}  # each triple's claims, in order (its group: the first's)
        self._gold: set[Triple] = set()
        self._belief: dict[Triple, float] = {}
        self._rel: dict[str, Reliability] = {}
        self._rate: dict[str, float] = {}

    # ---- input ----------------------------------------------------------------------------------
    def set_gold(self, triples: Iterable[Triple]) -> None:
        """Triples the robot holds firmly (its prior knowledge): true, whatever anyone says."""
        self._gold |= set(triples)

    def is_gold(self, triple: Triple) -> bool:
        """Whether the robot holds ``triple`` firmly (its prior)."""
        return triple in self._gold

    def add(self, claim: Claim, fit: bool = True) -> None:
        """Adds one answer's claim (and refits, unless ``fit`` is False)."""
        if claim.group not in GROUPS:
            from bt_robot.errors import UnknownNameError

            raise UnknownNameError("belief group", claim.group, GROUPS)
        self.claims.append(claim)
        self._by_triple.setdefault(claim.triple, []).append(claim)
        if fit:
            self.fit()

    # ---- output ---------------------------------------------------------------------------------
    def belief(self, triple: Triple) -> float | None:
        """P(triple is true) given every answer (1 for gold); None when nobody spoke of it."""
        if triple in self._gold:
            return 1.0
        return self._belief.get(triple)

    def beliefs(self) -> dict[Triple, float]:
        """Every spoken-of triple's belief (gold left out)."""
        return dict(self._belief)

    def reliability(self, person: str) -> Reliability:
        """What the robot estimates of ``person`` (the prior's mean before any answer)."""
        a, b = self.config.reliability_prior
        return self._rel.get(person, Reliability(person, a / (a + b), a / (a + b), 0))

    def reliabilities(self) -> list[Reliability]:
        """Every person's estimate, by name."""
        return [self._rel[p] for p in sorted(self._rel)]

    def base_rate(self, group: str) -> float:
        """The share of a group's triples taken to be true before anyone answers."""
        a, b = self.config.group_prior.get(group, (1.0, 1.0))
        return self._rate.get(group, a / (a + b))

    def claims_on(self, triple: Triple) -> list[Claim]:
        """The claims about ``triple``, in the order made."""
        return list(self._by_triple.get(triple, ()))

    def people_on(self, triple: Triple) -> set[str]:
        """Who spoke of ``triple``."""
        return {c.person for c in self._by_triple.get(triple, ())}

    def status(self, triple: Triple, held: bool) -> str:
        """What to do with a triple: "held" / "retracted" (was held, belief fell) / "doubted" /
        "disbelieved", given whether it is held now."""
        b = self.belief(triple)
        c = self.config
        if b is None:
            return "doubted"
        if held:
            return "held" if b >= c.retract else "retracted"
        if b >= c.accept:
            return "held"
        return "disbelieved" if b <= c.reject else "doubted"

    def open_question(self, triple: Triple) -> bool:
        """Whether the robot would still ask about ``triple`` (doubted, and fewer than
        ``max_claims`` answers about it)."""
        b = self.belief(triple)
        c = self.config
        return (b is not None and c.reject < b < c.accept
                and len(self._by_triple.get(triple, ())) < c.max_claims)

    # ---- the EM ---------------------------------------------------------------------------------
    def fit(self) -> None:
        """Two-coin Dawid-Skene by EM, with a group prior per triple and gold triples fixed."""
        cfg = self.config
        if not self.claims:
            self._belief, self._rel, self._rate = {}, {}, {}
            return
        triples = sorted(self._by_triple)
        people = sorted({c.person for c in self.claims})
        ti = {t: i for i, t in enumerate(triples)}
        pi = {p: i for i, p in enumerate(people)}
        task = np.array([ti[c.triple] for c in self.claims])
        who = np.array([pi[c.person] for c in self.claims])
        says = np.array([1.0 if c.holds else 0.0 for c in self.claims])
        w = np.array([c.weight for c in self.claims])
        gold = np.array([t in self._gold for t in triples])
        group_names = sorted({self._by_triple[t][0].group for t in triples})
        gi = {g: i for i, g in enumerate(group_names)}
        tgroup = np.array([gi[self._by_triple[t][0].group] for t in triples])
        ga = np.array([cfg.group_prior.get(g, (1.0, 1.0))[0] for g in group_names])
        gb = np.array([cfg.group_prior.get(g, (1.0, 1.0))[1] for g in group_names])
        ra, rb = cfg.reliability_prior
        n_t, n_p = len(triples), len(people)
        rate = ga / (ga + gb)
        fixed = np.array([g in NAMED for g in group_names])  # named groups: rates never estimated
        named_est = np.array([g in cfg.estimate_named for g in group_names])  # but these, from their spoken-of-again triples
        again = np.bincount(task, minlength=n_t) > 1  # triples more than one answer spoke of
        # start from the (weighted) majority vote, as Dawid-Skene does; gold triples are true
        votes = np.bincount(task, w * says, minlength=n_t) / np.maximum(np.bincount(task, w, minlength=n_t), 1e-9)
        mu = np.where(gold, 1.0, votes)
        # the answers that measure the people: all, or all but the lone named tails
        wc = w if cfg.reliability_from == "all" else w * (gold | again | ~fixed[tgroup])[task]

        def rates_of(free: np.ndarray) -> np.ndarray:
            """Each group's rate from the beliefs of its ``free`` triples, its Beta prior added."""
            return np.clip((ga + np.bincount(tgroup[free], mu[free], minlength=len(group_names)))
                           / (ga + gb + np.bincount(tgroup[free], minlength=len(group_names))), 1e-3, 1 - 1e-3)
        learned = cfg.hedges == "learned"
        hedged = np.array([c.hedged for c in self.claims]) if learned else np.zeros(len(self.claims), dtype=bool)
        hw = wc * hedged  # the answers that measure her hedged answers' coins (all measure her own)
        k = cfg.hedge_prior
        for _ in range(cfg.iterations):
            # M: each person's two coins (and each group's rate) with their Beta priors
            m = mu[task]
            sens = (ra + np.bincount(who, wc * m * says, minlength=n_p)) / \
                (ra + rb + np.bincount(who, wc * m, minlength=n_p))
            spec = (ra + np.bincount(who, wc * (1 - m) * (1 - says), minlength=n_p)) / \
                (ra + rb + np.bincount(who, wc * (1 - m), minlength=n_p))
            if learned:  # her hedged answers' coins, her own (from all her answers) as their prior
                sens_h = (k * sens + np.bincount(who, hw * m * says, minlength=n_p)) / \
                    (k + np.bincount(who, hw * m, minlength=n_p))
                spec_h = (k * spec + np.bincount(who, hw * (1 - m) * (1 - says), minlength=n_p)) / \
                    (k + np.bincount(who, hw * (1 - m), minlength=n_p))
                c_sens = np.where(hedged, sens_h[who], sens[who])
                c_spec = np.where(hedged, spec_h[who], spec[who])
            else:
                c_sens, c_spec = sens[who], spec[who]
            if cfg.estimate_rates:
                rate = np.where(fixed, ga / (ga + gb), rates_of(~gold))
            if named_est.any():
                rate = np.where(named_est, rates_of(~gold & again), rate)
            # E: each triple's posterior from its group's rate and the claims' likelihoods
            ll_true = np.log(np.where(says == 1, c_sens, 1 - c_sens)) * w
            ll_false = np.log(np.where(says == 1, 1 - c_spec, c_spec)) * w
            lo = np.log(rate[tgroup]) - np.log1p(-rate[tgroup])
            lo = lo + np.bincount(task, ll_true - ll_false, minlength=n_t)
            new_mu = np.where(gold, 1.0, 1.0 / (1.0 + np.exp(-np.clip(lo, -50, 50))))
            done = np.max(np.abs(new_mu - mu)) < 1e-6
            mu = new_mu
            if done:
                break
        self._belief = {t: float(mu[i]) for t, i in ti.items() if t not in self._gold}
        counts = np.bincount(who, minlength=n_p)
        self._rel = {p: Reliability(p, float(sens[i]), float(spec[i]), int(counts[i])) for p, i in pi.items()}
        self._rate = {g: float(rate[i]) for g, i in gi.items()}


def hedge_weight(hedged: bool, config: BeliefConfig) -> float:
    """The weight of an answer: ``config.hedge_weight`` when hedged and hedges count by weight,
    else 1 (learned hedges count through their own coins)."""
    return config.hedge_weight if hedged and config.hedges == "weight" else 1.0


__all__ = ["BeliefConfig", "BeliefModel", "Claim", "GROUPS", "HEDGES", "NAMED", "RELIABILITY_FROM", "Reliability", "SIGHTED", "STATUSES", "hedge_weight"]
