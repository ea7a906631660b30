"""The robot's beliefs during a run: what each answer says, what the robot now holds true,
what it doubts and will ask again, and whom it trusts (bt_robot.belief does the sums).

:class:`Beliefs` is one of the robot's services (``ctx.beliefs``). Phase C hands it the claims
of each answer (:meth:`Beliefs.judge`); it returns what to store in the same atomic KB write as
the answer: whether the answer's fact is held (stored as a fact and trained on) or only
doubted (kept as an answer with its belief), held facts the answer's evidence retracts, the
belief graph's changed rows and each person's estimated reliability.

How an answer's fact is decided is the belief policy, chosen once (``[belief] model``) from
:data:`BELIEF_POLICIES`: ``dawid_skene`` believes by the evidence, ``trust`` believes every
answer, as before this module existed. Add one with::

    @belief_policy("my_policy")
    class MyPolicy(BeliefPolicy):
        \"\"\"One line that says how it decides.\"\"\"

        def decide(self, beliefs, judgement, claims, positive):
            ...
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import ClassVar

from bt_robot.belief import SIGHTED, BeliefConfig, BeliefModel, Claim, hedge_weight
from bt_robot.kb.records import HUMAN_SOURCES, BeliefRow
from bt_robot.vocabulary import BeliefStatus, Group, Source

Triple = tuple[str, str, str]
SPATIAL = SIGHTED  # relations whose tails the robot's sightings show
RECHECK_AFTER = 5  # questions between two answers about one doubted triple (one person: "later")
NAMED_GROUPS = frozenset({Group.OPEN, Group.OPEN_FIRST, Group.UNLIKELY})
"""Groups of a tail a person named (what the robot's sightings may contradict or support)."""


@dataclass
class Judgement:
    """What one answer changes."""

    hold: Triple | None = None  # the answer's fact, if the robot now holds it
    doubted: Triple | None = None  # the answer's fact, if the robot doubts it
    retract: list[Triple] = field(default_factory=list)  # held facts the evidence now turns against
    rows: list[BeliefRow] = field(default_factory=list)  # belief-graph rows to (re)write
    reliabilities: list[tuple[str, float, float, int]] = field(default_factory=list)
    belief: float | None = None  # the belief in the answer's fact
    contradiction: str | None = None  # what the robot saw that the answer contradicts


class BeliefPolicy:
    """How an answer's fact is decided once its claims are in the model (one instance a run)."""

    name: ClassVar[str] = ""
    doubts: ClassVar[bool] = True
    """Whether an answer can be doubted (and a doubted answer asked again)."""

    def decide(self, beliefs: Beliefs, j: Judgement, claims: list[Claim], positive: Triple | None) -> Judgement:
        """Fills in ``j``: what the answer's claims (added to ``beliefs``' model) change."""
        raise NotImplementedError


BELIEF_POLICIES: dict[str, type[BeliefPolicy]] = {}
"""The belief policies by name (``[belief] model``)."""


def belief_policy(name: str) -> Callable[[type[BeliefPolicy]], type[BeliefPolicy]]:
    """Registers a belief policy under ``name``."""
    def register(cls: type[BeliefPolicy]) -> type[BeliefPolicy]:
        if name in BELIEF_POLICIES:
            raise ValueError(f"belief policy {name!r} is registered twice")
        cls.name = name
        BELIEF_POLICIES[name] = cls
        return cls
    return register


@belief_policy("trust")
class Trust(BeliefPolicy):
    """Every answer is believed: its fact is held at once."""

    doubts = False

    def decide(self, beliefs: Beliefs, j: Judgement, claims: list[Claim], positive: Triple | None) -> Judgement:
        """Holds the answer's fact."""
        j.hold = positive
        return j


@belief_policy("dawid_skene")
class DawidSkene(BeliefPolicy):
    """Believes by the evidence: a Dawid-Skene model over every person's answers (bt_robot.belief)."""

    def decide(self, beliefs: Beliefs, j: Judgement, claims: list[Claim], positive: Triple | None) -> Judgement:
        """Refits the model; holds, doubts or retracts by the beliefs it gives."""
        model = beliefs.model
        model.fit()
        if positive is not None and not model.is_gold(positive):
            j.belief = model.belief(positive)
            if positive not in beliefs.held:
                status = model.status(positive, False)
                if status == BeliefStatus.HELD and (positive not in beliefs.retracted or beliefs.config.rehold):
                    j.hold = positive
                else:
                    j.doubted = positive
        elif positive is not None:
            j.hold = positive  # the prior holds it: the answer affirms it
        for t in sorted(beliefs.held):
            if model.belief(t) is not None and model.status(t, True) == BeliefStatus.RETRACTED:
                j.retract.append(t)
        if j.hold is not None and not model.is_gold(j.hold):
            beliefs.held.add(j.hold)
            beliefs.retracted.discard(j.hold)  # held again (``rehold``)
        for t in j.retract:
            beliefs.held.discard(t)
            beliefs.retracted.add(t)
        j.rows = beliefs.changed_rows({c.triple for c in claims} | set(j.retract))
        j.reliabilities = [(r.person, r.sensitivity, r.specificity, r.answers) for r in model.reliabilities()]
        return j


def policy_named(name: str) -> BeliefPolicy:
    """The belief policy registered as ``name``; a clear error naming the ones there are."""
    from bt_robot.errors import UserError

    cls = BELIEF_POLICIES.get(name)
    if cls is None:
        raise UserError(f"belief model {name!r} is not one of {', '.join(BELIEF_POLICIES)}")
    return cls()


class Beliefs:
    """The belief model over the run's answers, and what is held, doubted and retracted."""

    def __init__(self, config: BeliefConfig | None = None, model: str = DawidSkene.name) -> None:
        self.policy = policy_named(model)
        self.model = BeliefModel(config or BeliefConfig())
        self.held: set[Triple] = set()  # person-given triples held true
        self.retracted: set[Triple] = set()  # held once, retracted (held again only with ``rehold``)
        self._written: dict[Triple, tuple[float, str]] = {}
        self._last_claim: dict[Triple, int] = {}  # triple -> question count at its last answer
        self.asked = 0  # answers judged so far

    @property
    def trust(self) -> bool:
        """Every answer is believed (the policy never doubts one)."""
        return not self.policy.doubts

    @property
    def config(self) -> BeliefConfig:
        """The belief model's settings."""
        return self.model.config

    # ---- the run's past -------------------------------------------------------------------------
    def load(self, kb) -> None:
        """The KB's prior knowledge (gold), held person-given facts and every answer's claims."""
        rows = kb.fact_rows()
        self.model.set_gold((h, r, t) for h, r, t, src, _ in rows if src == Source.PRIOR)
        self.held = {(h, r, t) for h, r, t, src, _ in rows if src in HUMAN_SOURCES}
        for row in kb.beliefs():
            self._written[row.triple] = (row.belief, row.status)
            if row.status == BeliefStatus.RETRACTED:
                self.retracted.add(row.triple)
        for qa in kb.answers():
            for tail, holds in qa.claims:
                t = (qa.head, qa.relation, tail)
                group = qa.group if tail == qa.tail else (qa.named_group or Group.OPEN)
                self.model.add(Claim(t, qa.person or "?", holds, group or Group.EMBEDDING,
                                     hedge_weight(bool(qa.hedged), self.config), qa.question_id, bool(qa.hedged)),
                               fit=False)
                self.asked += 1
                self._last_claim[t] = self.asked
        self.model.fit()

    # ---- questions still to ask -------------------------------------------------------------------
    def claimed(self, triple: Triple) -> bool:
        """Somebody said something about it: the robot does not guess it afresh (it may verify)."""
        return triple in self._last_claim or triple in self.retracted

    def pending(self, head: str) -> list[Triple]:
        """Doubted triples about ``head`` the robot would ask again now, most doubtful first."""
        if not self.policy.doubts:
            return []
        out = []
        for t, last in self._last_claim.items():
            if t[0] != head or t in self.held or t in self.retracted or self.model.is_gold(t):
                continue
            if self.model.open_question(t) and self.asked - last >= RECHECK_AFTER:
                out.append(t)
        return sorted(out, key=lambda t: abs((self.model.belief(t) or 0.5) - 0.5))

    def people_on(self, triple: Triple) -> set[str]:
        """Who spoke of ``triple``."""
        return self.model.people_on(triple)

    def belief(self, triple: Triple) -> float | None:
        """The robot's belief in ``triple`` (None: nobody spoke of it)."""
        return self.model.belief(triple)

    # ---- an answer ----------------------------------------------------------------------------------
    def judge(self, claims: Iterable[Claim], positive: Triple | None,
              seen_tails: Callable[[str, str], set[str]] | None = None) -> Judgement:
        """Adds an answer's claims, refits, and says what to store. ``positive``: the triple the
        answer would make a fact of (None: none). ``seen_tails(head, relation)``: the tails the
        robot's own sightings show, for the spatial relations: a named tail among them is supported,
        one elsewhere contradicted where ``[belief] contradicts`` names the relation."""
        claims = list(claims)
        j = Judgement()
        if positive is not None and seen_tails is not None and positive[1] in SPATIAL:
            seen = seen_tails(positive[0], positive[1])
            if seen and positive[2] not in seen and positive[1] in self.config.contradicts:
                j.contradiction = ", ".join(sorted(seen))
                claims = [replace(c, group=Group.CONTRADICTED) if c.triple == positive and c.group in NAMED_GROUPS
                          else c for c in claims]
            elif seen and positive[2] in seen:
                claims = [replace(c, group=Group.EXPERIENCE) if c.triple == positive and c.group in NAMED_GROUPS
                          else c for c in claims]
        for c in claims:
            self.asked += 1
            self._last_claim[c.triple] = self.asked
            self.model.add(c, fit=False)
        return self.policy.decide(self, j, claims, positive)

    def status_of(self, t: Triple) -> str:
        """held / doubted / disbelieved / retracted, as the robot stands now."""
        if t in self.retracted:
            return BeliefStatus.RETRACTED
        return self.model.status(t, t in self.held)

    def changed_rows(self, touched: set[Triple]) -> list[BeliefRow]:
        """Rows of the triples an answer spoke of, and of any other whose belief moved (> 0.02) or
        whose status changed since last written."""
        out = []
        for t, b in sorted(self.model.beliefs().items()):
            status = self.status_of(t)
            old = self._written.get(t)
            if t in touched or old is None or old[1] != status or abs(old[0] - b) > 0.02:
                claims = self.model.claims_on(t)
                out.append(BeliefRow(*t, belief=b, status=status, support=sum(1 for c in claims if c.holds),
                                     against=sum(1 for c in claims if not c.holds),
                                     people=tuple(sorted({c.person for c in claims}))))
                self._written[t] = (b, status)
        return out


__all__ = ["BELIEF_POLICIES", "BeliefPolicy", "Beliefs", "DawidSkene", "Judgement", "RECHECK_AFTER", "Trust",
           "belief_policy", "policy_named"]
